"""Mark tables of the general workspace method: bits of (key, lock bins[, azimuth]).

docs/theory.md §7.3. A sample q marks the pair (key of x(q), bins of its lock angles q_F) in
the table of failure set F. Joint k's lock angles are cut into the bins of a
:class:`Lattice`; :func:`lock_keys` turns keys and angles into table bits and
:meth:`Lattice.required` says which bins a range of lock angles needs marked. A table is a
``uint64`` array, bit k being bit k % 64 of word k // 64; a chunk returns its bits as dense
words or as sorted (word, bits) pairs (:func:`pack_bits`, the smaller), and :class:`Marks`
ORs them together (OR is order-free: the tables do not depend on where or in which order
the chunks ran).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Lattice", "Marks", "MarksPart", "lock_keys", "pack_bits", "popcount", "unpack"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]
WordArray = NDArray[np.uint64]

MarksPart = WordArray | tuple[IntArray, WordArray]
"""One table's bits from a chunk: dense words, or (word ids, bits) pairs with unique ids."""


@dataclass(frozen=True)
class Lattice:
    """Lock-angle bins of one joint: bin j holds [origin + j width, origin + (j + 1) width].

    Attributes:
        origin: Start of bin 0 [rad | m].
        width: Bin width [rad | m].
        count: Bins.
        wrap: The bins cover a full circle exactly (indices are taken modulo ``count``).
    """

    origin: float
    width: float
    count: int
    wrap: bool = False

    @classmethod
    def around(cls, lower: float, upper: float, bins: int) -> Lattice:
        """``bins`` bins over [lower, upper] and one more beyond each end: a cell meets
        W_k(θ) for θ in both [a − Δ, a] and [a, a + Δ] only if the set of its lock angles
        reaches a itself (when that set is an interval), so the ends of a range are tested
        exactly rather than within a bin."""
        width = (upper - lower) / bins
        return cls(lower - width, width, bins + 2)

    @property
    def end(self) -> float:
        """End of the last bin [rad | m]."""
        return self.origin + self.count * self.width

    def bins(self, q: FloatArray) -> tuple[IntArray, BoolArray]:
        """Bin of each value q and whether it lies in the lattice."""
        j = np.floor((q - self.origin) / self.width).astype(np.int64)
        if self.wrap:
            return j % self.count, np.ones(j.shape, dtype=bool)
        return np.clip(j, 0, self.count - 1), (q >= self.origin) & (q <= self.end)

    def required(self, lower: float, upper: float, plo: float, phi: float) -> BoolArray:
        """(count,) bins a lock range [lower, upper] needs marked, within Φ = [plo, phi]:
        those between its ends, rounded to the nearest bin edges, and one beyond each end
        (:meth:`around`), but none that lies beyond Φ (nothing can mark it)."""
        ia = round((lower - self.origin) / self.width)
        ib = round((upper - self.origin) / self.width)
        j = np.arange(ia - 1, ib + 1)
        out = np.zeros(self.count, dtype=bool)
        if self.wrap:
            out[j % self.count] = True
            return out
        tol = 1e-9 * max(1.0, phi - plo)
        lo, hi = self.origin + j * self.width, self.origin + (j + 1) * self.width
        out[j[(j >= 0) & (j < self.count) & (hi > plo + tol) & (lo < phi - tol)]] = True
        return out


def lock_keys(
    lattices: Sequence[Lattice], joints: Sequence[int], base: IntArray, Q: FloatArray
) -> tuple[IntArray, BoolArray]:
    """Table keys (base key, bins of the joints, mixed radix) of samples Q, and which count
    (a base key >= 0 and every lock angle in its lattice)."""
    ok = base >= 0
    key = base.copy()
    for lat, k in zip(lattices, joints, strict=True):
        j, inside = lat.bins(Q[:, k])
        ok &= inside
        key = key * lat.count + j
    return key, ok


def required_bins(lattices: Sequence[Lattice], ranges: Sequence[tuple[float, ...]]) -> BoolArray:
    """(∏ counts,) bins a set's lock ranges need marked: the outer product of each joint's
    :meth:`Lattice.required` for its (lower, upper, Φ lower, Φ upper)."""
    req = np.ones(1, dtype=bool)
    for lat, (a, b, plo, phi) in zip(lattices, ranges, strict=True):
        req = np.logical_and.outer(req, lat.required(a, b, plo, phi)).reshape(-1)
    return req


def pack_bits(keys: IntArray, size: int) -> MarksPart:
    """The bits ``keys`` of a table of ``size`` bits: dense words when the table is small
    next to the keys, else the sorted (word ids, OR-ed bits) pairs."""
    k = np.asarray(keys, dtype=np.int64)
    if size <= 32 * k.size:
        b = np.zeros(-(-size // 64) * 64, dtype=bool)
        b[k] = True
        return np.packbits(b, bitorder="little").view("<u8")
    k = np.sort(k.astype(np.uint32)).astype(np.int64) if size < 2**32 else np.sort(k)
    words = k >> 6
    bits = np.left_shift(np.uint64(1), (k & 63).astype(np.uint64))
    if k.size == 0:
        return words, bits
    start = np.flatnonzero(np.r_[True, words[1:] != words[:-1]])
    return words[start], np.bitwise_or.reduceat(bits, start)


def unpack(table: WordArray, size: int) -> BoolArray:
    """The (size,) bits of a table."""
    return np.unpackbits(table.view(np.uint8), count=size, bitorder="little").view(bool)


def popcount(table: WordArray) -> int:
    """Bits set in a table."""
    return int(np.bitwise_count(table).sum())


class Marks:
    """OR-reduction of chunk results (marks per table, FK [s], other [s]) into tables."""

    def __init__(self, sizes: Sequence[int]) -> None:
        self.sizes = list(sizes)
        self.tables = [np.zeros(-(-s // 64), dtype=np.uint64) for s in sizes]
        self.fk = self.other = 0.0

    def __call__(self, res: tuple[Sequence[MarksPart], float, float]) -> None:
        """OR a chunk's (or a group's) result into the tables."""
        t0 = time.perf_counter()
        for table, part in zip(self.tables, res[0], strict=True):
            if isinstance(part, np.ndarray):
                table |= part
            else:
                table[part[0]] |= part[1]  # unique word ids: no update is lost
        self.fk += res[1]
        self.other += res[2] + time.perf_counter() - t0

    def compact(self) -> list[Any]:
        """The tables in their smaller form (pairs when few words are nonzero)."""
        out: list[Any] = []
        for t in self.tables:
            nz = np.flatnonzero(t)
            out.append((nz.astype(np.int64), t[nz]) if 2 * nz.size < t.size else t)
        return out
