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
distance, :data:`SCAN` angles per mirror interval, plus the ends of A_2, with the margins
into the ranges interpolated between consecutive angles). Membership is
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

SCAN = 64
"""Elbow angles scanned per point and per mirror interval in the test of W; between two
consecutive angles the margins of θ1, θ2 and θ3 into their ranges are interpolated linearly,
so a point whose valid elbow angles fall between two of them is found (64 and 640 give the
same cells on the tests' limit sets)."""
_TWO_PI = 2.0 * math.pi


def interval_cos_range(a: float, b: float, phi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """min and max of cos(θ − φ) over θ ∈ [a, b] (b − a ≤ 2π), elementwise in φ."""
    ca, cb = np.cos(a - phi), np.cos(b - phi)
    lo, hi = np.minimum(ca, cb), np.maximum(ca, cb)
    hi = np.where(_in_interval(phi, a, b), 1.0, hi)
    lo = np.where(_in_interval(phi + math.pi, a, b), -1.0, lo)
    return lo, hi


def _margin(x: FloatArray, a: float, b: float) -> FloatArray:
    """Signed circular distance [rad] of x into [a, b] (>= 0 inside, < 0 outside)."""
    y = np.mod(x - a, _TWO_PI)
    w = b - a
    return np.where(y <= w, np.minimum(y, w - y), -np.minimum(y - w, _TWO_PI - y))


def _linear_feasible(g0: FloatArray, g1: FloatArray) -> BoolArray:
    """Whether margins (k, M, S) that run linearly from g0 to g1 along each of S segments
    are all >= 0 at one point of some segment (per row M)."""
    slope = g1 - g0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -g0 / slope
    lower = np.max(np.where(slope > 0, t, np.where((slope == 0) & (g0 < 0), 2.0, 0.0)), axis=0)
    upper = np.min(np.where(slope < 0, t, 1.0), axis=0)
    return np.asarray(np.any(np.maximum(lower, 0.0) <= np.minimum(upper, 1.0), axis=1))


def _in_interval(x: FloatArray, a: float, b: float) -> BoolArray:
    """x ∈ [a, b] modulo 2π."""
    return np.mod(np.asarray(x) - a, _TWO_PI) <= (b - a) + 1e-12


def _paint(
    start: FloatArray, end: FloatArray, row: NDArray[np.intp], rows: int, bins: int
) -> BoolArray:
    """(rows, bins) azimuth bins whose centres lie in an arc [start, end] [rad] of their row."""
    d = _TWO_PI / bins
    s = np.ceil(start / d - 0.5).astype(np.int64)
    length = np.floor(end / d - 0.5).astype(np.int64) - s + 1
    full = length >= bins
    s, length, row = np.mod(s, bins), np.clip(length, 0, bins), row
    keep = (length > 0) & ~full
    width = 2 * bins + 1
    diff = np.bincount(row[keep] * width + s[keep], minlength=rows * width)
    diff -= np.bincount(row[keep] * width + s[keep] + length[keep], minlength=rows * width)
    cs = np.cumsum(diff.reshape(rows, width), axis=1)
    out = (cs[:, :bins] + cs[:, bins : 2 * bins]) > 0
    out[np.unique(row[full])] = True
    return np.asarray(out, dtype=bool)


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
        inner, outer = self.annulus(k, lim)
        return (r >= inner) & (r <= outer)

    def annulus(self, k: int, lim: JointLimits) -> tuple[float, float]:
        """Inner and outer radius [m] of ⋂_{θ ∈ A_k} W_k(θ) about joint 1, k = 1 or 2."""
        l1, l2, l3 = self.lengths
        lo, hi = interval_cos_range(*self.angle_ranges(lim)[k], np.zeros(1))
        # |a + b e^{iθ}| over A_k: c = l1 + l2 e^{iθ2} (k = 1), L = l2 + l3 e^{iθ3} (k = 2)
        a, b, free = (l1, l2, l3) if k == 1 else (l2, l3, l1)
        d = [math.sqrt(max(a**2 + b**2 + 2 * a * b * float(x[0]), 0.0)) for x in (lo, hi)]
        return max(abs(d[0] - free), abs(d[1] - free)), d[0] + free

    def in_workspace(
        self, points: FloatArray, lim: JointLimits, resolution: float, chunk: int = 4_000
    ) -> BoolArray:
        """Points (M, 2) in W = x(A) (see the module docstring).

        For a point at distance r from joint 1, only elbow angles with
        ``| |c(θ2)| − l3 | ≤ r ≤ |c(θ2)| + l3`` can reach it: cos θ2 lies in an interval, so θ2 in
        two mirror intervals, each scanned at :data:`SCAN` angles (plus the ends of A_2); a
        point is in W when the margins of θ2 (also of its reach), θ1 and θ3 into their
        ranges are all >= 0 at a scanned angle or, interpolated linearly, between two
        consecutive ones. ``resolution`` is unused (the scan adapts to each point).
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
            al = np.arccos(np.clip(cos_al, -1.0, 1.0))
            m2 = np.minimum(1.0 - np.abs(cos_al), _margin(t2, a2, b2))
            hit = np.zeros(P.shape[0], dtype=bool)
            for sign in (1.0, -1.0):
                u_arg = np.angle(p)[:, None] + sign * al
                t1 = u_arg - np.angle(c)
                t3 = np.angle(p[:, None] - rho * np.exp(1j * u_arg)) - t1 - t2
                m = np.stack([m2, _margin(t1, a1, b1), _margin(t3, a3, b3)])
                hit |= np.all(m >= 0, axis=0).any(axis=1)
                for run in (slice(0, SCAN), slice(SCAN, 2 * SCAN)):  # θ2 ascending, mirrored
                    hit |= _linear_feasible(m[:, :, run][..., :-1], m[:, :, run][..., 1:])
            out[s : s + chunk] = hit
        return out

    def ftw_area(
        self, lim: JointLimits, radii: int = 600, azimuths: int = 2048, scan: int = 1024
    ) -> float:
        """The FTW's area [m^2] (f = 1) by quadrature on a polar grid about joint 1.

        The rings span the radii that the annuli ⋂ W_2(θ) and ⋂ W_3(θ) leave (closed form),
        in ``radii`` steps; ⋂ W_1(θ) is tested at the centres of ``azimuths`` polar cells per
        ring (area r Δr Δφ each); W at radius r is S(r) ⊕ A_1, S(r) the azimuths reached with
        θ1 = 0 (the two circle-intersection branches over a scan of ``scan`` angles of A_2,
        consecutive valid angles joined into arcs), swept by A_1. The area is then a
        piecewise smooth function of the limits (a grid's cell count is piecewise constant):
        an optimiser's objective. Its error shrinks with the steps (the tests compare it
        with an independent pixel evaluation).
        """
        (in1, out1), (in2, out2) = self.annulus(1, lim), self.annulus(2, lim)
        r_lo, r_hi = max(in1, in2), min(out1, out2, sum(self.lengths))
        if r_hi <= r_lo:
            return 0.0
        dr, dphi = (r_hi - r_lo) / radii, 2 * math.pi / azimuths  # rings between the annuli
        r = r_lo + (np.arange(radii) + 0.5) * dr
        u = np.exp(1j * (np.arange(azimuths) + 0.5) * dphi)
        pts = (r[:, None] * u[None, :]).reshape(-1)
        pts = np.stack([pts.real + self.origin[0], pts.imag + self.origin[1]], axis=1)
        tol = self.tolerant(pts, 0, lim).reshape(radii, azimuths)
        rows = np.flatnonzero(tol.any(axis=1))
        if rows.size == 0:
            return 0.0
        w = self._w_rings(r[rows], lim, azimuths, scan)
        return float(np.sum(r[rows] * np.count_nonzero(w & tol[rows], axis=1)) * dr * dphi)

    def _w_rings(self, r: FloatArray, lim: JointLimits, bins: int, scan: int) -> BoolArray:
        """(len(r), bins) azimuth bins of W at the radii ``r`` (see :meth:`ftw_area`)."""
        (a1, b1), (a2, b2), (a3, b3) = self.angle_ranges(lim)
        l1, l2, l3 = self.lengths
        t2 = np.linspace(a2, b2, scan)
        c = l1 + l2 * np.exp(1j * t2)
        rho, arg_c = np.abs(c), np.angle(c)
        cos_b = (r[:, None] ** 2 + rho**2 - l3**2) / (2 * r[:, None] * np.maximum(rho, 1e-12))
        beta = np.arccos(np.clip(cos_b, -1.0, 1.0))
        reach = 1.0 - np.abs(cos_b)  # >= 0: the circles |q| = r and |q - c| = l3 meet
        rows = np.broadcast_to(np.arange(r.size)[:, None], beta.shape)
        arcs: list[tuple[FloatArray, FloatArray, NDArray[np.intp]]] = []
        for sign in (1.0, -1.0):
            phi = arg_c + sign * beta  # azimuth of the point at radius r with θ1 = 0
            t3 = np.angle(r[:, None] * np.exp(1j * phi) - c) - t2
            margin = np.minimum(reach, _margin(t3, a3, b3))  # >= 0: θ3 in A_3
            ok = margin >= 0
            d = np.angle(np.exp(1j * (phi[:, 1:] - phi[:, :-1])))  # to the next angle
            m0, m1 = margin[:, :-1], margin[:, 1:]
            # the arc between consecutive angles inside, or to where the margin crosses 0
            f = np.where(ok[:, :-1] & ok[:, 1:], 1.0, m0 / np.where(m0 != m1, m0 - m1, 1.0))
            f = np.where(ok[:, :-1] | ok[:, 1:], np.clip(f, 0.0, 1.0), 0.0)
            lead = np.where(ok[:, :-1], phi[:, :-1], phi[:, 1:])
            span = np.where(ok[:, :-1], f * d, -(1.0 - f) * d)
            use = ok[:, :-1] | ok[:, 1:]
            arcs.append((phi[ok], phi[ok], rows[ok]))
            lo, hi = lead + np.minimum(span, 0.0), lead + np.maximum(span, 0.0)
            arcs.append((lo[use], hi[use], rows[:, :-1][use]))
        start, end, row = (np.concatenate(v) for v in zip(*arcs, strict=True))
        return _paint(start + a1, end + b1, row, r.size, bins)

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
