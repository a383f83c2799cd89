"""The general workspace method: task-space cells hit by joint-space samples.

Works for any arm (revolute, continuous, prismatic and mimic joints, any n, any positional
task). docs/theory.md §7.3 states the method and its error:

* The W pass: uniform samples of the artificial box A = A_1 × … × A_n mark the fine cells
  they hit; a cell is in W when the fine cells about its centre are all hit (the corner
  rule), the cells the samples miss being sought by inverse kinematics.
* The failure passes: samples of the physical box Φ mark, per failure set F (|F| = 1 or 2
  locked joints), the pairs (key of x(q), bins of the lock angles q_F); a cell of W is
  *tolerant* to F when its centre passes the corner rule for every bin of A_F
  (:mod:`ftpin.workspace.tables`); the FTW is W ∩ the cells tolerant to every set.

Each sample belongs to every set F at once (it carries a value of every joint), so one pass
serves all failure sets. Marks only accumulate, so the estimate grows monotonically with the
number of samples; the rounds double the samples until the sets settle.

Structure exploited (the base joint: revolute, first, axis fixed in the world and normal to
the task plane or a 3-D task): a locked base joint only rotates the rest of the arm's
workspace ("frame" tables: the set with the base at 0, then rotated look-ups); with the base
healthy the other sets are swept by it ("cylinder" tables of rings about its axis and, for a
limited base, azimuth bins, :mod:`ftpin.workspace.cylinder`). Forward-kinematics samples of
the passes that sample the base are reused for :data:`BASE_ROTATIONS` random base angles.
Joints that never move the tool point are not sampled and impose no constraint.

Heavy loops are chunks of samples, each with its own ``numpy.random.SeedSequence``
(:mod:`ftpin.workspace.chunks`); on Dask, groups of chunks are OR-ed on the workers. OR is
order-free, so the result depends only on the seed and the chunk size, whether chunks run
in-process or on Dask workers, and however they are grouped.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin import limits as ftpin_limits
from ftpin.execution import Execution, Job, resolve_execution
from ftpin.progress import ProgressCallback, ProgressMeter, progress_meter
from ftpin.workspace.chain import KinematicChain, reach_bound
from ftpin.workspace.chunks import (
    ChunkTask,
    GroupTask,
    LockSet,
    SamplingProblem,
    group_marks,
    group_tasks,
    lock_share,
)
from ftpin.workspace.cylinder import Cylinder
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.inverse_kinematics import fill_missed
from ftpin.workspace.joint_limits import JointLimits
from ftpin.workspace.marks import Lattice, Marks, popcount, unpack
from ftpin.workspace.tables import FailureTables, tolerant_cells

__all__ = [
    "BASE_ROTATIONS",
    "CONVERGED",
    "DEFAULT_CHUNK",
    "GROUP_CHUNKS",
    "MAX_DOUBLINGS",
    "PAIR_BINS",
    "RADIAL_REFINE",
    "SUBCELLS",
    "SampledSets",
    "failure_sets",
    "failure_tables",
    "lock_bins",
    "reach_bound",
    "sample_sets",
]

BoolArray = NDArray[np.bool_]
CellSets = dict[tuple[int, ...], BoolArray]
"""Per failure set (joint indices), a (size,) boolean mask of grid cells."""

DEFAULT_CHUNK = 200_000
"""Joint-space samples per chunk (bounds the memory of one chunk to ~100 MB)."""

BASE_ROTATIONS = 4
"""Random base-joint angles applied to each forward-kinematics sample (see the module doc)."""

RADIAL_REFINE = {2: 8, 3: 2}
"""Rings about the base axis are this many times finer than the grid, for 2-D and 3-D
tasks."""

SUBCELLS = {2: 4, 3: 2}
"""W's hits and the sets with the base locked are marked on fine cells this many times
finer than the grid, for 2-D and 3-D tasks."""

PAIR_BINS = 48
"""At most this many lock-angle bins per joint for a pair of locked joints (f = 2)."""

GROUP_CHUNKS = 16
"""On Dask, a round's chunks go out in groups of at most this many consecutive chunks
(at least one group per worker), each OR-reduced on its worker
(:func:`ftpin.workspace.chunks.group_marks`): one table per group travels instead of one
per chunk. A group is up to about 0.8 s of work for the Panda, the most a worker computes
ahead of a pass's decision to stop; the next round's groups keep the workers busy to the end
of a round. Groups of 16 measured 4 % faster than groups of 8 on two workers, 32 no faster
still (docs/scaling.md). In-process every chunk is its own task. OR is order-free: the
tables are the same either way."""

CONVERGED = 0.01
"""The sampling of a pass stops when doubling its samples adds at most this share to the
cells tolerant to each of its failure sets (to the marks of each table, for tables of
every A) (or after :data:`MAX_DOUBLINGS`)."""

MAX_DOUBLINGS = 6
"""At most this many doublings of a pass's first sample count (a budget: the result reports
the FTW at half the samples, so an unsettled pass shows; 5 leaves 17 % of a thin tolerant
set of the spatial 4R of tests/test_workspace_cylinder.py unhit at 15 cm)."""


def lock_bins(
    chain: KinematicChain, phys: JointLimits, lim: JointLimits, resolution: float, cap: int
) -> tuple[int, ...]:
    """Lock-angle bins per joint over the ranges ``lim``: span L_k / h, at least 1, at most
    ``cap``; L_k is the tool's motion per unit of q_k (:meth:`KinematicChain.lever`), so a
    lock angle moving within a bin moves W_k(θ) by at most about one cell."""
    out = []
    for k in range(chain.n):
        lever = max(chain.lever(phys, k), resolution)
        out.append(int(min(cap, max(1, math.ceil(lim.span[k] * lever / resolution)))))
    return tuple(out)


def failure_sets(chain: KinematicChain, failures: int) -> list[tuple[int, ...]]:
    """Failure sets of 1..``failures`` joints among those that move the tool point."""
    active = [k for k in range(chain.n) if not chain.inert[k]]
    return [s for f in range(1, failures + 1) for s in combinations(active, f)]


@dataclass(frozen=True)
class SampledSets:
    """Result of :func:`sample_sets`.

    Attributes:
        w: (size,) cells of W.
        tolerant: Per failure set F, (size,) cells of W tolerant to it (W ∩ ⋂_θ W_F(θ)).
        tolerant_half: The same with the first half of the samples of each pass.
        samples: Effective joint-space samples per pass (``w``, ``frame``, ``cylinder``,
            ``cells``).
        fk_seconds: Time in forward kinematics [s].
        other_seconds: Time in cell look-up, marking and reductions [s].
        symmetry: What the base joint gave: ``"rotation"`` (a locked base joint rotates its
            set), ``"radial"`` (the others are symmetric about its axis) or ``"cylinder"``
            (they are swept by its limited range), or none.
    """

    w: BoolArray
    tolerant: CellSets
    tolerant_half: CellSets
    samples: dict[str, int]
    fk_seconds: float
    other_seconds: float
    symmetry: tuple[str, ...]


def _symmetry(
    chain: KinematicChain, grid: TaskGrid, phys: JointLimits, cylinder: bool
) -> tuple[str, ...]:
    """What the base joint allows (see :attr:`SampledSets.symmetry`)."""
    axis = chain.base_axis
    if axis is None or chain.inert[0]:
        return ()
    if not (grid.dim == 3 or all(abs(axis[a]) < 1e-12 for a in grid.axes)):
        return ()
    if phys.full_circle[0]:
        return ("rotation", "radial")
    return ("rotation", "cylinder") if cylinder else ("rotation",)


def _problem(
    chain: KinematicChain,
    grid: TaskGrid,
    art: JointLimits,
    phys: JointLimits,
    failures: int,
    symmetry: tuple[str, ...],
    support: BoolArray | None,
    over_phys: bool = False,
) -> SamplingProblem:
    """The sampling problem: the fine grid, every failure set with its kind and lattices
    (over A, one bin beyond each end; ``over_phys``: over Φ, for tables of every A) and
    the rows of the cells and rings about the centres of the ``support`` cells (``None``:
    the W pass's problem, without them)."""
    h, dim = grid.resolution, grid.dim
    sub = (
        SUBCELLS[dim] if grid.size * SUBCELLS[dim] ** dim <= ftpin_limits.MAX_WORKSPACE_CELLS else 1
    )
    lim = phys if over_phys else art
    caps = {1: ftpin_limits.MAX_LOCK_BINS, 2: PAIR_BINS}
    bins = {f: lock_bins(chain, phys, lim, h, cap) for f, cap in caps.items()}
    sets = []
    for s in failure_sets(chain, failures):
        kind = "cells"
        if "rotation" in symmetry and s[0] == 0:
            kind = "frame"
        elif "radial" in symmetry or ("cylinder" in symmetry and len(s) == 1):
            kind = "cylinder"
        lat = []
        for k in s[1:] if kind == "frame" else s:
            b = bins[len(s)][k]
            lo, hi = lim.lower[k], lim.upper[k]
            wrap = over_phys and bool(phys.full_circle[k])
            lat.append(
                Lattice(lo, (hi - lo) / b, b, wrap) if over_phys else Lattice.around(lo, hi, b)
            )
        sets.append(LockSet(kind, s, tuple(lat)))
    rot = BASE_ROTATIONS if "rotation" in symmetry else 1
    p = SamplingProblem(chain, grid, grid.subgrid(sub), art, phys, rot, tuple(sets))
    if support is None:
        return p
    centres = p.world(np.flatnonzero(support))
    out = replace(p, cell_rows=_rows(grid.subgrid(1).corner_cells(centres), grid.subgrid(1).size))
    if p.of("cylinder") and chain.base_axis is not None:
        radius = reach_bound(chain, phys) + 2 * h
        step = h / RADIAL_REFINE[dim]
        full = "radial" in symmetry
        cyl = Cylinder.around(chain.base_point, chain.base_axis, radius, step, dim, full)
        out = replace(out, cylinder=cyl, ring_rows=_rows(cyl.corners(centres)[0], cyl.rings))
    return out


def _rows(keys: NDArray[np.int64], size: int) -> NDArray[np.int64]:
    """Key id -> table row, numbering the keys used (-1 for the others)."""
    used = np.unique(keys[keys >= 0])
    rows = np.full(size, -1, dtype=np.int64)
    rows[used] = np.arange(used.size)
    return rows


def sample_sets(
    chain: KinematicChain,
    grid: TaskGrid,
    art: JointLimits,
    phys: JointLimits,
    *,
    failures: int,
    hits: float = 20.0,
    seed: int | None = 0,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | ProgressCallback | None = None,
    execution: Execution | None = None,
    cylinder: bool = True,
    tables: FailureTables | None = None,
) -> SampledSets:
    """Run the general method (see the module docstring).

    Args:
        chain: The arm's kinematics.
        grid: Task-space grid (its resolution fixes the lock-angle bins).
        art, phys: Artificial and physical limits.
        failures: 1 or 2.
        hits: Mean samples per cell (and per lock bin) each pass draws.
        seed: Random seed.
        chunk: Samples per chunk.
        progress: A :data:`ftpin.progress.ProgressCallback`, or the bar (``None``: on a
            terminal, ``True`` always, ``False`` never); over the samples of every pass.
        execution: Where the chunks run (:func:`ftpin.execution.resolve_execution`); default
            this process. The result does not depend on it: every chunk draws from its own
            ``SeedSequence`` child and the marks are OR-ed (order-free).
        cylinder: Use the cylindrical tables when the base joint allows them (limited
            range, axis normal to the task); ``False``: the grid-cell tables (the two check
            each other in the tests).
        tables: Failure tables of every A (:func:`failure_tables`) to use instead of the
            failure passes; W is then completed by inverse kinematics only where the FTW
            can be, and the half-sample sets are the final ones.

    Raises:
        LimitError: The mark tables would need more than ftpin.limits.MAX_WORKSPACE_BYTES,
            or the samples more than ftpin.limits.MAX_WORKSPACE_SAMPLES.
    """
    sym = _symmetry(chain, grid, phys, cylinder)
    s_w, s_fail = np.random.SeedSequence(seed).spawn(2)
    ex = execution if execution is not None else resolve_execution()
    with progress_meter(progress, "workspace", unit="sample") as meter:
        ball = _ball(chain, grid, phys)
        if tables is not None:
            p = replace(tables.problem, art=art)
            where = np.ones(grid.size, dtype=bool)
            for v in tables.tolerant(art, ball).values():
                where &= v
            if not where.any():  # early rejection: no cell can be in the FTW
                none = {s.joints: where for s in p.sets}
                return SampledSets(where, none, none, dict(tables.samples), 0.0, 0.0, sym)
            w, n_w, fk, other = _sample_w(p, ball, where, hits, s_w, chunk, meter, ex)
            tol = {k: v & w for k, v in tables.tolerant(art, where & w).items()}
            samples = {"w": n_w, **tables.samples}
            return SampledSets(w, tol, tol, samples, fk, other, sym)
        p = _problem(chain, grid, art, phys, failures, sym, None)
        w, n_w, fk, other = _sample_w(p, ball, ball, hits, s_w, chunk, meter, ex)
        p = _problem(chain, grid, art, phys, failures, sym, w)

        def measure(sets: list[LockSet], marks: list[Any]) -> dict[Any, Any]:
            return tolerant_cells(p, zip(sets, marks, strict=True), art, w)

        t, half = _failure_passes(p, measure, hits, s_fail, chunk, meter, ex)
        tol = {k: v & w for k, v in t.tolerant(art, w).items()}
        samples = {"w": n_w, **t.samples}
        return SampledSets(w, tol, half, samples, fk + t.fk_seconds, other + t.other_seconds, sym)


def failure_tables(
    chain: KinematicChain,
    grid: TaskGrid,
    phys: JointLimits,
    *,
    failures: int,
    hits: float = 20.0,
    seed: int | None = 0,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | ProgressCallback | None = None,
    execution: Execution | None = None,
) -> FailureTables:
    """The failure passes' tables for every artificial limits A ⊆ Φ: lock bins over Φ
    (wrapping on full-circle joints), keys about every cell within reach, samples of Φ;
    each pass doubles its samples until its tables' marks grow by at most
    :data:`CONVERGED`. :meth:`FailureTables.tolerant` then gives the tolerant cells of any
    A with its ends on the lattices (the optimiser's, docs/theory.md §7.6) in a fraction of
    a run's time; :func:`sample_sets` takes them as ``tables``.

    Raises:
        LimitError: As :func:`sample_sets`.
    """
    sym = _symmetry(chain, grid, phys, True)
    ex = execution if execution is not None else resolve_execution()
    with progress_meter(progress, "workspace tables", unit="sample") as meter:
        ball = _ball(chain, grid, phys)
        p = _problem(chain, grid, phys, phys, failures, sym, ball, over_phys=True)

        def measure(sets: list[LockSet], marks: list[Any]) -> dict[Any, Any]:
            return {s.joints: popcount(m) for s, m in zip(sets, marks, strict=True)}

        seq = np.random.SeedSequence(seed).spawn(2)[1]
        return _failure_passes(p, measure, hits, seq, chunk, meter, ex)[0]


def _ball(chain: KinematicChain, grid: TaskGrid, phys: JointLimits) -> BoolArray:
    """The cells whose centre lies within the arm's reach (plus a cell) of the base point."""
    c = np.array([chain.base_point[a] for a in grid.axes])
    r = reach_bound(chain, phys) + grid.resolution
    return np.asarray(np.linalg.norm(grid.centres() - c, axis=1) <= r)


def _sample_w(
    p: SamplingProblem,
    ball: BoolArray,
    where: BoolArray,
    hits: float,
    seq: np.random.SeedSequence,
    chunk: int,
    meter: ProgressMeter,
    ex: Execution,
) -> tuple[BoolArray, int, float, float]:
    """The W pass: ``hits`` samples of A per fine cell of the reach ball, the fine cells
    the samples miss sought by inverse kinematics about the cells of ``where``; W by the
    corner rule. Returns W, the effective samples and the FK and other times [s]."""
    n_w = _count(hits * np.count_nonzero(ball) * (p.fine.size / p.grid.size))
    acc = Marks(p.sizes("w"))
    tasks = _chunks("w", seq, math.ceil(n_w / p.rotations), chunk)
    ex.run(_groups_job(p, [tasks], acc, ex), progress=meter)
    t0 = time.perf_counter()
    fine_hits = fill_missed(p, unpack(acc.tables[0], p.fine.size), where, seq.spawn(1)[0])
    keys = p.fine.corner_cells(p.world(np.arange(p.grid.size)))
    w = np.all((keys >= 0) & fine_hits[np.maximum(keys, 0)], axis=1)
    return w, n_w, acc.fk, acc.other + time.perf_counter() - t0


def _failure_passes(
    p: SamplingProblem,
    measure: Callable[[list[LockSet], list[Any]], dict[Any, Any]],
    hits: float,
    seed: np.random.SeedSequence,
    chunk: int,
    meter: ProgressMeter,
    ex: Execution,
) -> tuple[FailureTables, dict[Any, Any]]:
    """Every failure pass of ``p`` in doubling rounds (on Dask at once), each until
    ``measure`` (of its sets and tables) settles (:data:`CONVERGED`): the tables, and the
    measure of the round before the last (at half the samples)."""
    _check_table_sizes(p)
    passes = []
    for kind, seq in zip(("frame", "cylinder", "cells"), seed.spawn(3), strict=True):
        sets = p.of(kind)
        if sets:
            worst = max(s.bins / lock_share(p, s.binned) for s in sets)
            keys = p.keys(kind)
            if kind == "cylinder" and p.cylinder:  # its samples land on every ring in reach
                reach = reach_bound(p.chain, p.phys)
                keys = max(keys // p.cylinder.azimuths, p.cylinder.rings_within(reach))
            rot = p.rotations if kind == "cells" else 1
            first = math.ceil(_count(hits * max(keys, 1) * worst) / rot)
            seqs = iter(seq.spawn(MAX_DOUBLINGS + 1))
            passes.append(_Pass(kind, sets, seqs, Marks(p.sizes(kind)), rot, first, measure))
    ex.run(
        *(_groups_job(p, ps.plan(chunk), ps.acc, ex, ps.settle) for ps in passes), progress=meter
    )
    tables = {s.joints: t for ps in passes for s, t in zip(ps.sets, ps.acc.tables, strict=True)}
    out = FailureTables(
        p,
        tuple(tables[s.joints] for s in p.sets),
        {ps.kind: ps.total * ps.rotations for ps in passes},
        sum(ps.acc.fk for ps in passes),
        sum(ps.acc.other + ps.t_other for ps in passes),
    )
    return out, {k: v for ps in passes for k, v in (ps.prev or ps.cur or {}).items()}


def _groups_job(
    problem: SamplingProblem,
    rounds: Iterator[Sequence[ChunkTask]] | list[list[ChunkTask]],
    acc: Marks,
    ex: Execution,
    settle: Callable[[], bool] | None = None,
) -> Job[SamplingProblem, GroupTask, Any]:
    """The chunks of ``rounds`` as one job whose marks are OR-ed into ``acc``, round after
    round; after each round ``settle()`` (if given) says whether to stop.

    In-process every chunk is its own task; on Dask a round's chunks go out in groups
    (:data:`GROUP_CHUNKS`). The execution layer draws a round only when it has room for it
    (in-process after the previous round has settled; on Dask while the previous round's
    last groups compute), and a stop cancels the groups drawn ahead: ``acc`` holds exactly
    the rounds settled, wherever the chunks ran.
    """
    dask = ex.client is not None

    def groups() -> Iterator[list[GroupTask]]:
        for tasks in rounds:
            per = max(ex.n_workers, math.ceil(len(tasks) / GROUP_CHUNKS)) if dask else len(tasks)
            yield group_tasks(tasks, per)

    def samples(g: GroupTask) -> float:
        return float(sum(c for _, c in g[1]))

    return Job(group_marks, groups(), problem, acc, settle, samples)


def _chunks(kind: str, seed: np.random.SeedSequence, total: int, chunk: int) -> list[ChunkTask]:
    n = max(1, math.ceil(total / chunk))
    sizes = [chunk] * (n - 1) + [total - chunk * (n - 1)]
    return [(kind, q, c) for q, c in zip(seed.spawn(n), sizes, strict=True)]


def _check_table_sizes(p: SamplingProblem) -> None:
    """Refuse mark tables of ``p`` over ``MAX_WORKSPACE_BYTES`` (before any sampling)."""
    need = sum(sum(p.sizes(k)) for k in ("frame", "cylinder", "cells")) // 8
    if need > ftpin_limits.MAX_WORKSPACE_BYTES:
        raise ftpin_limits.limit_error(
            f"the lock-angle tables at {p.grid.resolution:g} m ({len(p.sets)} failure sets) "
            f"need {need / 2**30:.2f} GiB; their size",
            need,
            "MAX_WORKSPACE_BYTES",
            unit="B",
            hint="use a coarser resolution or fewer failures",
        )


def _count(n: float) -> int:
    c = math.ceil(n)
    if c > ftpin_limits.MAX_WORKSPACE_SAMPLES:
        raise ftpin_limits.limit_error(
            "the samples this resolution needs",
            c,
            "MAX_WORKSPACE_SAMPLES",
            hint="use a coarser resolution or fewer failures",
        )
    return max(c, 1)


def _grown(cur: Any, prev: Any) -> float:
    """What a doubling added, as a share of the set (boolean cells) or of the count."""
    if isinstance(cur, np.ndarray):
        return int(np.count_nonzero(cur & ~prev)) / max(int(np.count_nonzero(cur)), 1)
    return float(cur - prev) / max(float(cur), 1.0)


@dataclass
class _Pass:
    """One pass's state across its doubling rounds."""

    kind: str
    sets: list[LockSet]
    seqs: Iterator[np.random.SeedSequence]
    acc: Marks
    rotations: int
    n: int  # FK samples of the round being marked (of the first round until one settles)
    measure: Callable[[list[LockSet], list[Any]], dict[Any, Any]]
    total: int = 0
    prev: dict[Any, Any] | None = None
    cur: dict[Any, Any] | None = None
    t_other: float = 0.0

    def plan(self, chunk: int) -> Iterator[list[ChunkTask]]:
        """The chunks of every round the pass may need, in order: the first count, then
        each round doubles the total, for at most :data:`MAX_DOUBLINGS` doublings and
        while within ``ftpin.limits.MAX_WORKSPACE_SAMPLES`` (past it the pass keeps what it
        has). Lazy: a round is drawn only when the stream needs it.

        Raises:
            LimitError: The first round is over ``MAX_WORKSPACE_SAMPLES``.
        """
        n, total = self.n, 0
        for r in range(MAX_DOUBLINGS + 1):
            if r and self.rotations * (total + n) > ftpin_limits.MAX_WORKSPACE_SAMPLES:
                return
            _count(self.rotations * (total + n))
            yield _chunks(self.kind, next(self.seqs), n, chunk)
            total += n
            n = total

    def settle(self) -> bool:
        """After a round: the measure now; whether the doubling added few enough
        (:data:`CONVERGED`) to stop."""
        self.total += self.n
        t0 = time.perf_counter()
        cur = self.measure(self.sets, self.acc.tables)
        self.t_other += time.perf_counter() - t0
        done = self.prev is not None and all(
            _grown(v, self.prev[k]) <= CONVERGED for k, v in cur.items()
        )
        if not done:
            self.prev, self.n = cur, self.total
        self.cur = cur
        return done
