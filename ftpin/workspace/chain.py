"""Batched forward kinematics of an arm's tool point, in numpy.

The failure-tolerant workspace needs the tool position at tens of millions of
configurations. Pinocchio evaluates one configuration per call from Python (about 2 µs of
call overhead each); the arm's chain is a fixed product of constant placements and one-axis
joint motions, which numpy evaluates for a whole batch at once. :class:`KinematicChain` reads
those constants from :attr:`ftpin.Arm.model` (joint placements, motion subspaces, the tool
frame's placement), so it is exactly Pinocchio's kinematics; the tests compare the two.

It also records the structure the workspace methods exploit (docs/theory.md §7.4):
joints that never move the tool point (their axis passes through it) and a first joint whose
axis is fixed in the world (a locked base joint only rotates the post-failure workspace).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.errors import FtpinError

__all__ = ["INERT_TOL", "KinematicChain", "rotation_about"]

FloatArray = NDArray[np.float64]

INERT_TOL = 1e-9
"""A joint is *inert* for the tool position when its position-Jacobian column is below this
[m/rad or m/m] at every probe configuration (its axis passes through the tool point)."""


def rotation_about(axis: FloatArray, angle: FloatArray) -> FloatArray:
    """Rotation matrices about a unit ``axis`` (3,) by ``angle`` (N,) [rad] -> (N, 3, 3).

    Rodrigues: R = I + sin(a) K + (1 - cos(a)) K^2, K the cross-product matrix of the axis.
    """
    K = _cross(axis)
    a = np.asarray(angle, dtype=float)[:, None, None]
    return np.eye(3) + np.sin(a) * K + (1.0 - np.cos(a)) * (K @ K)


def _cross(a: FloatArray) -> FloatArray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


@dataclass(frozen=True)
class KinematicChain:
    """The arm's serial chain as constants for batched forward kinematics.

    Joint j moves its child by ``placement_j * motion_j(q_j)``: a rotation about (revolute,
    continuous) or a translation along (prismatic) the unit axis of its motion subspace.

    Attributes:
        rotations: (n, 3, 3) rotation of each joint placement in its parent joint's frame.
        translations: (n, 3) translation of each joint placement [m].
        axes: (n, 3) unit joint axes in the joint's own frame.
        prismatic: (n,) True for prismatic joints.
        tip: (3,) tool point in the last joint's frame [m].
        inert: (n,) True for joints that never move the tool point (see :data:`INERT_TOL`).
        base_axis: World axis of the first joint when it is revolute (its axis is fixed in the
            world), else ``None``.
        base_point: A point on that axis [m] (world).
    """

    rotations: FloatArray
    translations: FloatArray
    axes: FloatArray
    prismatic: NDArray[np.bool_]
    tip: FloatArray
    inert: NDArray[np.bool_]
    base_axis: FloatArray | None
    base_point: FloatArray

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.axes.shape[0])

    @classmethod
    def from_arm(cls, arm: Arm) -> KinematicChain:
        """Read the chain of ``arm`` (a serial chain from the root to :attr:`Arm.tip`).

        Raises:
            FtpinError: A joint has more than one degree of freedom, or the model is not a
                serial chain ending at the tool frame.
        """
        model = arm.model
        n = arm.n
        if model.njoints - 1 != n or any(int(model.parents[j]) != j - 1 for j in range(1, n + 1)):
            raise FtpinError(
                f"arm {arm.name!r}: the workspace methods need a serial chain of the arm's "
                "joints (each joint's parent is the previous one)"
            )
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        rot = np.empty((n, 3, 3))
        tra = np.empty((n, 3))
        axes = np.empty((n, 3))
        pris = np.zeros(n, dtype=bool)
        for k in range(n):
            jid = k + 1
            if model.joints[jid].nv != 1:
                raise FtpinError(
                    f"joint {arm.joint_names[k]!r} has {model.joints[jid].nv} degrees of freedom; "
                    "the workspace methods handle one-axis joints (revolute, continuous, prismatic)"
                )
            M = model.jointPlacements[jid]
            rot[k] = M.rotation
            tra[k] = M.translation
            S = np.asarray(data.joints[jid].S, dtype=float).reshape(6)
            lin, ang = S[:3], S[3:]
            if np.linalg.norm(ang) > 0.5:
                axes[k] = ang / np.linalg.norm(ang)
            else:
                axes[k] = lin / np.linalg.norm(lin)
                pris[k] = True
        frame = model.frames[arm.tip_id]
        if int(frame.parentJoint) != n:
            raise FtpinError(
                f"tool frame {arm.tip!r} is not attached to the last arm joint "
                f"{arm.joint_names[-1]!r}"
            )
        tip = np.asarray(frame.placement.translation, dtype=float).copy()
        base_axis = None if pris[0] else rot[0] @ axes[0]
        chain = cls(rot, tra, axes, pris, tip, np.zeros(n, dtype=bool), base_axis, tra[0].copy())
        inert = chain._inert_joints(arm)
        return cls(rot, tra, axes, pris, tip, inert, base_axis, tra[0].copy())

    def _inert_joints(self, arm: Arm) -> NDArray[np.bool_]:
        rng = np.random.default_rng(12345)
        Q = arm.sample(16, rng=rng)
        J = arm.jacobian(Q, task="position", warn_limits=False)
        return np.all(np.linalg.norm(J, axis=1) < INERT_TOL, axis=0)

    def positions(self, Q: FloatArray, *, skip_base: bool = False) -> FloatArray:
        """Tool positions (N, 3) [m] in the world frame for configurations Q (N, n).

        Args:
            Q: Configurations [rad | m], one column per joint.
            skip_base: Treat the first joint as held at 0 (its motion is applied afterwards
                by rotating the points about :attr:`base_axis`).
        """
        Q = np.asarray(Q, dtype=float)
        N = Q.shape[0]
        # from the tool back to the root: v <- t_k + R_k motion_k(q_k) v, on the three
        # coordinate arrays (elementwise numpy is several times faster than stacked matmul)
        x, y, z = (np.full(N, c) for c in self.tip)
        for k in range(self.n - 1, -1, -1):
            ax, ay, az = self.axes[k]
            q = Q[:, k]
            if skip_base and k == 0:
                pass
            elif self.prismatic[k]:
                x, y, z = x + ax * q, y + ay * q, z + az * q
            else:  # Rodrigues on vectors: v c + (a x v) s + a (a . v)(1 - c)
                c, s = np.cos(q), np.sin(q)
                d = (ax * x + ay * y + az * z) * (1.0 - c)
                x, y, z = (
                    x * c + (ay * z - az * y) * s + ax * d,
                    y * c + (az * x - ax * z) * s + ay * d,
                    z * c + (ax * y - ay * x) * s + az * d,
                )
            (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = self.rotations[k]
            tx, ty, tz = self.translations[k]
            x, y, z = (
                r00 * x + r01 * y + r02 * z + tx,
                r10 * x + r11 * y + r12 * z + ty,
                r20 * x + r21 * y + r22 * z + tz,
            )
        return np.stack([x, y, z], axis=1)
