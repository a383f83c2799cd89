"""The general workspace method: task-space cells hit by joint-space samples.

Works for any arm (revolute, continuous and prismatic joints, any n, any positional task).
docs/theory.md §7.3 states the method and its error:

* Pass 1 (W): uniform samples of the artificial box A = A_1 × … × A_n; a cell belongs to W
  when a sample's tool point falls in it.
* Pass 2 (post-failure sets): uniform samples of the physical box Φ. For a failure set F
  (|F| = 1 or 2 locked joints) the lock angles θ_F ∈ A_F are cut into bins of width
  Δθ_k ≤ h / L_k (L_k bounds the distance from joint k's axis to the tool point, so a lock
  angle moving within a bin moves W_F(θ) by at most about one cell). A sample q with
  q_F ∈ A_F marks the pair (cell of x(q), bin of q_F): x(q) ∈ W_F(θ) for θ = q_F. A cell of W
  is *tolerant* to F when every bin of A_F is marked, i.e. the cell meets W_F(θ) for lock
  angles in every bin; the FTW is W ∩ the cells tolerant to every set.

Each sample belongs to every set F at once (it carries a value of every joint), so one pass
serves all failure sets. The marks only accumulate, so the estimate grows monotonically with
the number of samples towards its limit at this resolution; that limit over-approximates
the true FTW by a boundary band of about one cell. Both are reported.

Structure exploited (the base joint: revolute, first, axis fixed in the world and normal to
the task plane or a 3-D task): a locked base joint only rotates the rest of the arm's
workspace ("frame" pass: the set with the base at 0, then rotated look-ups); with the base
healthy on the full circle the other sets are symmetric about its axis ("radial" tables of
distance[, height]); with the base healthy on a limited range they are swept by it
("cylinder" tables, :mod:`ftpin.workspace.cylinder`: samples with the base at 0, keyed by
ring, lock bins and azimuth bin, swept over Φ_0). Forward-kinematics samples of the W pass
are reused for :data:`BASE_ROTATIONS` random base angles. Joints that never move the tool
point are not sampled and impose no constraint.

Heavy loops are chunks of samples, each with its own ``numpy.random.SeedSequence``
(:mod:`ftpin.workspace.chunks`); on Dask, groups of chunks are OR-ed on the workers. OR is
order-free, so the result depends only on the seed and the chunk size, whether chunks run
in-process or on Dask workers, and however they are grouped.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin import limits as ftpin_limits
from ftpin.errors import FtpinError
from ftpin.execution import Execution, Job, resolve_execution
from ftpin.progress import ProgressCallback, ProgressMeter, progress_meter
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.chunks import (
    ChunkTask,
    GroupTask,
    SamplingProblem,
    group_marks,
    group_tasks,
    lock_share,
)
from ftpin.workspace.cylinder import Cylinder
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.inverse_kinematics import missed_cells
from ftpin.workspace.joint_limits import JointLimits
from ftpin.workspace.marks import PackedMarks, WordMarks, required_bins, worst_bins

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
    "centred_subgrid",
    "failure_sets",
    "lock_bins",
    "reach_bound",
    "sample_sets",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
CellSets = dict[tuple[int, ...], BoolArray]
"""Per failure set (joint indices), a (size,) boolean mask of grid cells."""

DEFAULT_CHUNK = 200_000
"""Joint-space samples per chunk (bounds the memory of one chunk to ~100 MB)."""

BASE_ROTATIONS = 4
"""Random base-joint angles applied to each forward-kinematics sample (see the module doc)."""

RADIAL_REFINE = {2: 8, 3: 2}
"""Radial cells of sets symmetric about the base axis are this many times finer than the
grid, for 2-D and 3-D tasks (the tables are small: one or two dimensions)."""

SUBCELLS = {2: 4, 3: 2}
"""Hit tables of W and of the sets found by rotation have this many cells per grid-cell
edge, for 2-D and 3-D tasks (a grid cell belongs to them when its centre's fine cell does)."""

PAIR_BINS = 48
"""At most this many lock-angle bins per joint for a pair of locked joints (f = 2)."""


def reach_bound(chain: KinematicChain, phys: JointLimits, start: int = 0) -> float:
    """A bound [m] on the distance from joint ``start``'s origin to the tool point.

    Sum of the lengths of the placements after it, the tool offset and the largest travel of
    the prismatic joints from ``start`` on.
    """
    r = float(np.sum(np.linalg.norm(chain.translations[start + 1 :], axis=1)))
    r += float(np.linalg.norm(chain.tip))
    for k in range(start, chain.n):
        if chain.prismatic[k]:
            r += max(abs(phys.lower[k]), abs(phys.upper[k]))
    return r


def lock_bins(
    chain: KinematicChain, phys: JointLimits, art: JointLimits, resolution: float, cap: int
) -> tuple[int, ...]:
    """Lock-angle bins per joint: span(A_k) L_k / h, at least 1, at most ``cap``.

    L_k is :func:`reach_bound` from joint k (for a prismatic joint the bin width is h itself).
    """
    out = []
    for k in range(chain.n):
        span = art.upper[k] - art.lower[k]
        lever = 1.0 if chain.prismatic[k] else max(reach_bound(chain, phys, k), resolution)
        out.append(int(min(cap, max(1, math.ceil(span * lever / resolution)))))
    return tuple(out)


def centred_subgrid(grid: TaskGrid, sub: int) -> TaskGrid:
    """The grid ``sub`` times finer than ``grid`` with a fine cell centred on every cell centre
    of ``grid``: a cell of ``grid`` then belongs to a set sampled on it when the fine cell about
    its centre does (docs/theory.md §7.3).

    For an even ``sub`` the fine grid is shifted by half a fine cell (one more fine cell per
    axis); without the shift a coarse centre would lie on a corner of fine cells and the fine
    cell taken for it would sit off-centre, shifting every set by h / (2 sub) per axis.
    """
    h = grid.resolution / sub
    if sub % 2 == 1:
        return TaskGrid(grid.axes, grid.origin, h, tuple(n * sub for n in grid.shape))
    origin = tuple(o - 0.5 * h for o in grid.origin)
    return TaskGrid(grid.axes, origin, h, tuple(n * sub + 1 for n in grid.shape))


def failure_sets(chain: KinematicChain, failures: int) -> list[tuple[int, ...]]:
    """Failure sets of 1..``failures`` joints among those that move the tool point."""
    active = [k for k in range(chain.n) if not chain.inert[k]]
    out: list[tuple[int, ...]] = []
    for f in range(1, failures + 1):
        out += list(combinations(active, f))
    return out


@dataclass(frozen=True)
class SampledSets:
    """Result of :func:`sample_sets`.

    Attributes:
        w: (size,) cells of W.
        tolerant: Per failure set F, (size,) cells of W that meet W_F(θ) for every lock
            angle θ ∈ A_F (at the lock-angle resolution).
        tolerant_half: The same with the first half of the samples of each pass.
        samples: Effective joint-space samples per pass (``w``, ``frame``, ``reach``).
        lock_bins: Lock-angle bins (or rotation look-ups) per failing joint.
        fk_seconds: Time in forward kinematics [s].
        other_seconds: Time in cell look-up, marking and reductions [s].
        symmetry: What the base joint gave: ``"rotation"`` (a locked base joint rotates its
            set), ``"radial"`` (the others are symmetric about its axis) or ``"cylinder"``
            (they are swept by its limited range), or none.
    """

    w: BoolArray
    tolerant: dict[tuple[int, ...], BoolArray]
    tolerant_half: dict[tuple[int, ...], BoolArray]
    samples: dict[str, int]
    lock_bins: tuple[int, ...]
    fk_seconds: float
    other_seconds: float
    symmetry: tuple[str, ...]


@dataclass(frozen=True)
class _Symmetry:
    """How the base joint is exploited: lookups by rotation, radial keys."""

    rotate: bool  # a locked base joint only rotates its post-failure set
    radial: bool  # base joint healthy on the full circle: the other sets are symmetric
    cylinder: bool  # base joint healthy on a limited range: the other sets are swept by it

    def names(self) -> tuple[str, ...]:
        on = (("rotation", self.rotate), ("radial", self.radial), ("cylinder", self.cylinder))
        return tuple(n for n, used in on if used)


def _symmetry(chain: KinematicChain, grid: TaskGrid, phys: JointLimits) -> _Symmetry:
    axis = chain.base_axis
    if axis is None or chain.inert[0]:
        return _Symmetry(False, False, False)
    normal_ok = grid.dim == 3 or all(abs(axis[a]) < 1e-12 for a in grid.axes)
    full = bool(phys.full_circle[0])
    return _Symmetry(normal_ok, normal_ok and full, normal_ok and not full)


GROUP_CHUNKS = 16
"""On Dask, a round's chunks go out in groups of at most this many consecutive chunks
(at least one group per worker), each OR-reduced on its worker
(:func:`ftpin.workspace.chunks.group_marks`): one table per group travels instead of one
per chunk. A group is up to about 0.8 s of work for the Panda, the most a worker computes
ahead of a pass's decision to stop (:func:`_groups_job`); the next round's groups keep the
workers busy to the end of a round. Groups of 16 measured 4 % faster than groups of 8 on
two workers (fewer tasks and bytes for this process to handle), 32 no faster still
(docs/scaling.md). In-process every chunk is its own task. OR is order-free: the tables
are the same either way."""


def _groups_job(
    problem: SamplingProblem,
    rounds: Iterable[Sequence[ChunkTask]],
    acc: PackedMarks | WordMarks,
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
    workers = ex.n_workers if dask else 1

    def groups() -> Iterator[list[GroupTask]]:
        for tasks in rounds:
            per = max(workers, math.ceil(len(tasks) / GROUP_CHUNKS))
            yield group_tasks(tasks, per if dask else len(tasks))

    def samples(g: GroupTask) -> float:
        return float(sum(c for _, c in g[1]))

    return Job(group_marks, groups(), problem, acc, settle, samples)


def _chunks(kind: str, seed: np.random.SeedSequence, total: int, chunk: int) -> list[ChunkTask]:
    n = max(1, math.ceil(total / chunk))
    seqs = seed.spawn(n)
    sizes = [chunk] * (n - 1) + [total - chunk * (n - 1)]
    return [(kind, q, c) for q, c in zip(seqs, sizes, strict=True)]


CYLINDER_BLOCK = 1 << 22
"""``uint64`` words of the cylinder tables swept at once (32 MB of temporaries)."""


def _cylinder_tolerant(
    p: SamplingProblem,
    table: NDArray[np.uint64],
    joints: tuple[int, ...],
    bins: tuple[int, ...],
    centres: FloatArray,
) -> BoolArray:
    """Cells (of the world ``centres`` (N, 3) [m]) that every required lock bin reaches by a
    base angle in Φ_0.

    Per ring: AND over the required bins of the azimuths swept from the marked ones
    (:meth:`Cylinder.sweep`), then each cell's centre bit.
    """
    cyl = p.cylinder
    if cyl is None:
        raise FtpinError("cylinder tables of a problem without a cylinder")
    req = required_bins(p.art, p.phys, joints, bins)
    n_rows = int(p.ring_rows.max()) + 1 if p.ring_rows.size else 0
    T = table.reshape(n_rows, req.size, cyl.words)
    ok_rows = np.zeros((n_rows, cyl.words), dtype=np.uint64)
    block = max(1, CYLINDER_BLOCK // (req.size * cyl.words))
    for a in range(0, n_rows, block):
        swept = cyl.sweep(T[a : a + block][:, req], p.phys.lower[0], p.phys.upper[0])
        ok_rows[a : a + block] = np.bitwise_and.reduce(swept, axis=1)
    ring, az = cyl.keys(centres)
    row = np.where(ring >= 0, p.ring_rows[np.maximum(ring, 0)], -1)
    return (row >= 0) & Cylinder.bit(ok_rows, np.maximum(row, 0), az)


def _lookup_angles(p: SamplingProblem) -> FloatArray:
    """Base lock angles to test: A_0 at steps moving the farthest cell by at most h / 2."""
    h = p.grid.resolution
    span = p.art.upper[0] - p.art.lower[0]
    rho = reach_bound(p.chain, p.phys, 0)
    m = int(min(ftpin_limits.MAX_LOCK_BINS * 4, max(2, math.ceil(span * rho / (0.5 * h)) + 1)))
    return np.linspace(p.art.lower[0], p.art.upper[0], m)


def _frame_tolerant(
    p: SamplingProblem, marks: BoolArray, required: BoolArray, centres: FloatArray
) -> BoolArray:
    """Cells (of the world ``centres`` (N, 3) [m]) in Rot(θ0) S_F(θ_rest) for every test
    angle θ0 and every bin.

    A cell out for one angle stays out (an AND), so each angle rotates only the cells still in.
    """
    table: BoolArray = np.all(marks.reshape(p.hits_grid.size, -1) | ~required, axis=1)
    ok = np.ones(len(centres), dtype=bool)
    alive = np.arange(len(centres))
    angles = _lookup_angles(p)
    while alive.size and angles.size:
        block, angles = angles[:FRAME_BLOCK], angles[FRAME_BLOCK:]
        keep = np.ones(alive.size, dtype=bool)
        for pts in p.chain.rotated_about_base(centres[alive], block.tolist()):
            idx = p.hits_grid.index(pts)
            keep &= (idx >= 0) & table[np.maximum(idx, 0)]
        ok[alive[~keep]] = False
        alive = alive[keep]
    return ok


FRAME_BLOCK = 16
"""Lookup angles between two prunings of the cells still tolerant (:func:`_frame_tolerant`)."""


def _reach_tolerant(
    p: SamplingProblem, marks: BoolArray, required: BoolArray, centres: FloatArray
) -> BoolArray:
    """Cells of W (their world ``centres`` (N, 3) [m], in table-row order) whose lock bins
    are all marked."""
    if p.radial_shape:
        table: BoolArray = np.all(
            marks.reshape(int(np.prod(p.radial_shape)), -1) | ~required, axis=1
        )
        return np.asarray(table[p.radial_key(centres)], dtype=bool)
    return np.asarray(np.all(marks.reshape(len(centres), -1) | ~required, axis=1), dtype=bool)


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

    Raises:
        LimitError: The mark tables would need more than ftpin.limits.MAX_WORKSPACE_BYTES,
            or the samples more than ftpin.limits.MAX_WORKSPACE_SAMPLES.
    """
    sym = _symmetry(chain, grid, phys)
    if not cylinder:
        sym = _Symmetry(sym.rotate, sym.radial, False)
    rot = BASE_ROTATIONS if sym.rotate else 1
    all_sets = failure_sets(chain, failures)
    fine = grid.resolution / RADIAL_REFINE[grid.dim]
    single = lock_bins(chain, phys, art, grid.resolution, ftpin_limits.MAX_LOCK_BINS)
    pair = lock_bins(chain, phys, art, grid.resolution, PAIR_BINS)
    sub = SUBCELLS[grid.dim]
    if grid.size * sub**grid.dim > ftpin_limits.MAX_WORKSPACE_CELLS:
        sub = 1
    hits_grid = centred_subgrid(grid, sub)

    def bins_of(joints: tuple[int, ...]) -> tuple[int, ...]:
        return tuple((single if len(joints) == 1 else pair)[k] for k in joints)

    frame_sets = tuple(s for s in all_sets if sym.rotate and s[0] == 0)
    cyl_sets = tuple(s for s in all_sets if sym.cylinder and len(s) == 1 and s[0] != 0)
    reach_sets = tuple(s for s in all_sets if s not in frame_sets and s not in cyl_sets)
    s_w, s_frame, s_reach, s_cyl = np.random.SeedSequence(seed).spawn(4)
    ball = reach_bound(chain, phys) + grid.resolution
    problem = SamplingProblem(chain, grid, art, phys, base_rotations=rot, fine=hits_grid)
    ex = execution if execution is not None else resolve_execution()
    with progress_meter(progress, "workspace", unit="sample") as meter:
        w, n_w, fk, other = _sample_w(problem, ball, hits, s_w, chunk, meter, ex)
        w_cells = np.flatnonzero(w)
        problem = _pass_problem(
            problem, w_cells, sym, (reach_sets, frame_sets, cyl_sets), bins_of, ball, fine
        )
        radial, ring_rows = problem.radial_shape, problem.ring_rows
        _check_table_sizes(problem, w_cells.size, len(all_sets))
        counts = {"w": n_w, "frame": 0, "reach": 0, "cylinder": 0}
        states: list[_Pass] = []

        def add(kind: str, seq: Any, sets: Any, r: int, n0: float) -> None:
            acc = problem.new_marks(kind)
            finish = _finisher(problem, kind, sets, w_cells, bins_of)
            seqs = iter(seq.spawn(MAX_DOUBLINGS + 1))
            states.append(_Pass(kind, seqs, acc, r, math.ceil(_count(n0) / r), finish))

        def share(joints: tuple[int, ...]) -> float:
            return lock_share(problem, joints)

        if frame_sets:
            fine_w = w_cells.size * sub**grid.dim
            worst = worst_bins([s[1:] for s in frame_sets], problem.frame_bins, share)
            add("frame", s_frame, frame_sets, 1, hits * fine_w * worst)
        if reach_sets:
            cells = int(np.prod(radial)) if radial else w_cells.size
            worst = worst_bins(list(reach_sets), problem.bins, share)
            add("reach", s_reach, reach_sets, rot, hits * cells * worst)
        if cyl_sets:
            worst = worst_bins(list(cyl_sets), problem.cyl_bins, share)
            n0 = hits * (int(ring_rows.max()) + 1) * worst
            add("cylinder", s_cyl, cyl_sets, 1, n0)
        ex.run(  # the passes share the workers on Dask; here they run one after the other
            *(_groups_job(problem, ps.plan(chunk), ps.acc, ex, ps.settle) for ps in states),
            progress=meter,
        )
        results = [ps.result() for ps in states]
        tolerant: CellSets = {k: v for res in results for k, v in res[0].items()}
        half: CellSets = {k: v for res in results for k, v in res[1].items()}
        for ps, res in zip(states, results, strict=True):
            counts[ps.kind], fk, other = res[2], fk + res[3], other + res[4]
        return SampledSets(w, tolerant, half, counts, single, fk, other, sym.names())


def _pass_problem(
    w_problem: SamplingProblem,
    w_cells: NDArray[np.intp],
    sym: _Symmetry,
    sets: tuple[tuple[tuple[int, ...], ...], ...],
    bins_of: Callable[[tuple[int, ...]], tuple[int, ...]],
    ball: float,
    fine: float,
) -> SamplingProblem:
    """The problem of the post-failure passes, once W (``w_cells``) is known: W's table
    rows, the radial cells (a base joint on the full circle) or the cylinder and its rings
    (a limited one), and the (reach, frame, cylinder) ``sets`` with their lock bins."""
    p = w_problem
    grid, chain = p.grid, p.chain
    reach_sets, frame_sets, cyl_sets = sets
    rows = np.full(grid.size, -1, dtype=np.int64)
    rows[w_cells] = np.arange(w_cells.size)
    radial: tuple[int, ...] = ()
    if sym.radial:
        nr = math.ceil(ball / fine) + 1
        radial = (nr,) if grid.dim == 2 else (nr, 2 * nr)
    cyl, ring_rows = None, np.empty(0, dtype=np.int64)
    if cyl_sets and chain.base_axis is not None:
        radius = ball + grid.resolution
        cyl = Cylinder.around(chain.base_point, chain.base_axis, radius, fine, grid.dim)
        ring_rows = cyl.rows(p.world(w_cells))
    return SamplingProblem(
        chain,
        grid,
        p.art,
        p.phys,
        reach_sets,
        tuple(bins_of(s) for s in reach_sets),
        frame_sets,
        tuple(bins_of(s[1:]) for s in frame_sets),
        rows,
        radial,
        fine,
        p.base_rotations,
        p.hits_grid,
        cyl,
        cyl_sets,
        tuple(bins_of(s) for s in cyl_sets),
        ring_rows,
    )


def _sample_w(
    problem: SamplingProblem,
    ball: float,
    hits: float,
    seq: np.random.SeedSequence,
    chunk: int,
    progress: ProgressMeter,
    ex: Execution,
) -> tuple[BoolArray, int, float, float]:
    """Pass 1: W on the fine hit grid (``hits`` samples of A per fine cell of the reach ball).

    Returns the cells of W, the effective samples and the FK and other times [s].
    """
    grid, hits_grid, rot = problem.grid, problem.hits_grid, problem.base_rotations
    ball_cells = (
        math.pi * ball**2 if grid.dim == 2 else 4 / 3 * math.pi * ball**3
    ) / hits_grid.cell_measure
    n_w = _count(hits * ball_cells)
    acc = problem.new_marks("w")
    tasks = _chunks("w", seq, math.ceil(n_w / rot), chunk)
    ex.run(_groups_job(problem, [tasks], acc, ex), progress=progress)
    w_fine = acc.unpacked()[0]
    centres = problem.world(np.arange(grid.size))
    idx = hits_grid.index(centres)
    w = (idx >= 0) & w_fine[np.maximum(idx, 0)]
    t0 = time.perf_counter()  # the cells the samples missed (docs/theory.md §7.3)
    w |= missed_cells(
        problem.chain, grid, problem.art, w, centres, hits_grid.resolution / 2, seq.spawn(1)[0]
    )
    return w, n_w, acc.fk, acc.other + time.perf_counter() - t0


def _finisher(
    problem: SamplingProblem,
    kind: str,
    sets: tuple[tuple[int, ...], ...],
    w_cells: NDArray[np.intp],
    bins_of: Callable[[tuple[int, ...]], tuple[int, ...]],
) -> Callable[[list[Any]], dict[tuple[int, ...], BoolArray]]:
    """Turn one pass's mark tables into the tolerant cells of each failure set."""
    size = problem.grid.size
    centres = problem.world(w_cells)  # once per pass, not once per set and round

    def finish(marks: list[Any]) -> dict[tuple[int, ...], BoolArray]:
        out = {}
        for s, m in zip(sets, marks, strict=True):
            full = np.zeros(size, dtype=bool)
            if kind == "frame":
                req = required_bins(problem.art, problem.phys, s[1:], bins_of(s[1:]))
                full[w_cells] = _frame_tolerant(problem, m, req, centres)
            elif kind == "cylinder":
                full[w_cells] = _cylinder_tolerant(problem, m, s, bins_of(s), centres)
            else:
                req = required_bins(problem.art, problem.phys, s, bins_of(s))
                full[w_cells] = _reach_tolerant(problem, m, req, centres)
            out[s] = full
        return out

    return finish


def _check_table_sizes(problem: SamplingProblem, w_cells: int, n_sets: int) -> None:
    """Refuse mark tables of ``problem`` over ``MAX_WORKSPACE_BYTES`` (before any sampling)."""
    frame_sizes, reach_sizes = problem.table_sizes()
    need = sum(frame_sizes + reach_sizes) // 8 + 8 * sum(problem.cylinder_words())
    if need > ftpin_limits.MAX_WORKSPACE_BYTES:
        h = problem.grid.resolution
        raise ftpin_limits.limit_error(
            f"the lock-angle tables at {h:g} m ({w_cells} cells of W, "
            f"{n_sets} failure sets) need {need / 2**30:.2f} GiB; their size",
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


CONVERGED = 0.01
"""The sampling of a pass stops when doubling its samples adds at most this share to the
cells tolerant to each of its failure sets (or after :data:`MAX_DOUBLINGS`). Near the
boundaries the sets keep growing by about 0.5-1.5 % per doubling (pairs of a rarely hit key
and lock bin), far inside the resolution error (docs/theory.md §7.3)."""

MAX_DOUBLINGS = 6
"""At most this many doublings of a pass's first sample count (a budget: the result reports
the FTW at half the samples, so an unsettled pass shows; 5 leaves 17 % of a thin tolerant
set of the spatial 4R of tests/test_workspace_cylinder.py unhit at 15 cm)."""


def _settled(cur: dict[tuple[int, ...], BoolArray], prev: dict[tuple[int, ...], BoolArray]) -> bool:
    """Whether the last doubling added few enough cells to every set (:data:`CONVERGED`)."""
    for k, a in cur.items():
        if np.count_nonzero(a & ~prev[k]) > CONVERGED * np.count_nonzero(a):
            return False
    return True


@dataclass
class _Pass:
    """One pass's state across its doubling rounds."""

    kind: str
    seqs: Iterator[np.random.SeedSequence]
    acc: PackedMarks | WordMarks
    rotations: int
    n: int  # FK samples of the round being marked (of the first round until one settles)
    finish: Callable[[list[Any]], CellSets]
    total: int = 0
    prev: CellSets | None = None
    cur: CellSets | None = None
    t_other: float = 0.0

    def plan(self, chunk: int) -> Iterator[list[ChunkTask]]:
        """The chunks of every round the pass may need, in order: the first count, then
        each round doubles the total, for at most :data:`MAX_DOUBLINGS` doublings and
        while within ``ftpin.limits.MAX_WORKSPACE_SAMPLES`` (past it the pass keeps what it
        has; the FTW at half the samples shows it). Lazy: a round is drawn only when the
        stream needs it.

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
        """After a round: the tolerant cells now; whether the doubling added few enough
        (:data:`CONVERGED`) to stop."""
        self.total += self.n
        t0 = time.perf_counter()
        cur = self.finish(self.acc.unpacked())
        self.t_other += time.perf_counter() - t0
        done = self.prev is not None and _settled(cur, self.prev)
        if not done:
            self.prev, self.n = cur, self.total
        self.cur = cur
        return done

    def result(
        self,
    ) -> tuple[
        dict[tuple[int, ...], BoolArray], dict[tuple[int, ...], BoolArray], int, float, float
    ]:
        """Tolerant cells at the end and at half the samples, samples, FK and other [s]."""
        cur = self.cur if self.cur is not None else {}
        half = self.prev if self.prev is not None else cur
        acc = self.acc
        return cur, half, self.total * self.rotations, acc.fk, acc.other + self.t_other
