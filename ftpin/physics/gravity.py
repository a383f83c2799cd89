"""Gravity: the checked gravity vector and :class:`GravityModel`, an arm's Pinocchio model
under it (docs/theory.md §9).

Gravity acts on every link that moves with the arm's joints: the links of the held joints
(fingers, other branches, mimic joints) are rigid at their held values and Pinocchio's reduced
model lumps their masses onto the arm link they hang from (:class:`~ftpin.arm.Arm`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import float_array
from ftpin.physics.errors import PhysicsError
from ftpin.physics.scenario import check_arm

__all__ = ["STANDARD_GRAVITY", "GravityModel", "check_gravity"]

FloatArray = NDArray[np.float64]

STANDARD_GRAVITY: float = 9.81
"""Gravity [m/s²] along the URDF world's −z when none is given (Pinocchio's default)."""


def check_gravity(gravity: ArrayLike | None) -> FloatArray:
    """The gravity vector [m/s²] in the URDF world frame: ``None`` is (0, 0, −9.81).

    Raises:
        PhysicsError: Not 3 finite numbers (names what was given).
    """
    if gravity is None:
        return np.array([0.0, 0.0, -STANDARD_GRAVITY])
    g = float_array(gravity, "the gravity vector [m/s²]", error=PhysicsError)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise PhysicsError(
            f"the gravity vector must be 3 finite numbers gx, gy, gz [m/s²] in the URDF world "
            f"frame; got {np.array2string(g.ravel(), precision=4, threshold=10)} "
            f"(shape {g.shape})"
        )
    return g


class GravityModel:
    """An arm's Pinocchio model and data under a gravity vector.

    Attributes:
        arm: The arm (its joints are this model's joints, in order).
        gravity: Gravity [m/s²], world frame.
        model: A copy of ``arm.model`` with that gravity.
        data: Its data.
    """

    def __init__(self, arm: Arm, gravity: ArrayLike | None = None) -> None:
        self.arm = check_arm(arm)
        self.gravity = check_gravity(gravity)
        self.model = arm.model.copy()
        self.model.gravity = pin.Motion(self.gravity, np.zeros(3))
        self.data = self.model.createData()
        self._cols = arm.velocity_columns

    def gravity_torques(self, P: FloatArray) -> FloatArray:
        """g(q) = rnea(q, 0, 0) [N m | N] for Pinocchio configurations ``P`` ``(N, nq)`` ->
        ``(N, n)``."""
        out = np.empty((P.shape[0], self.model.nv))
        model, data, gravity = self.model, self.data, pin.computeGeneralizedGravity
        for k in range(P.shape[0]):
            out[k] = gravity(model, data, P[k])
        return out[:, self._cols]

    def inertia(self, P: FloatArray) -> FloatArray:
        """H(q) from CRBA [kg m² | kg] for ``P`` ``(N, nq)`` -> ``(N, n, n)``, symmetric."""
        out = np.empty((P.shape[0], self.model.nv, self.model.nv))
        for k in range(P.shape[0]):
            out[k] = pin.crba(self.model, self.data, P[k], pin.Convention.WORLD)  # Arm.inertia
        out = np.triu(out) + np.swapaxes(np.triu(out, 1), 1, 2)
        return out[:, self._cols][:, :, self._cols]

    def acceleration(self, qp: FloatArray, v: FloatArray, tau: FloatArray) -> FloatArray:
        """q̈ = ABA(q, q̇, τ) [rad/s² | m/s²] at one Pinocchio configuration, in arm joint
        order (``v``, ``tau`` in arm joint order too). Pinocchio 4.1's ``aba`` refuses mimic
        joints: an arm with followers coupled to its joints solves H(q) q̈ = τ − b(q, q̇)
        (CRBA and ``nonLinearEffects``, which take the coupling into account) instead."""
        vp, tp = np.zeros(self.model.nv), np.zeros(self.model.nv)
        vp[self._cols], tp[self._cols] = v, tau
        if not self.arm.mimics:
            return np.asarray(pin.aba(self.model, self.data, qp, vp, tp))[self._cols]
        H = pin.crba(self.model, self.data, qp, pin.Convention.WORLD)  # as Arm.inertia
        b = pin.nonLinearEffects(self.model, self.data, qp, vp)
        return np.linalg.solve(np.triu(H) + np.triu(H, 1).T, tp - b)[self._cols]

    def integrate(self, qp: FloatArray, dv: FloatArray) -> FloatArray:
        """``pin.integrate``: the configuration ``qp`` moved by ``dv`` (arm joint order)."""
        vp = np.zeros(self.model.nv)
        vp[self._cols] = dv
        return np.asarray(pin.integrate(self.model, qp, vp))

    def tool_acceleration(self, qp: FloatArray, qdd: FloatArray) -> FloatArray:
        """Classical acceleration [m/s², rad/s²] of the tool frame (world-aligned, rows
        ``ax ay az αx αy αz``) at rest at ``qp`` with joint accelerations ``qdd``."""
        ap = np.zeros(self.model.nv)
        ap[self._cols] = qdd
        pin.forwardKinematics(self.model, self.data, qp, np.zeros(self.model.nv), ap)
        ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        acc = pin.getFrameClassicalAcceleration(self.model, self.data, self.arm.tip_id, ref)
        return np.array(acc.vector)

    def tool_position(self, qp: FloatArray) -> FloatArray:
        """World position [m] of the tool frame at one Pinocchio configuration."""
        pin.forwardKinematics(self.model, self.data, qp)
        return np.array(
            pin.updateFramePlacement(self.model, self.data, self.arm.tip_id).translation
        )
