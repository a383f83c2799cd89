"""The sampling problem of the general workspace method and its chunks.

docs/theory.md §7.3. A :class:`SamplingProblem` holds everything a chunk of joint-space
samples needs (it is shipped once to every Dask worker); :func:`chunk_marks` draws one chunk
from its own ``numpy.random.SeedSequence`` and marks its tables; :func:`group_marks` runs
several chunks of one kind and ORs their marks where it runs, so a Dask worker returns one
table per group instead of one per chunk. OR is associative and commutative: the tables do
not depend on how the chunks are grouped, nor on where the groups run.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.errors import FtpinError
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.cylinder import Cylinder, pack_bits
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.joint_limits import JointLimits
from ftpin.workspace.marks import PackedMarks, WordMarks, compact_words, lock_keys

__all__ = [
    "KINDS",
    "MIXTURE",
    "ChunkResult",
    "ChunkTask",
    "GroupTask",
    "SamplingProblem",
    "chunk_marks",
    "failure_columns",
    "group_marks",
    "group_tasks",
    "lock_share",
    "uniform_columns",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

KINDS = ("w", "frame", "reach", "cylinder")
"""The chunk kinds of :func:`chunk_marks`, one per pass of docs/theory.md §7.3."""

ChunkTask = tuple[str, np.random.SeedSequence, int]
"""One chunk: (kind, its random stream, samples)."""

GroupTask = tuple[str, tuple[tuple[np.random.SeedSequence, int], ...]]
"""Chunks of one kind run one after the other and OR-ed: (kind, ((stream, samples), ...))."""

ChunkResult = tuple[list[Any], float, float]
"""Marks per table, time in forward kinematics [s], time in keys and marking [s]."""


@dataclass(frozen=True)
class SamplingProblem:
    """Everything a chunk needs (picklable, shipped once per worker).

    Attributes:
        chain: The arm's kinematics.
        grid: The task-space grid.
        art: Artificial limits A.
        phys: Physical limits Φ.
        sets: Failure sets marked by (cell, lock bins) ("reach" chunks).
        bins: Lock-angle bins of each of :attr:`sets`, per joint of the set.
        frame_sets: Failure sets containing the base joint, found by rotation ("frame").
        frame_bins: Lock-angle bins of the joints of each frame set after the base joint.
        rows: Flat grid id -> row in the W table (-1 outside W).
        radial_shape: Cells of (distance from the base axis[, height]) when the reach sets
            are symmetric about the base axis; empty otherwise.
        radial_step: Edge of those cells [m] (a fraction of the grid's resolution).
        fine: Grid of the hit tables of W and of the sets found by rotation, nested in
            :attr:`grid` (``SUBCELLS`` of :mod:`ftpin.workspace.sampled` cells per cell
            edge); a cell of :attr:`grid` belongs to a set when the fine cell of its centre
            does.
        base_rotations: Base angles per FK sample (1: no reuse).
        cylinder: Rings and azimuth bins about the base axis of the ``"cylinder"`` chunks
            (a limited base joint), else ``None``.
        cyl_sets: Failure sets marked by (ring, lock bins, azimuth) ("cylinder" chunks).
        cyl_bins: Lock-angle bins of each of :attr:`cyl_sets`, per joint of the set.
        ring_rows: Ring id -> row of the cylinder tables (-1: no cell of W has its centre
            in that ring).
    """

    chain: KinematicChain
    grid: TaskGrid
    art: JointLimits
    phys: JointLimits
    sets: tuple[tuple[int, ...], ...] = ()
    bins: tuple[tuple[int, ...], ...] = ()
    frame_sets: tuple[tuple[int, ...], ...] = ()
    frame_bins: tuple[tuple[int, ...], ...] = ()
    rows: NDArray[np.int64] = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    radial_shape: tuple[int, ...] = ()
    radial_step: float = 0.0
    base_rotations: int = 1
    fine: TaskGrid | None = None
    cylinder: Cylinder | None = None
    cyl_sets: tuple[tuple[int, ...], ...] = ()
    cyl_bins: tuple[tuple[int, ...], ...] = ()
    ring_rows: NDArray[np.int64] = field(default_factory=lambda: np.empty(0, dtype=np.int64))

    @property
    def hits_grid(self) -> TaskGrid:
        """The grid W and the rotated sets are sampled on (finer than :attr:`grid`)."""
        return self.fine if self.fine is not None else self.grid

    def table_sizes(self) -> tuple[list[int], list[int]]:
        """Entries of the mark tables of the frame sets and of the reach sets."""
        cells = int(np.prod(self.radial_shape)) if self.radial_shape else int(self.rows.max()) + 1
        frame = [self.hits_grid.size * int(np.prod(np.add(b, 2))) for b in self.frame_bins]
        reach = [cells * int(np.prod(np.add(b, 2))) for b in self.bins]
        return frame, reach

    def cylinder_words(self) -> list[int]:
        """``uint64`` words of the cylinder tables, per set of :attr:`cyl_sets`."""
        if self.cylinder is None:
            return []
        rows = int(self.ring_rows.max()) + 1 if self.ring_rows.size else 0
        return [rows * int(np.prod(np.add(b, 2))) * self.cylinder.words for b in self.cyl_bins]

    def new_marks(self, kind: str) -> PackedMarks | WordMarks:
        """Empty mark tables of the chunks of ``kind`` (:data:`KINDS`): the hit grid of W,
        the frame or reach sets' packed tables, or the cylinder sets' words."""
        if kind == "cylinder":
            return WordMarks(self.cylinder_words())
        if kind == "w":
            return PackedMarks([self.hits_grid.size])
        frame, reach = self.table_sizes()
        return PackedMarks(frame if kind == "frame" else reach)

    def lock_ranges(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) (n,) [rad | m] of the range R_k that holds the lock bins of joint k
        (A_k and one bin of its widest set beyond each end, cut at Φ_k); Φ_k for a joint in
        no failure set."""
        lo, hi = self.phys.lo.copy(), self.phys.hi.copy()
        width: dict[int, float] = {}
        all_sets = zip(
            (*self.sets, *self.cyl_sets, *(f[1:] for f in self.frame_sets)),
            (*self.bins, *self.cyl_bins, *self.frame_bins),
            strict=True,
        )
        for joints, bins in all_sets:
            for k, b in zip(joints, bins, strict=True):
                d = (self.art.upper[k] - self.art.lower[k]) / b
                width[k] = max(width.get(k, 0.0), d)
        for k, d in width.items():
            lo[k] = max(lo[k], self.art.lower[k] - d)
            hi[k] = min(hi[k], self.art.upper[k] + d)
        return lo, hi

    def world(self, cells: NDArray[np.int64]) -> FloatArray:
        """World points (N, 3) [m] of the centres of grid ``cells`` (the task's missing axis
        at the base point's value)."""
        out = np.tile(self.chain.base_point, (cells.size, 1))
        out[:, list(self.grid.axes)] = self.grid.centres(cells)
        return out

    def radial_key(self, P: FloatArray) -> NDArray[np.int64]:
        """Radial cells (distance from the base axis[, height along it]) of world points P
        (N, 3) [m], on :attr:`radial_shape` cells of edge :attr:`radial_step`."""
        chain = self.chain
        axis = chain.base_axis
        if axis is None or not self.radial_shape:
            raise FtpinError("radial cells need a revolute base joint and a radial_shape")
        v = P - chain.base_point
        along = v @ axis
        rho = np.linalg.norm(v - along[:, None] * axis, axis=1)
        h = self.radial_step
        ir = np.minimum((rho / h).astype(np.int64), self.radial_shape[0] - 1)
        if len(self.radial_shape) == 1:
            return ir
        nz = self.radial_shape[1]
        iz = np.clip(np.floor(along / h).astype(np.int64) + nz // 2, 0, nz - 1)
        return ir * nz + iz


def uniform_columns(
    rng: np.random.Generator,
    lo: FloatArray,
    hi: FloatArray,
    count: int,
    out: FloatArray | None = None,
    columns: Sequence[int] | None = None,
) -> FloatArray:
    """``rng.uniform(lo, hi, size=(count, k))``, bit for bit, written column by column.

    numpy draws ``lo + (hi - lo) * u`` with ``u = rng.random()`` in C order; broadcasting
    ``lo`` and ``hi`` per element makes ``uniform`` about three times slower than
    ``random``. Here the same ``u`` are scaled one column at a time.

    Args:
        rng: The generator (advanced by count x k doubles, as ``uniform`` would be).
        lo, hi: (k,) bounds.
        count: Rows.
        out: Array to write into; default a new Fortran-order (count, k) array, so each
            joint's column is contiguous for the kinematics and the keys.
        columns: The k columns of ``out`` that receive the draws; default 0..k-1.
    """
    lo = np.asarray(lo, dtype=float)
    span = np.asarray(hi, dtype=float) - lo
    u = rng.random((count, lo.size))
    if out is None:
        out = np.empty((count, lo.size), order="F")
    cols = range(lo.size) if columns is None else columns
    for j, c in enumerate(cols):
        np.multiply(u[:, j], span[j], out=out[:, c])
        out[:, c] += lo[j]
    return out


MIXTURE = 0.5
"""Share of a failure pass's draws of joint k taken from its lock range R_k
(:meth:`SamplingProblem.lock_ranges`) rather than from Φ_k, when R_k is narrower: a sample
counts for the failure of joint k only when q_k is in R_k, so with narrow artificial limits
uniform draws of Φ_k were mostly wasted (a Panda evaluation with random limits took 10 to
40 times as long as with A = Φ). Every value of Φ_k keeps a density of at least
(1 - MIXTURE) / span(Φ_k), so the healthy joints still range over Φ."""


def failure_columns(
    p: SamplingProblem,
    rng: np.random.Generator,
    count: int,
    out: FloatArray | None = None,
    columns: Sequence[int] | None = None,
) -> FloatArray:
    """Draws of Φ for the failure passes (``columns``: the joints drawn, default all).

    Uniform on Φ (:func:`uniform_columns`, the same draws as before) when every lock range
    is Φ; otherwise each joint whose lock range R_k is narrower than Φ_k is drawn from R_k
    with probability :data:`MIXTURE`, else from Φ_k (one more uniform draw per value).
    """
    cols = list(range(p.chain.n)) if columns is None else list(columns)
    lo, hi = p.lock_ranges()
    plo, phi = p.phys.lo[cols], p.phys.hi[cols]
    narrow = (lo[cols] > plo + 1e-12) | (hi[cols] < phi - 1e-12)
    if not narrow.any():
        return uniform_columns(rng, plo, phi, count, out=out, columns=columns)
    u = rng.random((count, len(cols)))
    pick = (rng.random((count, len(cols))) < MIXTURE) & narrow
    if out is None:
        out = np.empty((count, len(cols)), order="F")
    for j, c in enumerate(cols if columns is not None else range(len(cols))):
        a = np.where(pick[:, j], lo[cols[j]], plo[j])
        out[:, c] = a + (np.where(pick[:, j], hi[cols[j]], phi[j]) - a) * u[:, j]
    return out


def lock_share(p: SamplingProblem, joints: Sequence[int]) -> float:
    """Probability that a draw of :func:`failure_columns` has q_F ∈ A_F."""
    lo, hi = p.lock_ranges()
    out = 1.0
    for k in joints:
        a = p.art.upper[k] - p.art.lower[k]
        uniform = a / (p.phys.upper[k] - p.phys.lower[k])
        narrow = lo[k] > p.phys.lower[k] + 1e-12 or hi[k] < p.phys.upper[k] - 1e-12
        out *= MIXTURE * a / (hi[k] - lo[k]) + (1 - MIXTURE) * uniform if narrow else uniform
    return out


def _sample(
    p: SamplingProblem, failure: bool, rng: np.random.Generator, count: int, rotations: int
) -> tuple[FloatArray, FloatArray, FloatArray | None, float]:
    """Points (count R, 3), the configurations Q (count, n), the R random base angles of
    each (R, count) (``None`` for R = 1) and the FK time [s]: FK once, then R rotations.
    Draws of A (the W pass, uniform) or, for a ``failure`` pass, of Φ
    (:func:`failure_columns`)."""
    lim = p.phys if failure else p.art
    Q = failure_columns(p, rng, count) if failure else uniform_columns(rng, lim.lo, lim.hi, count)
    t0 = time.perf_counter()
    if rotations == 1:
        return p.chain.positions(Q, single_trig=True), Q, None, time.perf_counter() - t0
    P0 = p.chain.positions(Q, skip_base=True, single_trig=True)
    fk = time.perf_counter() - t0
    q0 = rng.uniform(lim.lower[0], lim.upper[0], size=(rotations, count, 1))[..., 0]
    return p.chain.rotate_about_base(P0[None], q0).reshape(-1, 3), Q, q0, fk


def _rotated_configurations(Q: FloatArray, q0: FloatArray | None) -> FloatArray:
    """The configurations of :func:`_sample`'s points: Q with each of its base angles."""
    if q0 is None:
        return Q
    QQ = np.broadcast_to(Q, (q0.shape[0], *Q.shape)).copy()
    QQ[..., 0] = q0
    return QQ.reshape(-1, Q.shape[1])


def chunk_marks(p: SamplingProblem, task: ChunkTask) -> ChunkResult:
    """One chunk: the marks of ``count`` samples, per table.

    Kinds (:data:`KINDS`): ``"w"`` (samples of A, packed hit grid of W); ``"frame"``
    (samples of Φ with the base joint at 0, per set containing the base joint: packed marks
    of (grid cell, bins of the other joints)); ``"reach"`` (samples of Φ, per other set:
    packed marks of (cell of W or radial cell, lock bins)); ``"cylinder"`` (samples of Φ with
    the base joint at 0, per set: (word ids, bits) of (ring row, lock bins, azimuth bin)).

    Raises:
        FtpinError: An unknown kind.
    """
    kind, seq, count = task
    if kind not in KINDS:
        raise FtpinError(f"unknown chunk kind {kind!r}; valid: {', '.join(KINDS)}")
    rng = np.random.default_rng(seq)
    out: list[Any] = []
    if kind == "w":
        pts, _, _, fk = _sample(p, False, rng, count, p.base_rotations)
        t0 = time.perf_counter()
        idx = p.hits_grid.index(pts)
        hit = np.zeros(p.hits_grid.size, dtype=bool)
        hit[idx[idx >= 0]] = True
        return [np.packbits(hit)], fk, time.perf_counter() - t0
    if kind == "frame":
        Q = _base_at_zero(p, rng, count)
        t0 = time.perf_counter()
        pts = p.chain.positions(Q, skip_base=True, single_trig=True)
        fk = time.perf_counter() - t0
        t0 = time.perf_counter()
        idx = p.hits_grid.index(pts)
        for joints, bins in zip(p.frame_sets, p.frame_bins, strict=True):
            key, ok = lock_keys(p.art, joints[1:], bins, idx, Q)
            marks = np.zeros(p.hits_grid.size * int(np.prod(np.add(bins, 2))), dtype=bool)
            marks[key[ok]] = True
            out.append(np.packbits(marks))
        return out, fk, time.perf_counter() - t0
    if kind == "cylinder":
        return _cylinder_marks(p, rng, count)
    pts, Q, q0, fk = _sample(p, True, rng, count, p.base_rotations)
    QQ = _rotated_configurations(Q, q0)
    t0 = time.perf_counter()
    if p.radial_shape:
        base = p.radial_key(pts)
        cells = int(np.prod(p.radial_shape))
    else:
        idx = p.grid.index(pts)
        base = np.where(idx >= 0, p.rows[np.maximum(idx, 0)], -1)
        cells = int(p.rows.max()) + 1 if p.rows.size else 0
    for joints, bins in zip(p.sets, p.bins, strict=True):
        key, ok = lock_keys(p.art, joints, bins, base, QQ)
        marks = np.zeros(cells * int(np.prod(np.add(bins, 2))), dtype=bool)
        marks[key[ok]] = True
        out.append(np.packbits(marks))
    return out, fk, time.perf_counter() - t0


def _base_at_zero(p: SamplingProblem, rng: np.random.Generator, count: int) -> FloatArray:
    """Samples of Φ with the base joint and the joints that cannot move the tool at 0."""
    cols = [k for k in range(1, p.chain.n) if not p.chain.inert[k]]
    Q = np.zeros((count, p.chain.n), order="F")  # columns contiguous: FK and keys read them
    return failure_columns(p, rng, count, out=Q, columns=cols)


def _cylinder_marks(p: SamplingProblem, rng: np.random.Generator, count: int) -> ChunkResult:
    """A ``"cylinder"`` chunk: samples of Φ with the base joint at 0 (and the joints that
    cannot move the tool at 0); per set, the words and bits of (ring row, lock bins, azimuth
    bin) (:func:`ftpin.workspace.cylinder.pack_bits`)."""
    cyl = p.cylinder
    if cyl is None:
        raise FtpinError("a cylinder chunk of a problem without cylinder tables")
    Q = _base_at_zero(p, rng, count)
    t0 = time.perf_counter()
    pts = p.chain.positions(Q, skip_base=True, single_trig=True)
    fk = time.perf_counter() - t0
    t0 = time.perf_counter()
    out: list[Any] = []
    ring, az = cyl.keys(pts)
    row = np.where(ring >= 0, p.ring_rows[np.maximum(ring, 0)], -1)
    for joints, bins in zip(p.cyl_sets, p.cyl_bins, strict=True):
        key, ok = lock_keys(p.art, joints, bins, row, Q)
        out.append(pack_bits(key[ok] * cyl.azimuths + az[ok]))
    return out, fk, time.perf_counter() - t0


def group_marks(p: SamplingProblem, task: GroupTask) -> ChunkResult:
    """Several chunks of one kind (:func:`chunk_marks`), their marks OR-ed here.

    A group of one chunk returns the chunk's marks. Otherwise the marks are OR-ed into
    :meth:`SamplingProblem.new_marks`; cylinder tables are then returned in their smallest
    form (pairs, masked words or dense words: :func:`ftpin.workspace.marks.compact_words`).
    The result equals the OR of the chunks' marks, whatever the grouping.
    """
    kind, chunks = task
    if not chunks:
        raise FtpinError("a group of no chunks")
    if len(chunks) == 1:
        return chunk_marks(p, (kind, *chunks[0]))
    acc = p.new_marks(kind)
    for seq, count in chunks:
        acc(chunk_marks(p, (kind, seq, count)))
    if isinstance(acc, PackedMarks):
        return acc.tables, acc.fk, acc.other
    t0 = time.perf_counter()
    marks = [compact_words(t) for t in acc.tables]
    return marks, acc.fk, acc.other + time.perf_counter() - t0


def group_tasks(tasks: Sequence[ChunkTask], groups: int) -> list[GroupTask]:
    """``tasks`` (of one kind) in ``groups`` runs of consecutive chunks of near-equal size
    (at most ``len(tasks)`` groups, at least one)."""
    if not tasks:
        return []
    g = max(1, min(int(groups), len(tasks)))
    bounds = np.linspace(0, len(tasks), g + 1).round().astype(int)
    out: list[GroupTask] = []
    for a, b in pairwise(bounds.tolist()):
        kinds = {t[0] for t in tasks[a:b]}
        if len(kinds) != 1:
            raise FtpinError(f"a group mixes chunk kinds {sorted(kinds)}")
        out.append((tasks[a][0], tuple((t[1], t[2]) for t in tasks[a:b])))
    return out
