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

import numpy as np
from numpy.typing import NDArray

from ftpin.errors import FtpinError
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.cylinder import Cylinder
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.joint_limits import JointLimits
from ftpin.workspace.marks import Lattice, Marks, MarksPart, lock_keys, pack_bits

__all__ = [
    "KINDS",
    "MIXTURE",
    "ChunkTask",
    "GroupTask",
    "LockSet",
    "SamplingProblem",
    "chunk_marks",
    "failure_columns",
    "group_marks",
    "group_tasks",
    "lock_share",
    "uniform_columns",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

KINDS = ("w", "frame", "cylinder", "cells")
"""The chunk kinds, one per pass of docs/theory.md §7.3: W's hits, the sets with the base
joint locked (fine cells, base at 0), the sets keyed by ring about the base axis (base at 0)
and the sets keyed by grid cell."""

ChunkTask = tuple[str, np.random.SeedSequence, int]
"""One chunk: (kind, its random stream, samples)."""

GroupTask = tuple[str, tuple[tuple[np.random.SeedSequence, int], ...]]
"""Chunks of one kind run one after the other and OR-ed: (kind, ((stream, samples), ...))."""

ChunkResult = tuple[list[MarksPart], float, float]
"""Marks per table, time in forward kinematics [s], time in keys and marking [s]."""


@dataclass(frozen=True)
class LockSet:
    """A failure set and the lock-angle bins of its table.

    Attributes:
        kind: Its pass (:data:`KINDS`).
        joints: The locked joints.
        lattices: The bins of each joint that is keyed (every joint but a locked base joint,
            whose set is found by rotation).
    """

    kind: str
    joints: tuple[int, ...]
    lattices: tuple[Lattice, ...]

    @property
    def binned(self) -> tuple[int, ...]:
        """The joints keyed by bins."""
        return self.joints[1:] if self.kind == "frame" else self.joints

    @property
    def bins(self) -> int:
        """Bins of the table per key."""
        return int(np.prod([lat.count for lat in self.lattices]))


@dataclass(frozen=True)
class SamplingProblem:
    """Everything a chunk needs (picklable, shipped once per worker).

    Attributes:
        chain: The arm's kinematics.
        grid: The task-space grid.
        fine: The finer grid of W's hits and of the sets with the base locked (its cell
            corners include the centres of :attr:`grid`, :meth:`TaskGrid.subgrid`).
        art: Artificial limits A (the W pass draws from them).
        phys: Physical limits Φ.
        rotations: Base angles per forward-kinematics sample of the passes that sample the
            base joint (1: no reuse).
        sets: The failure sets and their tables.
        cylinder: Rings and azimuth bins about the base axis (``"cylinder"`` sets).
        ring_rows: Ring id -> row of the cylinder tables (-1: a ring no cell tests).
        cell_rows: Cell of ``grid.subgrid(1)`` -> row of the cell tables (-1: unused).
    """

    chain: KinematicChain
    grid: TaskGrid
    fine: TaskGrid
    art: JointLimits
    phys: JointLimits
    rotations: int = 1
    sets: tuple[LockSet, ...] = ()
    cylinder: Cylinder | None = None
    ring_rows: IntArray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    cell_rows: IntArray = field(default_factory=lambda: np.empty(0, dtype=np.int64))

    def of(self, kind: str) -> list[LockSet]:
        """The sets of one pass."""
        return [s for s in self.sets if s.kind == kind]

    def keys(self, kind: str) -> int:
        """Keys of a pass's tables: fine cells, ring rows x azimuth bins, or cell rows."""
        if kind in ("w", "frame"):
            return self.fine.size
        rows = self.ring_rows if kind == "cylinder" else self.cell_rows
        n = int(rows.max()) + 1 if rows.size else 0
        return n * (self.cylinder.azimuths if kind == "cylinder" and self.cylinder else 1)

    def sizes(self, kind: str) -> list[int]:
        """Bits of each table of a pass."""
        if kind == "w":
            return [self.keys("w")]
        return [self.keys(kind) * s.bins for s in self.of(kind)]

    def lock_ranges(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) (n,) [rad | m] of the range R_k that holds the lock bins of joint k
        (their lattices, cut at Φ_k); Φ_k for a joint in no failure set."""
        lo, hi = self.phys.lo.copy(), self.phys.hi.copy()
        span: dict[int, tuple[float, float]] = {}
        for s in self.sets:
            for k, lat in zip(s.binned, s.lattices, strict=True):
                a, b = span.get(k, (lat.end, lat.origin))
                span[k] = (a, b) if lat.wrap else (min(a, lat.origin), max(b, lat.end))
        for k, (a, b) in span.items():
            if a < b:
                lo[k], hi[k] = max(lo[k], a), min(hi[k], b)
        return lo, hi

    def world(self, cells: IntArray) -> FloatArray:
        """World points (N, 3) [m] of the centres of grid ``cells`` (the task's missing axis
        at the base point's value)."""
        out = np.tile(self.chain.base_point, (cells.size, 1))
        out[:, list(self.grid.axes)] = self.grid.centres(cells)
        return out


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
    for j, c in enumerate(range(lo.size) if columns is None else columns):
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

    Uniform on Φ (:func:`uniform_columns`) when every lock range is Φ; otherwise each joint
    whose lock range R_k is narrower than Φ_k is drawn from R_k with probability
    :data:`MIXTURE`, else from Φ_k (one more uniform draw per value).
    """
    cols = list(range(p.chain.n)) if columns is None else list(columns)
    lo, hi = (x[cols] for x in p.lock_ranges())
    plo, phi = p.phys.lo[cols], p.phys.hi[cols]
    narrow = (lo > plo + 1e-12) | (hi < phi - 1e-12)
    if not narrow.any():
        return uniform_columns(rng, plo, phi, count, out=out, columns=columns)
    u = rng.random((count, len(cols)))
    pick = (rng.random((count, len(cols))) < MIXTURE) & narrow
    if out is None:
        out = np.empty((count, len(cols)), order="F")
    for j, c in enumerate(cols if columns is not None else range(len(cols))):
        a = np.where(pick[:, j], lo[j], plo[j])
        out[:, c] = a + (np.where(pick[:, j], hi[j], phi[j]) - a) * u[:, j]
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


def _draw(p: SamplingProblem, kind: str, rng: np.random.Generator, count: int) -> FloatArray:
    """The configurations of a chunk: uniform on A (``"w"``), else on Φ with the lock
    ranges favoured; the base joint (and every joint that cannot move the tool) at 0 for
    the kinds keyed about the base axis."""
    if kind == "w":
        return uniform_columns(rng, p.art.lo, p.art.hi, count)
    if kind == "cells":
        return failure_columns(p, rng, count)
    cols = [k for k in range(1, p.chain.n) if not p.chain.inert[k]]
    Q = np.zeros((count, p.chain.n), order="F")  # columns contiguous: FK and keys read them
    return failure_columns(p, rng, count, out=Q, columns=cols)


def chunk_marks(p: SamplingProblem, task: ChunkTask) -> ChunkResult:
    """One chunk: the marks of ``count`` samples, per table of its kind (:data:`KINDS`).

    ``"w"``: the fine cells hit; ``"frame"``: (fine cell, bins of the other locked joints);
    ``"cylinder"``: (ring row, lock bins, azimuth bin); ``"cells"``: (cell row, lock bins).
    The passes that sample the base joint evaluate the kinematics once per
    :attr:`SamplingProblem.rotations` base angles (the rest of the arm rotated about the
    base axis).

    Raises:
        FtpinError: An unknown kind.
    """
    kind, seq, count = task
    if kind not in KINDS:
        raise FtpinError(f"unknown chunk kind {kind!r}; valid: {', '.join(KINDS)}")
    rng = np.random.default_rng(seq)
    Q = _draw(p, kind, rng, count)
    t0 = time.perf_counter()
    rot = p.rotations if kind in ("w", "cells") else 1
    lim = p.art if kind == "w" else p.phys
    if kind in ("frame", "cylinder") or rot > 1:
        P = p.chain.positions(Q, skip_base=True, single_trig=True)
    else:
        P = p.chain.positions(Q, single_trig=True)
    if rot > 1:  # the other configurations: Q with R random base angles
        q0 = rng.uniform(lim.lower[0], lim.upper[0], size=(rot, count, 1))[..., 0]
        P = p.chain.rotate_about_base(P[None], q0).reshape(-1, 3)
        Q = np.broadcast_to(Q, (rot, *Q.shape)).copy()
        Q[..., 0] = q0
        Q = Q.reshape(-1, p.chain.n)
    fk = time.perf_counter() - t0
    t0 = time.perf_counter()
    az: IntArray | int = 0
    if kind in ("w", "frame"):
        base = p.fine.index(P)
    elif kind == "cylinder":
        if p.cylinder is None:
            raise FtpinError("a cylinder chunk of a problem without cylinder tables")
        ring, az = p.cylinder.keys(P)
        base = np.where(ring >= 0, p.ring_rows[np.maximum(ring, 0)], -1)
    else:
        cell = p.grid.subgrid(1).index(P)
        base = np.where(cell >= 0, p.cell_rows[np.maximum(cell, 0)], -1)
    if kind == "w":
        return [pack_bits(base[base >= 0], p.keys("w"))], fk, time.perf_counter() - t0
    out = []
    n_az = p.cylinder.azimuths if kind == "cylinder" and p.cylinder else 1
    for s, size in zip(p.of(kind), p.sizes(kind), strict=True):
        key, ok = lock_keys(s.lattices, s.binned, base, Q)
        key = key * n_az + az
        out.append(pack_bits(key[ok], size))
    return out, fk, time.perf_counter() - t0


def group_marks(p: SamplingProblem, task: GroupTask) -> ChunkResult:
    """Several chunks of one kind (:func:`chunk_marks`), their marks OR-ed here and returned
    in the smaller form (:meth:`Marks.compact`); one chunk returns its own marks. The result
    equals the OR of the chunks' marks, whatever the grouping.
    """
    kind, chunks = task
    if not chunks:
        raise FtpinError("a group of no chunks")
    if len(chunks) == 1:
        return chunk_marks(p, (kind, *chunks[0]))
    acc = Marks(p.sizes(kind))
    for seq, count in chunks:
        acc(chunk_marks(p, (kind, seq, count)))
    t0 = time.perf_counter()
    return acc.compact(), acc.fk, acc.other + time.perf_counter() - t0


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
