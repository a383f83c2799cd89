"""Arrest: whether the healthy joints, within their effort limits, can stop a free-swinging
joint -- the accelerations of the free joint they can produce through the inertia coupling
H_FA, gravity included (docs/theory.md §9.3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.physics.actuators import actuator_limits
from ftpin.physics.gravity import GravityModel
from ftpin.physics.scenario import configurations, failure_sets

__all__ = ["ARREST_RTOL", "Arrest", "arrest"]

FloatArray = NDArray[np.float64]

ARREST_RTOL: float = 1e-9
"""A bound of the achievable acceleration of a free joint counts as non-zero beyond this
fraction of s_f, the range the joint would have if every unlocked joint had its motor
(docs/theory.md §9.3)."""


@dataclass(frozen=True)
class Arrest:
    """The accelerations of the free-swinging joints the healthy joints can produce at rest.

    Attributes:
        lower, upper: Bounds of the achievable q̈_f of each free joint, ``(len(free),)`` or
            ``(N, len(free))`` [rad/s² | m/s²]: every value between is reached by torques
            within the effort limits.
        scale: s_f, ``lower``'s shape [rad/s² | m/s²]: the range of q̈_f if every unlocked
            joint had its motor, the scale of the tolerance.
        free: Column indices of the free-swinging joints.
        locked: Column indices of the locked joints.
    """

    lower: FloatArray
    upper: FloatArray
    scale: FloatArray
    free: tuple[int, ...]
    locked: tuple[int, ...]

    @property
    def arrestable(self) -> NDArray[np.bool_]:
        """lower < 0 < upper per free joint (beyond ``ARREST_RTOL`` · s_f): the healthy
        joints can decelerate it whichever way it moves, and keep it from falling."""
        tol = ARREST_RTOL * self.scale
        return (self.lower < -tol) & (self.upper > tol)


def arrest(
    arm: Arm,
    q: ArrayLike,
    free: object,
    locked: object = (),
    gravity: ArrayLike | None = None,
    *,
    effort: ArrayLike | None = None,
) -> Arrest:
    """The accelerations of the free-swinging joints that the healthy joints can produce with
    torques within their effort limits, at rest at ``q`` (docs/theory.md §9.3), batched.

    With R the unlocked joints and A = R \\ F the healthy ones, at rest
    q̈_f = Σ_{j∈A} (H_RR⁻¹)_fj τ_j − (H_RR⁻¹ g_R)_f, so over ``|τ_j| <= τ_max,j`` it fills
    [c_f − r_f, c_f + r_f] with c_f = −(H_RR⁻¹ g_R)_f and ``r_f = Σ_{j∈A} |(H_RR⁻¹)_fj| τ_max,j``.

    Args:
        arm: The arm (with physical inertia).
        q: Configuration ``(n,)`` or batch ``(N, n)`` [rad | m].
        free: The free-swinging joints (names or column indices).
        locked: Locked joints (names or column indices), none of them free.
        gravity: Gravity [m/s²] in the URDF world frame; ``None`` is (0, 0, −9.81).
        effort: Effort limits ``(n,)`` [N m | N]; default the URDF's.

    Raises:
        ConfigurationError: Bad ``q``.
        UnknownJointError, FailureSetError: Bad ``free`` or ``locked``, or no free joint.
        PhysicsError: Bad ``gravity``.
        ActuatorLimitError: Effort limits missing, zero, negative or of the wrong length.
        DynamicsUnavailableError: The arm has no physical mass and inertia.
    """
    model = GravityModel(arm, gravity)
    F, L = failure_sets(arm, free, locked)
    limits = actuator_limits(arm, "effort", effort)
    Q, single = configurations(arm, q, arm.n * arm.n)
    P = arm.to_pinocchio_batch(Q)
    R = [k for k in range(arm.n) if k not in L]
    f = [R.index(k) for k in F]
    healthy = np.array([0.0 if k in F else 1.0 for k in R])
    H = model.inertia(P)[:, R][:, :, R]
    Y = np.linalg.solve(H, np.broadcast_to(np.eye(len(R))[:, f], (len(P), len(R), len(f))))
    c = -np.einsum("nrf,nr->nf", Y, model.gravity_torques(P)[:, R])
    spread = np.abs(Y) * limits[R][None, :, None]  # (N, r, |F|): |(H_RR^-1)_fj| tau_max_j
    r = np.einsum("nrf,r->nf", spread, healthy)
    s = spread.sum(axis=1)
    pick = (lambda a: a[0]) if single else (lambda a: a)
    return Arrest(pick(c - r), pick(c + r), pick(s), F, L)
