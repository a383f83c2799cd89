"""Batched forward kinematics of an arm's tool point, in numpy.

The failure-tolerant workspace needs the tool position at tens of millions of
configurations. Pinocchio evaluates one configuration per call from Python (about 2 µs of
call overhead each); the arm's chain is a fixed product of constant placements and one-axis
joint motions, which numpy evaluates for a whole batch at once. :class:`KinematicChain` reads
those constants from :attr:`ftpin.Arm.model` (joint placements, motion subspaces, the tool
frame's placement), so it is exactly Pinocchio's kinematics; the tests compare the two.

A mimic joint of the arm (:attr:`ftpin.Arm.mimics`) is a joint of the chain driven by its
leader's column: q_follower = multiplier · q_leader + offset.

It also records the structure the workspace methods exploit (docs/theory.md §7.3):
joints that never move the tool point (their axis passes through it) and a first joint whose
axis is fixed in the world (a locked base joint only rotates the post-failure workspace).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.errors import FtpinError

__all__ = ["INERT_TOL", "SINGLE_TRIG_ERROR", "KinematicChain", "reach_bound"]

FloatArray = NDArray[np.float64]

SINGLE_TRIG_ERROR = 1e-6
"""Bound on the tool-point error of ``positions(..., single_trig=True)`` [m per m of reach]
(float32 cos and sin: a relative error of about 6e-8 each, over at most a few tens of joints)."""

INERT_TOL = 1e-9
"""A joint is *inert* for the tool position when its position-Jacobian column is below this
[m/rad or m/m] at every probe configuration (its axis passes through the tool point)."""


@dataclass(frozen=True)
class KinematicChain:
    """The arm's serial chain as constants for batched forward kinematics.

    Chain joint j (a Pinocchio joint of :attr:`ftpin.Arm.model`: an arm joint or a mimic
    joint) moves its child by ``placement_j * motion_j(q)`` with q = ``scale_j *
    Q[:, column_j] + shift_j``: a rotation about (revolute, continuous) or a translation
    along (prismatic) the unit axis of its motion subspace.

    Attributes:
        rotations: (m, 3, 3) rotation of each joint placement in its parent joint's frame.
        translations: (m, 3) translation of each joint placement [m].
        axes: (m, 3) unit joint axes in the joint's own frame.
        prismatic: (m,) True for prismatic chain joints.
        column: (m,) the arm joint (column of a configuration) driving each chain joint.
        scale: (m,) its multiplier (1 for an arm joint, the mimic multiplier for a follower).
        shift: (m,) its offset [rad | m].
        tip: (3,) tool point in the last joint's frame [m].
        inert: (n,) True for arm joints that never move the tool point (:data:`INERT_TOL`).
        base_axis: World axis of the first joint when it is revolute and drives no other
            chain joint (its axis is fixed in the world), else ``None``.
        base_point: A point on that axis [m] (world).
    """

    rotations: FloatArray
    translations: FloatArray
    axes: FloatArray
    prismatic: NDArray[np.bool_]
    column: NDArray[np.intp]
    scale: FloatArray
    shift: FloatArray
    tip: FloatArray
    inert: NDArray[np.bool_]
    base_axis: FloatArray | None
    base_point: FloatArray

    @property
    def n(self) -> int:
        """Number of arm joints (columns of a configuration)."""
        return int(self.inert.shape[0])

    @property
    def mimic(self) -> bool:
        """Whether some chain joint is a mimic joint."""
        return len(self.column) != self.n

    @classmethod
    def from_arm(cls, arm: Arm) -> KinematicChain:
        """Read the chain of ``arm`` (a serial chain from the root to :attr:`Arm.tip`).

        Raises:
            FtpinError: A joint has more than one degree of freedom, or the model is not a
                serial chain ending at the tool frame.
        """
        model, names = arm.model, arm.joint_names
        m = model.njoints - 1
        if any(int(model.parents[j]) != j - 1 for j in range(1, m + 1)):
            raise FtpinError(
                f"arm {arm.name!r}: the workspace methods need a serial chain of the arm's "
                "joints (each joint's parent is the previous one)"
            )
        mimics = {f.follower: f for f in arm.mimics}
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        rot, tra, axes = np.empty((m, 3, 3)), np.empty((m, 3)), np.empty((m, 3))
        pris, col, scale, shift = np.zeros(m, dtype=bool), [], np.ones(m), np.zeros(m)
        for j in range(m):
            name = model.names[j + 1]
            f = mimics.get(name)
            if f is None and model.joints[j + 1].nv != 1:
                raise FtpinError(
                    f"joint {name!r} has {model.joints[j + 1].nv} degrees of freedom; the "
                    "workspace methods handle one-axis joints (revolute, continuous, prismatic)"
                )
            col.append(names.index(f.leader if f is not None else name))
            if f is not None:
                scale[j], shift[j] = f.multiplier, f.offset
            M = model.jointPlacements[j + 1]
            rot[j], tra[j] = M.rotation, M.translation
            S = np.asarray(data.joints[j + 1].S, dtype=float).reshape(6) / scale[j]
            pris[j] = bool(np.linalg.norm(S[3:]) < 0.5)
            axes[j] = S[:3] if pris[j] else S[3:]
        if int(model.frames[arm.tip_id].parentJoint) != m:
            raise FtpinError(f"tool frame {arm.tip!r} is not attached to the last arm joint")
        column = np.array(col, dtype=np.intp)
        own = not pris[0] and np.count_nonzero(column == 0) == 1
        tip = np.asarray(model.frames[arm.tip_id].placement.translation, dtype=float).copy()
        J = arm.jacobian(arm.sample(16, rng=np.random.default_rng(12345)), task="position")
        inert = np.all(np.linalg.norm(J, axis=1) < INERT_TOL, axis=0)
        base = rot[0] @ axes[0] if own else None
        return cls(rot, tra, axes, pris, column, scale, shift, tip, inert, base, tra[0].copy())

    def lever(self, phys: Any, k: int) -> float:
        """A bound on the tool's motion per unit of arm joint ``k`` [m/rad | 1] within the
        ranges ``phys`` (a :class:`~ftpin.workspace.JointLimits`): the reach from each chain
        joint it drives (:func:`reach_bound`; 1 for a prismatic one), times its multiplier."""
        rows = np.flatnonzero(self.column == k)
        return sum(
            abs(self.scale[j]) * (1.0 if self.prismatic[j] else reach_bound(self, phys, j))
            for j in rows.tolist()
        )

    def positions(
        self, Q: FloatArray, *, skip_base: bool = False, single_trig: bool = False
    ) -> FloatArray:
        """Tool positions (N, 3) [m] in the world frame for configurations Q (N, n).

        Args:
            Q: Configurations [rad | m], one column per arm joint.
            skip_base: Treat the first joint as held at 0 (its motion is applied afterwards
                by :meth:`rotate_about_base`).
            single_trig: Evaluate cos and sin in float32 (about 7 times faster than float64;
                a relative error below 1e-7 per joint, so the points move by less than
                :data:`SINGLE_TRIG_ERROR` per metre of reach). The workspace methods use
                it: their cells are millimetres or more.
        """
        Q = np.asarray(Q, dtype=float)
        # from the tool back to the root: v <- t_j + R_j motion_j(q_j) v, on the three
        # coordinate arrays (elementwise numpy is several times faster than stacked matmul);
        # zero terms are None and skipped, and v stays three scalars while no sampled joint
        # has moved it (e.g. a tool point on the last joint's axis)
        v: list[Any] = [_term(c, 1.0) for c in self.tip]
        for j in range(len(self.column) - 1, -1, -1):
            if not (skip_base and j == 0):
                q = Q[:, self.column[j]]
                if self.scale[j] != 1.0 or self.shift[j] != 0.0:
                    q = self.scale[j] * q + self.shift[j]
                if self.prismatic[j]:
                    v = [_sum(v[i], _term(self.axes[j][i], q)) for i in range(3)]
                else:
                    v = _rotated(self.axes[j], v, q.astype(np.float32) if single_trig else q)
            R, t = self.rotations[j], self.translations[j]
            v = [
                _sum(*(_term(R[i, c], v[c]) for c in range(3)), _term(t[i], 1.0)) for i in range(3)
            ]
        out = np.zeros((Q.shape[0], 3))
        for i in range(3):
            out[:, i] = 0.0 if v[i] is None else v[i]
        return out

    def rotate_about_base(self, P: FloatArray, angle: FloatArray | float) -> FloatArray:
        """World points P (..., 3) [m] rotated about :attr:`base_axis` by ``angle`` [rad]
        (broadcast against P's leading shape): Rodrigues' formula about the axis through
        :attr:`base_point`.

        Raises:
            FtpinError: The first joint is not revolute (no base axis).
        """
        if self.base_axis is None:
            raise FtpinError("the first joint is prismatic: there is no base axis to rotate about")
        ax, ay, az = self.base_axis
        v = np.asarray(P, dtype=float) - self.base_point
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        c, s = np.cos(angle), np.sin(angle)
        d = (ax * x + ay * y + az * z) * (1 - c)
        out = np.empty((*np.broadcast_shapes(x.shape, np.shape(angle)), 3))
        out[..., 0] = x * c + (ay * z - az * y) * s + ax * d
        out[..., 1] = y * c + (az * x - ax * z) * s + ay * d
        out[..., 2] = z * c + (ax * y - ay * x) * s + az * d
        return out + self.base_point


def reach_bound(chain: KinematicChain, phys: Any, start: int = 0) -> float:
    """A bound [m] on the distance from chain joint ``start``'s origin (the arm's joint
    ``start`` when it has no mimic joints) to the tool point within the ranges ``phys`` (a
    :class:`~ftpin.workspace.JointLimits`): the lengths of the placements after it, the tool
    offset and the largest travel of the prismatic joints from ``start`` on."""
    r = float(np.sum(np.linalg.norm(chain.translations[start + 1 :], axis=1)))
    for j in np.flatnonzero(chain.prismatic[start:]) + start:
        k = chain.column[j]
        ends = chain.scale[j] * np.array([phys.lower[k], phys.upper[k]]) + chain.shift[j]
        r += float(np.max(np.abs(ends)))
    return r + float(np.linalg.norm(chain.tip))


def _term(c: float, x: Any) -> Any:
    """c x without multiplying by 0 or ±1 (placements from URDF rpy are within 1e-15 of
    them); None (an exact zero) for c = 0 or x None."""
    c = float(c)
    for r in (0.0, 1.0, -1.0):
        c = r if abs(c - r) <= 1e-15 else c
    if c == 0.0 or x is None:
        return None
    return x if c == 1.0 else (-x if c == -1.0 else c * x)


def _sum(*terms: Any) -> Any:
    """The sum of the terms that are not None (None when all are)."""
    out = None
    for t in terms:
        if t is not None:
            out = t if out is None else out + t
    return out


def _rotated(a: FloatArray, v: list[Any], q: Any) -> list[Any]:
    """Rodrigues on vectors: v c + (a x v) s + a (a . v)(1 - c), for angles q (N,) [rad].

    A coordinate axis leaves its own component alone and turns the other two in the plane;
    a constant v on the axis (e.g. a tool point on the last joint's axis) is not moved.
    """
    if all(np.ndim(x) == 0 for x in v):
        w = np.array([0.0 if x is None else float(x) for x in v])
        if np.linalg.norm(np.cross(a, w)) <= 1e-15:
            return v
    c = np.cos(q).astype(np.float64, copy=False)
    s = np.sin(q).astype(np.float64, copy=False)
    nz = [i for i in range(3) if _term(a[i], 1.0) is not None]
    if len(nz) == 1:  # about ±e_k: rotation about -e_k is rotation about e_k by -q
        k = nz[0]
        i, j = (k + 1) % 3, (k + 2) % 3
        sign = 1.0 if a[k] > 0 else -1.0
        out = list(v)
        out[i] = _sum(_mul(v[i], c), _term(-sign, _mul(v[j], s)))
        out[j] = _sum(_mul(v[j], c), _term(sign, _mul(v[i], s)))
        return out
    ax, ay, az = (float(t) for t in a)
    x, y, z = (0.0 if t is None else np.asarray(t, dtype=float) for t in v)
    d = (ax * x + ay * y + az * z) * (1.0 - c)
    return [
        x * c + (ay * z - az * y) * s + ax * d,
        y * c + (az * x - ax * z) * s + ay * d,
        z * c + (ax * y - ay * x) * s + az * d,
    ]


def _mul(x: Any, c: Any) -> Any:
    return None if x is None else x * c
