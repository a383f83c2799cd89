"""The exact method for planar 3R arms whose physical joints are full circles.

docs/theory.md §7.2. With joint angles measured as absolute link directions
(θ_1 of link 1, θ_2 and θ_3 relative), the tool point relative to joint 1 is
p = l1 e^{iθ1} + l2 e^{i(θ1+θ2)} + l3 e^{i(θ1+θ2+θ3)}, and with the other joints free on the
full circle each post-failure workspace is an annulus (or a disk):

* W_1(θ) = { p : |l2 − l3| ≤ |p − l1 e^{iθ}| ≤ l2 + l3 },
* W_2(θ) = { p : ||c| − l3| ≤ |p| ≤ |c| + l3 }, c = l1 + l2 e^{iθ},
* W_3(θ) = { p : |l1 − L| ≤ |p| ≤ l1 + L }, L = |l2 + l3 e^{iθ}|.

Their intersections over θ ∈ A_k follow from the extremes of |p − l1 e^{iθ}|, |c| and L over
an interval, in closed form. Membership of W = x(A) is decided per point: for each θ2, θ1
and θ3 follow from a circle intersection (two branches), and p ∈ W when one branch has
θ1 ∈ A_1 and θ3 ∈ A_3 for some θ2 ∈ A_2 (a scan of the θ2 that can reach the point's
distance, :data:`SCAN` angles per mirror interval, plus the ends of A_2). Membership is
evaluated at cell centres, so areas are midpoint sums whose error shrinks with the
resolution (the tests compare two resolutions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.errors import PlanarArmError
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.joint_limits import JointLimits

__all__ = [
    "Planar3R",
    "interval_cos_range",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_AXIS_TOL = 1e-9

SCAN = 640
"""Elbow angles scanned per point and per mirror interval in the test of W."""
_TWO_PI = 2.0 * math.pi


def interval_cos_range(a: float, b: float, phi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """min and max of cos(θ − φ) over θ ∈ [a, b] (b − a ≤ 2π), elementwise in φ."""
    ca, cb = np.cos(a - phi), np.cos(b - phi)
    lo, hi = np.minimum(ca, cb), np.maximum(ca, cb)
    hi = np.where(_in_interval(phi, a, b), 1.0, hi)
    lo = np.where(_in_interval(phi + math.pi, a, b), -1.0, lo)
    return lo, hi


def _in_interval(x: FloatArray, a: float, b: float) -> BoolArray:
    """x ∈ [a, b] modulo 2π."""
    return np.mod(np.asarray(x) - a, _TWO_PI) <= (b - a) + 1e-12


@dataclass(frozen=True)
class Planar3R:
    """A planar 3R arm in the form of the closed forms.

    Attributes:
        lengths: l1, l2, l3 [m].
        origin: Joint 1 in the task plane [m] (task coordinates).
        signs: +1 when joint k turns counter-clockwise in the task plane, -1 otherwise.
        offsets: Direction of link k relative to link k-1 at q_k = 0 [rad].
    """

    lengths: tuple[float, float, float]
    origin: tuple[float, float]
    signs: tuple[float, float, float]
    offsets: tuple[float, float, float]

    @classmethod
    def from_arm(cls, arm: Arm, axes: tuple[int, ...], phys: JointLimits) -> Planar3R:
        """Recognise a planar 3R: three revolute joints, axes normal to the task plane.

        Raises:
            PlanarArmError: Not three revolute joints, a task that is not the plane normal
                to their axes, or a physical joint range that is not the full circle.
        """
        chain = KinematicChain.from_arm(arm)
        if arm.n != 3 or bool(np.any(chain.prismatic)) or len(axes) != 2:
            raise PlanarArmError(
                f"the exact method covers planar 3R arms with a 2-D task; {arm.name!r} has "
                f"{arm.n} joints ({', '.join(arm.joint_types)}); use method='sampled'"
            )
        normal = ({0, 1, 2} - set(axes)).pop()
        q0 = np.zeros(3)
        import pinocchio as pin

        data = arm.model.createData()
        pin.forwardKinematics(arm.model, data, arm.to_pinocchio(q0))
        pin.updateFramePlacements(arm.model, data)
        signs, points = [], []
        for k in range(3):
            M = data.oMi[k + 1]
            w = M.rotation @ chain.axes[k]
            inplane = [w[a] for a in axes]
            if max(abs(v) for v in inplane) > _AXIS_TOL:
                raise PlanarArmError(
                    f"joint {arm.joint_names[k]!r} does not turn about the normal of the task "
                    "plane; the exact method covers planar arms; use method='sampled'"
                )
            signs.append(1.0 if w[normal] > 0 else -1.0)
            points.append(np.array([M.translation[a] for a in axes]))
        tip = data.oMf[arm.tip_id].translation
        points.append(np.array([tip[a] for a in axes]))
        if not bool(np.all(phys.full_circle)):
            bad = [j for j, fc in zip(arm.joint_names, phys.full_circle, strict=True) if not fc]
            raise PlanarArmError(
                f"the closed forms need full-circle physical joints; {', '.join(bad)} "
                "are limited; use method='sampled'"
            )
        # orientation of the task plane: (axes[0], axes[1], normal) right-handed or not
        e = np.eye(3)
        handed = float(np.dot(np.cross(e[axes[0]], e[axes[1]]), e[normal]))
        signs = [s * handed for s in signs]
        links = [points[k + 1] - points[k] for k in range(3)]
        lengths = tuple(float(np.linalg.norm(v)) for v in links)
        if min(lengths) < 1e-9:
            raise PlanarArmError(f"{arm.name!r} has a zero-length link; use method='sampled'")
        dirs = [math.atan2(v[1], v[0]) for v in links]
        offsets = (dirs[0], dirs[1] - dirs[0], dirs[2] - dirs[1])
        return cls(
            (lengths[0], lengths[1], lengths[2]),
            (float(points[0][0]), float(points[0][1])),
            (signs[0], signs[1], signs[2]),
            offsets,
        )

    def angle_ranges(self, lim: JointLimits) -> list[tuple[float, float]]:
        """Artificial limits as ranges of the closed forms' angles θ_k = s_k q_k + β_k."""
        out = []
        for k in range(3):
            a, b = lim.lower[k], lim.upper[k]
            if self.signs[k] < 0:
                a, b = -b, -a
            out.append((a + self.offsets[k], b + self.offsets[k]))
        return out

    def positions(self, Q: FloatArray) -> FloatArray:
        """Tool points (N, 2) of joint configurations Q (N, 3) [rad] (the forward map)."""
        t = np.asarray(Q) * np.array(self.signs) + np.array(self.offsets)
        a = np.cumsum(t, axis=1)
        l1, l2, l3 = self.lengths
        z = l1 * np.exp(1j * a[:, 0]) + l2 * np.exp(1j * a[:, 1]) + l3 * np.exp(1j * a[:, 2])
        return np.stack([z.real, z.imag], axis=1) + np.array(self.origin)

    def tolerant(self, points: FloatArray, k: int, lim: JointLimits) -> BoolArray:
        """Points (M, 2) in ⋂_{θ ∈ A_k} W_k(θ) (joint index k = 0, 1, 2)."""
        p = (points[:, 0] - self.origin[0]) + 1j * (points[:, 1] - self.origin[1])
        r = np.abs(p)
        l1, l2, l3 = self.lengths
        a, b = self.angle_ranges(lim)[k]
        if k == 0:
            lo, hi = interval_cos_range(a, b, np.angle(p))
            d_min = np.sqrt(np.maximum(r**2 + l1**2 - 2 * r * l1 * hi, 0.0))
            d_max = np.sqrt(np.maximum(r**2 + l1**2 - 2 * r * l1 * lo, 0.0))
            return (d_min >= abs(l2 - l3)) & (d_max <= l2 + l3)
        if k == 1:
            lo, hi = interval_cos_range(a, b, np.zeros(1))
            c_min = math.sqrt(max(l1**2 + l2**2 + 2 * l1 * l2 * float(lo[0]), 0.0))
            c_max = math.sqrt(max(l1**2 + l2**2 + 2 * l1 * l2 * float(hi[0]), 0.0))
            inner = max(abs(c_min - l3), abs(c_max - l3))
            return (r >= inner) & (r <= c_min + l3)
        lo, hi = interval_cos_range(a, b, np.zeros(1))
        L_min = math.sqrt(max(l2**2 + l3**2 + 2 * l2 * l3 * float(lo[0]), 0.0))
        L_max = math.sqrt(max(l2**2 + l3**2 + 2 * l2 * l3 * float(hi[0]), 0.0))
        inner = max(abs(l1 - L_min), abs(l1 - L_max))
        return (r >= inner) & (r <= l1 + L_min)

    def in_workspace(
        self, points: FloatArray, lim: JointLimits, resolution: float, chunk: int = 4_000
    ) -> BoolArray:
        """Points (M, 2) in W = x(A) (see the module docstring).

        For a point at distance r from joint 1, only elbow angles with
        | |c(θ2)| − l3 | ≤ r ≤ |c(θ2)| + l3 can reach it: cos θ2 lies in an interval, so θ2 in
        two mirror intervals, each scanned at :data:`SCAN` angles (plus the ends of A_2).
        ``resolution`` is unused (the scan adapts to each point).
        """
        (a1, b1), (a2, b2), (a3, b3) = self.angle_ranges(lim)
        l1, l2, l3 = self.lengths
        u = np.linspace(0.0, 1.0, SCAN)
        out = np.zeros(points.shape[0], dtype=bool)
        for s in range(0, points.shape[0], chunk):
            P = points[s : s + chunk]
            p = (P[:, 0] - self.origin[0]) + 1j * (P[:, 1] - self.origin[1])
            r = np.maximum(np.abs(p), 1e-12)
            # |c|^2 = l1^2 + l2^2 + 2 l1 l2 cos θ2 within [(r - l3)^2, (r + l3)^2]
            k = 2 * l1 * l2
            lo = np.clip(((r - l3) ** 2 - l1**2 - l2**2) / k, -1.0, 1.0)
            hi = np.clip(((r + l3) ** 2 - l1**2 - l2**2) / k, -1.0, 1.0)
            alpha, beta = np.arccos(hi), np.arccos(lo)  # 0 <= alpha <= beta <= pi
            t = alpha[:, None] + (beta - alpha)[:, None] * u[None, :]
            ends = np.broadcast_to(np.array([a2, b2]), (P.shape[0], 2))
            t2 = np.concatenate([t, -t, ends], axis=1)  # (M, 2 SCAN + 2)
            c = l1 + l2 * np.exp(1j * t2)
            rho = np.abs(c)
            cos_al = (r[:, None] ** 2 + rho**2 - l3**2) / (2 * r[:, None] * rho)
            ok = (np.abs(cos_al) <= 1.0 + 1e-12) & _in_interval(t2, a2, b2)
            al = np.arccos(np.clip(cos_al, -1.0, 1.0))
            hit = np.zeros(P.shape[0], dtype=bool)
            for sign in (1.0, -1.0):
                u_arg = np.angle(p)[:, None] + sign * al
                t1 = u_arg - np.angle(c)
                t3 = np.angle(p[:, None] - rho * np.exp(1j * u_arg)) - t1 - t2
                good = ok & _in_interval(t1, a1, b1) & _in_interval(t3, a3, b3)
                hit |= good.any(axis=1)
            out[s : s + chunk] = hit
        return out

    def sets(
        self, grid: TaskGrid, art: JointLimits, failures: int, *, full_w: bool = True
    ) -> tuple[BoolArray, dict[tuple[int, ...], BoolArray]]:
        """W and the tolerant cells of each single failure on the grid's centres.

        ``full_w=False`` tests W only where every single failure is tolerated (enough for
        the FTW, and much faster); W then holds only those cells.

        With two failures one joint is left for a 2-D task: every W_kl(θ) is a curve and
        the FTW has zero area, so the tolerant sets of pairs are empty.
        """
        pts = grid.centres()
        tol: dict[tuple[int, ...], BoolArray] = {(k,): self.tolerant(pts, k, art) for k in range(3)}
        cand = np.ones(grid.size, dtype=bool)
        for v in tol.values():
            cand &= v
        l1, l2, l3 = self.lengths
        r = np.hypot(pts[:, 0] - self.origin[0], pts[:, 1] - self.origin[1])
        inside = r <= l1 + l2 + l3
        if not full_w:
            inside &= cand
        w = np.zeros(grid.size, dtype=bool)
        ids = np.flatnonzero(inside)
        w[ids] = self.in_workspace(pts[ids], art, grid.resolution)
        if failures >= 2:
            for pair in ((0, 1), (0, 2), (1, 2)):
                tol[pair] = np.zeros(grid.size, dtype=bool)
        return w, tol
