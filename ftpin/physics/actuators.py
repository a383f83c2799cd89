"""The actuators' limits: each arm joint's effort limit [N m | N] and velocity limit
[rad/s | m/s], from the URDF's ``<limit effort velocity>`` or given (docs/theory.md §9)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import float_array
from ftpin.physics.errors import ActuatorLimitError, PhysicsError

__all__ = ["LIMIT_KINDS", "actuator_limits"]

FloatArray = NDArray[np.float64]

LIMIT_KINDS: dict[str, str] = {"effort": "N m or N", "velocity": "rad/s or m/s"}
"""The kinds of actuator limit, with their units (revolute or prismatic joints)."""


def actuator_limits(arm: Arm, kind: str = "effort", given: ArrayLike | None = None) -> FloatArray:
    """Each arm joint's ``kind`` limit, shape ``(n,)``, checked finite and > 0.

    Args:
        arm: The arm.
        kind: ``"effort"`` [N m | N] or ``"velocity"`` [rad/s | m/s].
        given: n limits in :attr:`~ftpin.arm.Arm.joint_names` order; default the URDF's.

    Raises:
        ActuatorLimitError: Wrong length, or limits missing (a ``continuous`` joint without
            ``<limit>``), zero, negative or not finite: names the joints.
    """
    if kind not in LIMIT_KINDS:
        raise ActuatorLimitError(
            f"the kind of actuator limit is one of {', '.join(LIMIT_KINDS)}; got {kind!r}",
            kind=str(kind),
        )
    names = arm.joint_names
    if given is None:
        urdf = [getattr(arm.info.joints[j], kind) for j in names]
        missing = [j for j, v in zip(names, urdf, strict=True) if v is None]
        if missing:
            raise ActuatorLimitError.for_joints(
                kind, missing, "are missing in the URDF", f"give {arm.n} {kind} limits"
            )
        limits = np.array(urdf, dtype=float)
    else:
        try:
            limits = float_array(given, f"the {kind} limits", error=PhysicsError)
        except PhysicsError as exc:
            raise ActuatorLimitError(str(exc), kind=kind) from None
        if limits.shape != (arm.n,):
            raise ActuatorLimitError(
                f"the {kind} limits [{LIMIT_KINDS[kind]}] are one per arm joint "
                f"({', '.join(names)}): {arm.n} values; got shape {limits.shape}",
                kind=kind,
            )
    bad = [k for k, v in enumerate(limits) if not (np.isfinite(v) and v > 0)]
    if bad:
        raise ActuatorLimitError.for_joints(
            kind,
            [names[k] for k in bad],
            "are zero, negative or not finite",
            f"each must be a positive finite number [{LIMIT_KINDS[kind]}]",
            limits[bad],
        )
    return limits
