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

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.errors import FtpinError

__all__ = ["INERT_TOL", "SINGLE_TRIG_ERROR", "KinematicChain", "rotation_about"]

FloatArray = NDArray[np.float64]

SINGLE_TRIG_ERROR = 1e-6
"""Bound on the tool-point error of ``positions(..., single_trig=True)`` [m per m of reach]
(float32 cos and sin: a relative error of about 6e-8 each, over at most a few tens of joints)."""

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

    def positions(
        self, Q: FloatArray, *, skip_base: bool = False, single_trig: bool = False
    ) -> FloatArray:
        """Tool positions (N, 3) [m] in the world frame for configurations Q (N, n).

        Args:
            Q: Configurations [rad | m], one column per joint.
            skip_base: Treat the first joint as held at 0 (its motion is applied afterwards
                by rotating the points about :attr:`base_axis`).
            single_trig: Evaluate cos and sin in float32 (about 7 times faster than float64;
                a relative error below 1e-7 per joint, so the points move by less than
                :data:`SINGLE_TRIG_ERROR` per metre of reach). The workspace methods use
                it: their cells are millimetres or more.
        """
        Q = np.asarray(Q, dtype=float)
        N = Q.shape[0]
        # from the tool back to the root: v <- t_k + R_k motion_k(q_k) v, on the three
        # coordinate arrays (elementwise numpy is several times faster than stacked matmul);
        # terms with zero coefficients are skipped, and v stays three scalars while no
        # sampled joint has moved it (e.g. a tool point on the last joint's axis)
        v: list[Any] = [float(c) for c in self.tip]
        for k in range(self.n - 1, -1, -1):
            q = Q[:, k]
            if skip_base and k == 0:
                pass
            elif self.prismatic[k]:
                v = [_add(v[i], _scaled(float(self.axes[k][i]), q)) for i in range(3)]
            else:
                v = _rotated(self.axes[k], v, q.astype(np.float32) if single_trig else q)
            v = _placed(self.rotations[k], self.translations[k], v)
        return np.stack([np.broadcast_to(np.asarray(c, dtype=float), (N,)) for c in v], axis=1)

    def _rotation_axis(self) -> FloatArray:
        """:attr:`base_axis`, or an FtpinError when the first joint is not revolute."""
        axis = self.base_axis
        if axis is None:
            raise FtpinError("the first joint is prismatic: there is no base axis to rotate about")
        return axis

    def rotate_about_base(self, P: FloatArray, angle: FloatArray | float) -> FloatArray:
        """World points P (..., 3) [m] rotated about :attr:`base_axis` by ``angle`` [rad]
        (broadcast against P's leading shape): Rodrigues' formula about the axis through
        :attr:`base_point`.

        Raises:
            FtpinError: The first joint is not revolute (no base axis).
        """
        axis = self._rotation_axis()
        ax, ay, az = axis
        v = np.asarray(P, dtype=float) - self.base_point
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        d = (ax * x + ay * y + az * z) * (1 - np.cos(angle))
        c, s = np.cos(angle), np.sin(angle)
        out = np.empty((*np.broadcast_shapes(x.shape, np.shape(angle)), 3))
        out[..., 0] = x * c + (ay * z - az * y) * s + ax * d
        out[..., 1] = y * c + (az * x - ax * z) * s + ay * d
        out[..., 2] = z * c + (ax * y - ay * x) * s + az * d
        return out + self.base_point

    def rotated_about_base(self, P: FloatArray, angles: Sequence[float]) -> Iterator[FloatArray]:
        """World points P (N, 3) [m] rotated about :attr:`base_axis` by each of ``angles``
        [rad], one (N, 3) array per angle: P' = b + (a·v) a + cos θ (v − (a·v) a) +
        sin θ (a × v) with v = P − b, the three parts computed once.

        Raises:
            FtpinError: The first joint is not revolute (no base axis).
        """
        axis = self._rotation_axis()
        v = np.asarray(P, dtype=float) - self.base_point
        fixed = (v @ axis)[:, None] * axis
        normal = v - fixed
        fixed += self.base_point
        across = np.cross(axis, v)
        for th in angles:
            yield fixed + math.cos(th) * normal + math.sin(th) * across


def _snap(c: float) -> float:
    """0, 1 or -1 when ``c`` is within 1e-15 of them (placements from URDF rpy), else c."""
    for r in (0.0, 1.0, -1.0):
        if abs(c - r) <= 1e-15:
            return r
    return c


def _scaled(c: float, x: Any) -> Any:
    """c x, without a multiplication for c in {0, 1, -1} (None for 0)."""
    c = _snap(c)
    if c == 0.0:
        return None
    return x if c == 1.0 else (-x if c == -1.0 else c * x)


def _add(a: Any, b: Any) -> Any:
    """a + b where None stands for an exact zero."""
    if a is None:
        return b
    return a if b is None else a + b


def _lin(coefs: Any, v: list[Any], const: float = 0.0) -> Any:
    """sum_i coefs[i] v[i] + const, skipping zero terms (0.0 when nothing is left)."""
    out = None
    for c, x in zip(coefs, v, strict=True):
        out = _add(out, _scaled(float(c), x))
    if _snap(const) != 0.0:
        out = _add(out, float(const))
    return 0.0 if out is None else out


def _placed(R: FloatArray, t: FloatArray, v: list[Any]) -> list[Any]:
    """R v + t on coordinate arrays (or scalars)."""
    return [_lin(R[i], v, float(t[i])) for i in range(3)]


def _rotated(a: FloatArray, v: list[Any], q: Any) -> list[Any]:
    """Rodrigues on vectors: v c + (a x v) s + a (a . v)(1 - c), for angles q (N,) [rad].

    A coordinate axis leaves its own component alone and turns the other two in the plane;
    a constant v on the axis (e.g. a tool point on the last joint's axis) is not moved.
    """
    scalar = all(np.ndim(x) == 0 for x in v)
    if scalar and np.linalg.norm(np.cross(a, np.array(v, dtype=float))) <= 1e-15:
        return v
    c = np.cos(q).astype(np.float64, copy=False)
    s = np.sin(q).astype(np.float64, copy=False)
    axis = [_snap(float(x)) for x in a]
    nz = [i for i in range(3) if axis[i] != 0.0]
    if len(nz) == 1:
        k = nz[0]
        i, j = (k + 1) % 3, (k + 2) % 3
        sign = axis[k]  # rotation about -e_k is rotation about e_k by -q
        vi, vj = v[i], v[j]
        out = list(v)
        out[i] = _add(_mul(vi, c), _neg(_mul(vj, s), sign > 0))
        out[j] = _add(_mul(vj, c), _neg(_mul(vi, s), sign < 0))
        return out
    ax, ay, az = (float(x) for x in a)
    x, y, z = (np.asarray(t, dtype=float) for t in v)
    d = (ax * x + ay * y + az * z) * (1.0 - c)
    return [
        x * c + (ay * z - az * y) * s + ax * d,
        y * c + (az * x - ax * z) * s + ay * d,
        z * c + (ax * y - ay * x) * s + az * d,
    ]


def _mul(x: Any, c: Any) -> Any:
    """x c, None when x is an exact scalar zero."""
    if np.ndim(x) == 0 and float(x) == 0.0:
        return None
    return x * c


def _neg(x: Any, negate: bool) -> Any:
    if x is None:
        return None
    return -x if negate else x
