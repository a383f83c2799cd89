"""Holding torques: the torques that keep an arm still under gravity after joints lock, and
whether the healthy joints' motors can give them (docs/theory.md §9.1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.physics.actuators import actuator_limits
from ftpin.physics.gravity import GravityModel
from ftpin.physics.scenario import configurations, joint_set

__all__ = ["Holding", "holding_torques"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Holding:
    """The torques that hold an arm still, and its joints' effort limits.

    Attributes:
        torque: g(q), ``(n,)`` or ``(N, n)`` [N m | N]: the motors' torques at the healthy
            joints, the brakes' torques at the locked ones.
        effort: The effort limits, ``(n,)`` [N m | N].
        locked: Column indices of the locked joints.
        joint_names: The arm's joints.
    """

    torque: FloatArray
    effort: FloatArray
    locked: tuple[int, ...]
    joint_names: tuple[str, ...]

    @property
    def healthy(self) -> tuple[int, ...]:
        """Column indices of the healthy (not locked) joints."""
        return tuple(k for k in range(len(self.joint_names)) if k not in self.locked)

    @property
    def margin(self) -> FloatArray:
        """``τ_max − |τ|`` per joint [N m | N], the shape of :attr:`torque`; negative when over the
        limit. A locked joint's entry compares its brake torque with the joint's URDF effort
        limit (a brake's own rating is not in a URDF)."""
        return self.effort - np.abs(self.torque)

    @property
    def within(self) -> NDArray[np.bool_]:
        """``|τ| <= τ_max`` per joint, the shape of :attr:`torque`."""
        return self.margin >= 0

    @property
    def holding_margin(self) -> FloatArray:
        """μ = min over the healthy joints of ``1 − |τ_j| / τ_max,j`` [1], ``()`` or ``(N,)``:
        >= 0 exactly when the healthy joints hold the arm within their limits."""
        cols = list(self.healthy)
        return np.min(1.0 - np.abs(self.torque[..., cols]) / self.effort[cols], axis=-1)

    @property
    def holds(self) -> NDArray[np.bool_]:
        """Whether every healthy joint is within its effort limit, ``()`` or ``(N,)``."""
        return np.all(self.within[..., list(self.healthy)], axis=-1)


def holding_torques(
    arm: Arm,
    q: ArrayLike,
    locked: object = (),
    gravity: ArrayLike | None = None,
    *,
    effort: ArrayLike | None = None,
) -> Holding:
    """The torques that hold ``arm`` still at ``q`` under gravity, τ = g(q) (docs/theory.md
    §9.1), batched over configurations.

    At rest a lock changes no torque: ``locked`` decides which entries are brakes' torques
    and which joints are judged against their effort limits.

    Args:
        arm: The arm (with physical inertia).
        q: Configuration ``(n,)`` or batch ``(N, n)`` [rad | m].
        locked: Locked joints (names or column indices); not all of them.
        gravity: Gravity [m/s²] in the URDF world frame; ``None`` is (0, 0, −9.81).
        effort: Effort limits ``(n,)`` [N m | N]; default the URDF's.

    Raises:
        ConfigurationError: Bad ``q``.
        UnknownJointError, FailureSetError: Bad ``locked``.
        PhysicsError: Bad ``gravity``.
        ActuatorLimitError: Effort limits missing, zero, negative or of the wrong length.
        DynamicsUnavailableError: The arm has no physical mass and inertia.
        LimitError: Over ``ftpin.limits.MAX_PHYSICS_VALUES``.
    """
    model = GravityModel(arm, gravity)
    L = joint_set(arm, locked, "locked")
    limits = actuator_limits(arm, "effort", effort)
    Q, single = configurations(arm, q)
    tau = model.gravity_torques(arm.to_pinocchio_batch(Q))
    return Holding(tau[0] if single else tau, limits, L, arm.joint_names)
