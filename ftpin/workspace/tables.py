"""The post-failure tables of the general workspace method, and the tolerant cells they give.

docs/theory.md §7.3. The failure passes mark, per failure set F, the pairs (key of x(q),
bins of the lock angles q_F) that samples q of Φ reach. The tables depend on Φ and on the
lattices of lock-angle bins, not on the artificial limits A, so one set of tables gives the
tolerant cells of every A whose lock ranges lie on the lattices (the optimiser builds them
once, docs/theory.md §7.6). A cell is tolerant to F when its centre passes the *corner
rule* (:meth:`ftpin.workspace.TaskGrid.corner_cells`) for every bin its lock range needs
(:meth:`~ftpin.workspace.marks.Lattice.required`):

* ``"frame"`` (the base joint locked): the rotated centre, for lock angles through A_0, in
  the fine cells of W_F(0) (the set with the base at 0);
* ``"cylinder"``: the rings about the centre's nearest ring corner, at its nearest azimuth
  bin edge, in the set swept by the healthy base joint over Φ_0;
* ``"cells"``: the cells of ``grid.subgrid(1)`` about the centre (the centres are their
  corners).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ftpin import limits as ftpin_limits
from ftpin.workspace.chain import reach_bound
from ftpin.workspace.chunks import LockSet, SamplingProblem
from ftpin.workspace.cylinder import Cylinder
from ftpin.workspace.joint_limits import JointLimits
from ftpin.workspace.marks import required_bins, unpack

__all__ = ["CYLINDER_BLOCK", "FRAME_BLOCK", "FailureTables", "tolerant_cells"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
WordArray = NDArray[np.uint64]

CYLINDER_BLOCK = 1 << 22
"""``uint64`` words of the cylinder tables swept at once (32 MB of temporaries)."""

FRAME_BLOCK = 16
"""Lock angles of the base joint between two prunings of the cells still tolerant."""


@dataclass(frozen=True)
class FailureTables:
    """The mark tables of the failure passes.

    Attributes:
        problem: What was sampled (the sets, their lattices, keys and rows).
        tables: One ``uint64`` table per set of ``problem.sets``.
        samples: Effective joint-space samples per pass.
        fk_seconds: Time in forward kinematics [s].
        other_seconds: Time in keys, marking and reductions [s].
    """

    problem: SamplingProblem
    tables: tuple[WordArray, ...]
    samples: dict[str, int]
    fk_seconds: float = 0.0
    other_seconds: float = 0.0

    def tolerant(self, art: JointLimits, cells: BoolArray) -> dict[tuple[int, ...], BoolArray]:
        """Per failure set, the (size,) cells among ``cells`` tolerant to it under the
        artificial limits ``art`` (their lock ranges on the lattices, one turn per
        full-circle joint)."""
        return tolerant_cells(
            self.problem, zip(self.problem.sets, self.tables, strict=True), art, cells
        )


def tolerant_cells(
    p: SamplingProblem,
    sets: Iterable[tuple[LockSet, WordArray]],
    art: JointLimits,
    cells: BoolArray,
) -> dict[tuple[int, ...], BoolArray]:
    """The (size,) cells among ``cells`` tolerant to each set of ``sets`` (with its table)
    under the artificial limits ``art`` (see the module docstring)."""
    ids = np.flatnonzero(cells)
    centres = p.world(ids)
    out = {}
    for s, table in sets:
        ranges = [(art.lower[k], art.upper[k], p.phys.lower[k], p.phys.upper[k]) for k in s.binned]
        req = required_bins(s.lattices, ranges)
        mask = np.zeros(p.grid.size, dtype=bool)
        if s.kind == "frame":
            mask[ids] = _frame(p, s, table, req, art, centres)
        elif s.kind == "cylinder":
            mask[ids] = _cylinder(p, s, table, req, centres)
        else:
            keys = p.grid.subgrid(1).corner_cells(centres)
            rows = np.where(keys >= 0, p.cell_rows[np.maximum(keys, 0)], -1)
            mask[ids] = _all_marked(table, req, rows, int(p.cell_rows.max()) + 1)
        out[s.joints] = mask
    return out


def _all_marked(table: WordArray, req: BoolArray, rows: NDArray[np.int64], n: int) -> BoolArray:
    """Per point, whether every one of its key rows (N, c) of the ``n`` rows of ``table``
    has every required bin marked."""
    ok = np.asarray(unpack(table, n * req.size).reshape(n, req.size)[:, req].all(axis=1))
    return np.asarray(np.all((rows >= 0) & ok[np.maximum(rows, 0)], axis=1))


def _frame(
    p: SamplingProblem,
    s: LockSet,
    table: WordArray,
    req: BoolArray,
    art: JointLimits,
    centres: FloatArray,
) -> BoolArray:
    """Centres x whose rotation by −θ0 passes the corner rule in the fine cells of W_F(0)
    (for every required bin of the other joints) for every test angle θ0 of A_0:
    W_F(θ0) = R(θ0) W_F(0), so x ∈ W_F(θ0) ⇔ R(−θ0) x ∈ W_F(0). A cell out for one angle
    stays out, so each block of angles rotates only the cells still in."""
    fine = p.fine
    ok = np.asarray(unpack(table, fine.size * req.size).reshape(fine.size, req.size)[:, req].all(1))
    span = art.upper[0] - art.lower[0]
    rho = reach_bound(p.chain, p.phys, 0)  # steps that move the farthest cell by h / 2
    m = min(
        ftpin_limits.MAX_LOCK_BINS * 4,
        max(2, math.ceil(span * rho / (0.5 * p.grid.resolution)) + 1),
    )
    angles = np.linspace(art.lower[0], art.upper[0], m)
    keep = np.ones(len(centres), dtype=bool)
    alive = np.arange(len(centres))
    for a in range(0, m, FRAME_BLOCK):
        if not alive.size:
            break
        block = angles[a : a + FRAME_BLOCK]
        pts = p.chain.rotate_about_base(centres[alive][None], -block[:, None]).reshape(-1, 3)
        keys = fine.corner_cells(pts)
        good = np.all((keys >= 0) & ok[np.maximum(keys, 0)], axis=1)
        good = good.reshape(block.size, alive.size).all(axis=0)
        keep[alive[~good]] = False
        alive = alive[good]
    return keep


def _cylinder(
    p: SamplingProblem, s: LockSet, table: WordArray, req: BoolArray, centres: FloatArray
) -> BoolArray:
    """Centres whose nearest ring corner and azimuth edge are in the sets swept by the base
    joint over Φ_0, for every required bin.

    Per ring: each required bin's azimuths swept over Φ_0 (the bins meeting the swept set,
    :meth:`Cylinder.sweep`), the edges between two such bins kept, AND over the bins; then
    each centre's corner rings at its edge.
    """
    cyl = p.cylinder
    if cyl is None:  # pragma: no cover - the problem's sets say "cylinder" only with one
        raise ValueError("cylinder tables of a problem without a cylinder")
    rings, edge = cyl.corners(centres)
    rows = np.where(rings >= 0, p.ring_rows[np.maximum(rings, 0)], -1)
    if cyl.azimuths == 1:  # a full-circle base: a ring is in a set or not
        return _all_marked(table, req, rows, int(p.ring_rows.max()) + 1)
    n = int(p.ring_rows.max()) + 1
    T = table.reshape(n, req.size, cyl.words)
    ok = np.zeros((n, cyl.words), dtype=np.uint64)
    block = max(1, CYLINDER_BLOCK // (req.size * cyl.words))
    for a in range(0, n, block):
        swept = cyl.sweep(T[a : a + block][:, req], p.phys.lower[0], p.phys.upper[0])
        ok[a : a + block] = np.bitwise_and.reduce(swept & cyl.roll(swept, 1), axis=1)
    bits = Cylinder.bit(ok, np.maximum(rows, 0), edge[:, None])
    return np.asarray(np.all((rows >= 0) & bits, axis=1))
