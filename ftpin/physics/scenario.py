"""The failure scenario of a physics question, checked: the arm, its configurations and the
joint sets that fail (free-swinging or locked)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.errors import FailureSetError, FtpinError
from ftpin.limits import MAX_PHYSICS_VALUES, limit_error

__all__ = ["check_arm", "configurations", "failure_sets", "joint_set"]

FloatArray = NDArray[np.float64]


def check_arm(arm: object, *, dynamics: bool = True) -> Arm:
    """``arm`` as an :class:`~ftpin.arm.Arm`, with physical inertia when ``dynamics``.

    Raises:
        FtpinError: Not an arm (says how to build one).
        DynamicsUnavailableError: Its moving links have no physical mass and inertia.
    """
    if not isinstance(arm, Arm):
        raise FtpinError(
            f"the arm must be an ftpin.Arm; got {arm!r:.80} of type {type(arm).__name__} "
            "(build one with ftpin.Arm.load(name_or_urdf))"
        )
    if dynamics:
        arm.require_dynamics()
    return arm


def configurations(arm: Arm, q: ArrayLike, per_configuration: int = 0) -> tuple[FloatArray, bool]:
    """Checked configurations ``(N, n)`` and whether ``q`` was one configuration ``(n,)``.

    Args:
        arm: The arm.
        q: ``(n,)`` or ``(N, n)`` [rad | m].
        per_configuration: Numbers the caller's largest array holds per configuration
            (default n).

    Raises:
        ConfigurationError: Wrong shape or non-finite values.
        LimitError: N x ``per_configuration`` over ``MAX_PHYSICS_VALUES``.
    """
    Q = arm.check_configuration(q)
    Q2 = np.atleast_2d(Q)
    values = Q2.shape[0] * (per_configuration or arm.n)
    if values > MAX_PHYSICS_VALUES:
        raise limit_error(
            f"the result for {Q2.shape[0]:,} configurations",
            f"{values:,} values",
            "MAX_PHYSICS_VALUES",
            hint="give the configurations in chunks",
        )
    return Q2, Q.ndim == 1


def joint_set(arm: Arm, joints: object, what: str, *, all_allowed: bool = False) -> tuple[int, ...]:
    """Sorted column indices of the arm joints ``joints`` (names or indices, checked).

    Raises:
        UnknownJointError: A name that is not an arm joint.
        FailureSetError: A repeated joint, or every joint (unless ``all_allowed``).
    """
    idx = tuple(sorted(arm.joint_indices(joints)))  # type: ignore[arg-type]
    if len(idx) == arm.n and not all_allowed:
        raise FailureSetError(
            f"the {what} joints are all {arm.n} joints of {arm.name!r}; "
            "leave at least one healthy joint"
        )
    return idx


def failure_sets(arm: Arm, free: object, locked: object) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The free and locked joints, checked: at least one free, none both free and locked
    (every joint may fail: no healthy joint is a loss of power).

    Raises:
        UnknownJointError, FailureSetError: As :func:`joint_set`, and for the rules above.
    """
    F = joint_set(arm, free, "free-swinging", all_allowed=True)
    L = joint_set(arm, locked, "locked")
    if not F:
        raise FailureSetError("name at least one free-swinging joint")
    if both := sorted(set(F) & set(L)):
        raise FailureSetError(
            f"joint(s) {', '.join(arm.joint_names[k] for k in both)} cannot be free-swinging "
            "and locked"
        )
    return F, L
