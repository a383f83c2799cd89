"""Mark tables of the general workspace method: lock-angle keys and OR-reductions.

docs/theory.md §7.3. A sample q marks the pair (cell of x(q), bins of its lock angles q_F)
in the table of failure set F; :func:`lock_keys` turns cells and angles into table keys,
:func:`required_bins` says which bins must be marked, and :func:`or_packed` /
:func:`or_words` (with :class:`PackedMarks` / :class:`WordMarks` accumulating a run) OR
marks together (packed bits, or ``uint64`` words of azimuth bitmasks for the cylinder tables
of :mod:`ftpin.workspace.cylinder`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.workspace.joint_limits import JointLimits

__all__ = [
    "MaskedWords",
    "PackedMarks",
    "WordMarks",
    "WordMarksPart",
    "compact_words",
    "lock_keys",
    "or_packed",
    "or_words",
    "required_bins",
    "worst_bins",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
WordArray = NDArray[np.uint64]


@dataclass(frozen=True)
class MaskedWords:
    """A ``uint64`` table's nonzero words: which words (one bit each) and their values.

    Attributes:
        mask: The packed (``numpy.packbits``) bits of ``table != 0``, ``ceil(size / 8)`` B.
        values: The nonzero words, in table order [8 B each].
        size: The table's words.
    """

    mask: NDArray[np.uint8]
    values: WordArray
    size: int

    @property
    def nbytes(self) -> int:
        """Bytes of the two arrays [B]."""
        return int(self.mask.nbytes + self.values.nbytes)

    def nonzero(self) -> BoolArray:
        """(size,) booleans: the words that are nonzero."""
        return np.unpackbits(self.mask, count=self.size).view(bool)


WordMarksPart = WordArray | tuple[NDArray[np.int64], WordArray] | MaskedWords
"""One table's word marks: (word ids, bits) pairs, :class:`MaskedWords` or a dense
``uint64`` table."""


def lock_keys(
    art: JointLimits,
    joints: tuple[int, ...],
    bins: tuple[int, ...],
    base: NDArray[np.int64],
    Q: FloatArray,
) -> tuple[NDArray[np.int64], BoolArray]:
    """Table keys (cell, lock bins) of samples, and which samples count.

    Joint k's B bins of width Δ = span(A_k) / B cover A_k, and one more bin on each side,
    [a - Δ, a] and [b, b + Δ] (cut at the physical limits): a cell meets W_k(θ) for θ in
    both [a - Δ, a] and [a, a + Δ] only if the set of its lock angles reaches a itself (when
    that set is an interval), so the ends of A_k are tested exactly rather than within a bin.
    """
    lo, hi = art.lo, art.hi
    ok = base >= 0
    key = base.copy()
    for k, b in zip(joints, bins, strict=True):
        q = Q[:, k]
        d = (hi[k] - lo[k]) / b
        ok &= (q >= lo[k] - d) & (q <= hi[k] + d)
        kb = np.clip(np.floor((q - (lo[k] - d)) / d).astype(np.int64), 0, b + 1)
        key = key * (b + 2) + kb
    return key, ok


def required_bins(
    art: JointLimits, phys: JointLimits, joints: tuple[int, ...], bins: tuple[int, ...]
) -> BoolArray:
    """Table bins that must be marked: all but the outer bins that lie beyond Φ."""
    req = np.ones(1, dtype=bool)
    for k, b in zip(joints, bins, strict=True):
        r = np.ones(b + 2, dtype=bool)
        tol = 1e-9 * max(1.0, abs(phys.upper[k] - phys.lower[k]))
        r[0] = art.lower[k] - phys.lower[k] > tol
        r[-1] = phys.upper[k] - art.upper[k] > tol
        req = np.logical_and.outer(req, r).reshape(-1)
    return req


def or_packed(acc: list[NDArray[np.uint8]], part: Sequence[NDArray[np.uint8]]) -> None:
    """OR packed mark tables ``part`` into ``acc`` (table by table, in place)."""
    for a, b in zip(acc, part, strict=True):
        a |= b


def or_words(tables: list[WordArray], part: Sequence[WordMarksPart]) -> None:
    """OR word marks ``part`` into the ``uint64`` ``tables`` (in place): each item is a
    (word ids, bits) pair with unique word ids, a :class:`MaskedWords` or a dense table of
    the same size."""
    for table, item in zip(tables, part, strict=True):
        if isinstance(item, np.ndarray):
            table |= item
        elif isinstance(item, MaskedWords):
            table[item.nonzero()] |= item.values
        else:
            words, bits = item
            table[words] |= bits  # unique word ids: no update is lost


def compact_words(table: WordArray) -> WordMarksPart:
    """A ``uint64`` table in its smallest form, for :func:`or_words`.

    With k nonzero words of W: (word ids, bits) pairs take 16 k B, :class:`MaskedWords`
    W / 8 + 8 k B, the dense table 8 W B. The pairs win below k = W / 64, the dense table
    only when (nearly) every word is nonzero.
    """
    nz = table != 0
    k = int(np.count_nonzero(nz))
    size = int(table.size)
    pairs, masked, dense = 16 * k, (size + 7) // 8 + 8 * k, 8 * size
    if pairs <= min(masked, dense):
        words = np.flatnonzero(nz)
        return words.astype(np.int64), table[words]
    if masked < dense:
        return MaskedWords(np.packbits(nz), table[nz], size)
    return table


class _Reduction:
    """What both OR-reductions share: the tables, the times, the bytes."""

    def __init__(self, tables: list[Any]) -> None:
        self.tables = tables
        self.fk = 0.0
        self.other = 0.0

    def merge(self, part: Sequence[Any]) -> None:  # pragma: no cover - the subclasses say
        raise NotImplementedError

    def __call__(self, res: tuple[list[Any], float, float]) -> None:
        """Reduce a result ``res``: (marks per table, FK [s], other [s])."""
        t0 = time.perf_counter()
        self.merge(res[0])
        self.fk += res[1]
        self.other += res[2] + time.perf_counter() - t0

    @property
    def nbytes(self) -> int:
        """Bytes of the tables [B] (a group's result is at most this large)."""
        return sum(int(t.nbytes) for t in self.tables)


class PackedMarks(_Reduction):
    """OR-reduction of packed mark tables (of chunks or of groups of chunks)."""

    def __init__(self, sizes: Sequence[int]) -> None:
        super().__init__([np.zeros((s + 7) // 8, dtype=np.uint8) for s in sizes])
        self.sizes = list(sizes)

    def merge(self, part: Sequence[NDArray[np.uint8]]) -> None:
        """OR packed tables into these (:func:`or_packed`)."""
        or_packed(self.tables, part)

    def unpacked(self) -> list[BoolArray]:
        """The tables as booleans."""
        return [
            np.unpackbits(a, count=s).astype(bool)
            for a, s in zip(self.tables, self.sizes, strict=True)
        ]


class WordMarks(_Reduction):
    """OR-reduction of word marks into ``uint64`` tables (cylinder chunks or groups)."""

    def __init__(self, sizes: Sequence[int]) -> None:
        super().__init__([np.zeros(s, dtype=np.uint64) for s in sizes])

    def merge(self, part: Sequence[WordMarksPart]) -> None:
        """OR word marks (pairs or dense tables) into these (:func:`or_words`)."""
        or_words(self.tables, part)

    def unpacked(self) -> list[Any]:
        """The tables (words)."""
        return self.tables


def worst_bins(
    joint_sets: Sequence[tuple[int, ...]],
    bins: Sequence[tuple[int, ...]],
    share: Callable[[tuple[int, ...]], float],
) -> float:
    """The largest lock-bin count per unit of sampling share over ``joint_sets`` (``share``:
    the probability that a sample has q_F ∈ A_F)."""
    return max(
        int(np.prod(np.add(b, 2))) / share(js) for js, b in zip(joint_sets, bins, strict=True)
    )
