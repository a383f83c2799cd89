"""The instant of locking: the tool velocity a brake takes away when it stops moving joints
(docs/theory.md §9.4)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from itertools import combinations
from math import comb

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import check_int, float_array
from ftpin.errors import ConfigurationError, FailureSetError
from ftpin.limits import MAX_FAILURE_SETS, limit_error
from ftpin.physics.scenario import check_arm, configurations, joint_set

__all__ = ["JUMP_PARTS", "VelocityJump", "locked_sets", "velocity_jump"]

FloatArray = NDArray[np.float64]

JUMP_PARTS: dict[str, slice] = {"linear": slice(0, 3), "angular": slice(3, 6)}
"""The parts of a jump: its rows ``vx vy vz`` [m/s] and ``wx wy wz`` [rad/s]."""


@dataclass(frozen=True)
class VelocityJump:
    """The tool velocity Δẋ = J_L q̇_L that locking each set L takes away.

    Attributes:
        sets: The locked sets (column indices).
        jump: ``(S, 6)`` or ``(N, S, 6)`` [m/s, rad/s]: the tool velocity before the lock
            minus after it, world-aligned rows ``vx vy vz wx wy wz``.
        joint_names: The arm's joints.
    """

    sets: tuple[tuple[int, ...], ...]
    jump: FloatArray
    joint_names: tuple[str, ...]

    def size(self, part: str = "linear") -> FloatArray:
        """‖Δv‖ [m/s] (``"linear"``) or ‖Δω‖ [rad/s] (``"angular"``), ``(S,)`` or ``(N, S)``."""
        if part not in JUMP_PARTS:
            raise FailureSetError(f"part is one of {', '.join(JUMP_PARTS)}; got {part!r}")
        return np.linalg.norm(self.jump[..., JUMP_PARTS[part]], axis=-1)

    def worst(self, part: str = "linear") -> NDArray[np.intp]:
        """Index into :attr:`sets` of the largest jump of ``part``, ``()`` or ``(N,)`` (the
        first of a tie)."""
        return np.argmax(self.size(part), axis=-1)

    def set_names(self, i: int) -> tuple[str, ...]:
        """The joint names of locked set ``i``."""
        return tuple(self.joint_names[k] for k in self.sets[i])


def velocity_jump(
    arm: Arm, q: ArrayLike, qdot: ArrayLike, locked: object = None, *, failures: int = 1
) -> VelocityJump:
    """The tool velocity jump Δẋ = J_L(q) q̇_L [m/s, rad/s] when the brakes of each set L
    engage at joint rates ``qdot`` (docs/theory.md §9.4), batched over configurations.

    Args:
        arm: The arm.
        q: Configuration ``(n,)`` or batch ``(N, n)`` [rad | m] (e.g. a trajectory).
        qdot: Joint rates at the lock, the shape of ``q`` [rad/s | m/s].
        locked: The locked sets: one set (a joint name or index, or a list of them) or a
            list of sets; default every set of 1 to ``failures`` joints.
        failures: Largest size f of the sets when ``locked`` is not given (as in
            :func:`ftpin.analyze`).

    Raises:
        ConfigurationError: Bad ``q``, or ``qdot`` not of its shape or not finite.
        UnknownJointError, FailureSetError: Bad ``locked`` or ``failures``.
        LimitError: Over ``MAX_FAILURE_SETS`` or ``MAX_PHYSICS_VALUES``.
    """
    check_arm(arm, dynamics=False)
    sets = locked_sets(arm, locked, failures)
    Q, single = configurations(arm, q, 6 * max(arm.n, len(sets)))
    V = float_array(qdot, "the joint rates qdot", error=ConfigurationError)
    if V.shape != np.shape(q) or not np.all(np.isfinite(V)):
        raise ConfigurationError(
            f"the joint rates qdot [rad/s | m/s] must be finite and of the shape of q "
            f"{np.shape(q)}: one per arm joint ({arm.n}: {', '.join(arm.joint_names)}); got "
            f"shape {V.shape}" + ("" if V.shape != np.shape(q) else " with NaN or infinities")
        )
    J = arm.jacobian(Q, warn_limits=False)  # (N, 6, n)
    V2 = np.atleast_2d(V)
    jump = np.stack([np.einsum("nij,nj->ni", J[:, :, list(S)], V2[:, list(S)]) for S in sets], 1)
    return VelocityJump(sets, jump[0] if single else jump, arm.joint_names)


def locked_sets(arm: Arm, locked: object = None, failures: int = 1) -> tuple[tuple[int, ...], ...]:
    """The locked sets: ``locked`` as one set (a joint name or column index, or a list of
    them) or a list of such lists; when ``locked`` is None, every set of 1 to ``failures``
    joints (sum of C(n, k) sets).

    Raises:
        UnknownJointError, FailureSetError: A bad joint, an empty set, f out of 1..n.
        LimitError: More than ``MAX_FAILURE_SETS`` sets.
    """
    if locked is None:
        f = check_int(
            failures, "failures (the largest locked set)", 1, maximum=arm.n, error=FailureSetError
        )
        count = sum(comb(arm.n, k) for k in range(1, f + 1))
        if count > MAX_FAILURE_SETS:
            raise limit_error(f"the locked sets of 1 to {f} joints", count, "MAX_FAILURE_SETS")
        return tuple(S for k in range(1, f + 1) for S in combinations(range(arm.n), k))
    if isinstance(locked, (str, int, np.integer)) or not isinstance(locked, Iterable):
        items: list[object] = [locked]
    else:
        items = list(locked)
    nested = [isinstance(s, Iterable) and not isinstance(s, str) for s in items]
    if not items or (any(nested) and not all(nested)):
        raise FailureSetError(
            "locked is one set (a joint name or index, or a list of them) or a list of such "
            f"sets; got {locked!r:.80}"
        )
    if len(items) > MAX_FAILURE_SETS:
        raise limit_error("the locked sets", len(items), "MAX_FAILURE_SETS")
    groups = items if all(nested) else [items]
    sets = tuple(joint_set(arm, s, "locked", all_allowed=True) for s in groups)
    if () in sets:
        raise FailureSetError("each locked set names at least one joint")
    return sets
