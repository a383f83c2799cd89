"""A mergeable quantile sketch with a relative-error guarantee (DDSketch).

The sample statistics of :mod:`ftpin.analysis.statistics` keep every value when they fit
:data:`ftpin.limits.MAX_STATISTICS_MB` (exact quantiles). Above that they keep, per summary
index, a :class:`QuantileSketch`: the log-bucket histogram of DDSketch (Masson, Rim & Lee,
"DDSketch: a fast and fully-mergeable quantile sketch with relative-error guarantees",
VLDB 2019). With relative accuracy alpha and gamma = (1 + alpha) / (1 - alpha), a positive
value x goes to bucket

    i = ceil(log_gamma x),   i.e.  gamma^(i-1) < x <= gamma^i,

and the bucket's value is x_i = 2 gamma^i / (gamma + 1), so (1 - alpha) x <= x_i < (1 + alpha) x
for every x in bucket i. Negative values go to a mirrored store of -x; zeros, NaN and
+-inf are counted apart (the statistics leave non-finite values out of the distributions).

Guarantee: :meth:`QuantileSketch.quantile` ``(q)`` returns a value within relative ``alpha``
of the order statistic of rank ``floor(q (N - 1))`` (0-based) of the N finite values held,
i.e. of ``numpy.quantile(values, q, method="lower")``: the bucket holding that rank is found
from the exact integer counts, so only the bucket's width is lost. The extremes ``q = 0`` and
``q = 1`` give the exact minimum and maximum, which are kept besides the buckets.

The counts are integers and a merge adds them bucket by bucket, so merging is exact and
independent of order: the sketch of the concatenation of two sets of values is the merge of
their sketches, identical in every bucket. The memory is bounded by the range of the values,
not their number: about ln(max / min) / (2 alpha) buckets (11 500 for ten decades at
alpha = 0.001), at most about 730 000 over all positive doubles.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.analysis.errors import SketchError

__all__ = ["DEFAULT_RELATIVE_ERROR", "QuantileSketch"]

DEFAULT_RELATIVE_ERROR: float = 1e-3
"""Relative accuracy alpha of the quantile sketches of the sample statistics [1]."""

_ALPHA_RANGE = (1e-6, 0.5)
IntArray = NDArray[np.int64]


class _Store:
    """Dense integer counts of consecutive bucket keys ``lo .. lo + len(counts) - 1``.

    Both ends are non-zero (or the store is empty), so the same multiset of keys always
    gives the same ``(lo, counts)``, however it was added or merged.
    """

    __slots__ = ("counts", "lo")

    def __init__(self) -> None:
        self.lo = 0
        self.counts: IntArray = np.zeros(0, dtype=np.int64)

    @property
    def total(self) -> int:
        return int(self.counts.sum())

    def add_keys(self, keys: IntArray) -> None:
        if keys.size:
            lo = int(keys.min())
            self.add_dense(lo, np.bincount(keys - lo).astype(np.int64, copy=False))

    def add_dense(self, lo: int, counts: IntArray) -> None:
        if counts.size == 0:
            return
        if self.counts.size == 0:
            self.lo, self.counts = lo, counts.copy()
            return
        new_lo = min(self.lo, lo)
        new_hi = max(self.lo + self.counts.size, lo + counts.size)
        if new_lo != self.lo or new_hi != self.lo + self.counts.size:
            grown = np.zeros(new_hi - new_lo, dtype=np.int64)
            grown[self.lo - new_lo : self.lo - new_lo + self.counts.size] = self.counts
            self.lo, self.counts = new_lo, grown
        self.counts[lo - self.lo : lo - self.lo + counts.size] += counts

    def key_of_rank(self, rank: int, *, descending: bool = False) -> int:
        """The key of the bucket holding the 0-based ``rank`` (keys ascending, or
        descending)."""
        c = self.counts[::-1] if descending else self.counts
        i = int(np.searchsorted(np.cumsum(c), rank, side="right"))
        return self.lo + (self.counts.size - 1 - i if descending else i)

    def sparse(self) -> tuple[int, NDArray[np.uint32], IntArray]:
        nz = np.flatnonzero(self.counts)
        return self.lo, nz.astype(np.uint32), self.counts[nz]

    @classmethod
    def from_sparse(cls, lo: int, offsets: NDArray[np.uint32], counts: IntArray) -> _Store:
        s = cls()
        if counts.size:
            s.lo = int(lo)
            s.counts = np.zeros(int(offsets[-1]) + 1, dtype=np.int64)
            s.counts[offsets.astype(np.int64)] = counts
        return s


class QuantileSketch:
    """DDSketch of a stream of float values: relative-error quantiles, exact merges.

    :meth:`add` arrays of values (vectorised: one ``log``, one ``bincount``), :meth:`merge`
    another sketch, then read :meth:`quantile`. See the module docstring for the bucket
    formula and the guarantee. Pickles compactly (only the non-empty buckets), so a Dask
    worker can return one per chunk.

    Attributes:
        relative_error: alpha [1].
        count: Finite values held (negative, zero and positive).
        zeros: Values exactly 0.
        nan: NaN values seen (not held).
        posinf, neginf: +inf and -inf values seen (not held).
        min, max: The exact smallest and largest finite value (``nan`` when empty).
    """

    def __init__(self, relative_error: float = DEFAULT_RELATIVE_ERROR) -> None:
        """Args:
        relative_error: alpha in [1e-6, 0.5) [1].

        Raises:
            SketchError: alpha outside that range.
        """
        a = relative_error
        lo, hi = _ALPHA_RANGE
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not lo <= a < hi:
            raise SketchError(
                f"relative error of a quantile sketch must be a number in [{lo:g}, {hi:g}); "
                f"got {relative_error!r}"
            )
        self.relative_error = float(a)
        self._ln_gamma = math.log1p(2 * self.relative_error / (1 - self.relative_error))
        self._pos = _Store()
        self._neg = _Store()
        self.zeros = 0
        self.nan = 0
        self.posinf = 0
        self.neginf = 0
        self._min = math.inf
        self._max = -math.inf

    # ------------------------------------------------------------------ reading
    @property
    def gamma(self) -> float:
        """gamma = (1 + alpha) / (1 - alpha), the ratio of consecutive bucket bounds [1]."""
        return math.exp(self._ln_gamma)

    @property
    def count(self) -> int:
        """Finite values held."""
        return self._pos.total + self._neg.total + self.zeros

    @property
    def min(self) -> float:
        """The exact smallest finite value (``nan`` when empty)."""
        return self._min if self.count else math.nan

    @property
    def max(self) -> float:
        """The exact largest finite value (``nan`` when empty)."""
        return self._max if self.count else math.nan

    @property
    def buckets(self) -> int:
        """Buckets allocated (the memory is 8 bytes per bucket)."""
        return int(self._pos.counts.size + self._neg.counts.size)

    def _value(self, key: int) -> float:
        """x_i = 2 gamma^i / (gamma + 1): within relative alpha of every value of bucket i."""
        return 2.0 * math.exp(key * self._ln_gamma) / (self.gamma + 1.0)

    def quantile(self, q: float) -> float:
        """The value at quantile level ``q`` in [0, 1], within relative alpha of the order
        statistic of rank ``floor(q (N - 1))`` (``numpy.quantile(..., method="lower")``);
        ``q = 0`` and ``q = 1`` give the exact minimum and maximum; ``nan`` when empty.

        Raises:
            SketchError: ``q`` outside [0, 1].
        """
        if not 0.0 <= q <= 1.0:
            raise SketchError(f"quantile level must be in [0, 1]; got {q!r}")
        n = self.count
        if n == 0:
            return math.nan
        if q == 0.0:
            return self._min
        if q == 1.0:
            return self._max
        rank = int(np.floor((n - 1) * q))  # numpy's "lower" index, the same float formula
        neg = self._neg.total
        if rank < neg:  # most negative first: the mirrored store's keys descending
            x = -self._value(self._neg.key_of_rank(rank, descending=True))
        elif rank < neg + self.zeros:
            x = 0.0
        else:
            x = self._value(self._pos.key_of_rank(rank - neg - self.zeros))
        return min(max(x, self._min), self._max)  # clamping only brings it closer

    def histogram(self) -> tuple[NDArray[np.float64], IntArray]:
        """The non-empty buckets as (value x_i, count), values ascending (zeros as 0.0)."""
        parts_x: list[NDArray[np.float64]] = []
        parts_c: list[IntArray] = []
        for store, sign in ((self._neg, -1.0), (self._pos, 1.0)):
            lo, off, c = store.sparse()
            keys = lo + off.astype(np.int64)
            x = sign * 2.0 * np.exp(keys * self._ln_gamma) / (self.gamma + 1.0)
            if sign < 0:
                x, c = x[::-1], c[::-1]
            parts_x.append(x)
            parts_c.append(c)
            if sign < 0 and self.zeros:
                parts_x.append(np.zeros(1))
                parts_c.append(np.array([self.zeros], dtype=np.int64))
        return np.concatenate(parts_x), np.concatenate(parts_c)

    # ------------------------------------------------------------------ adding
    def add(self, values: ArrayLike) -> None:
        """Count every value of ``values`` (any shape)."""
        v = np.asarray(values, dtype=float).ravel()
        if v.size == 0:
            return
        finite = np.isfinite(v)
        if not finite.all():
            self.nan += int(np.isnan(v).sum())
            self.posinf += int((v == math.inf).sum())
            self.neginf += int((v == -math.inf).sum())
            v = v[finite]
            if v.size == 0:
                return
        self._min = min(self._min, float(v.min()))
        self._max = max(self._max, float(v.max()))
        pos = v[v > 0]
        neg = v[v < 0]
        self.zeros += int(v.size - pos.size - neg.size)
        self._pos.add_keys(self._keys(pos))
        self._neg.add_keys(self._keys(-neg))

    def _keys(self, x: NDArray[np.float64]) -> IntArray:
        return np.ceil(np.log(x) / self._ln_gamma).astype(np.int64)

    def merge(self, other: QuantileSketch) -> None:
        """Add another sketch's counts (exact; the order of merges does not matter).

        Raises:
            SketchError: The two sketches have different relative errors.
        """
        if other.relative_error != self.relative_error:
            raise SketchError(
                f"cannot merge a quantile sketch of relative error {other.relative_error:g} "
                f"into one of {self.relative_error:g}"
            )
        self._pos.add_dense(other._pos.lo, other._pos.counts)
        self._neg.add_dense(other._neg.lo, other._neg.counts)
        self.zeros += other.zeros
        self.nan += other.nan
        self.posinf += other.posinf
        self.neginf += other.neginf
        self._min = min(self._min, other._min)
        self._max = max(self._max, other._max)

    # ------------------------------------------------------------------ identity, pickling
    def _scalars(self) -> tuple[float, ...]:
        return (
            self.relative_error,
            self.zeros,
            self.nan,
            self.posinf,
            self.neginf,
            self._min,
            self._max,
        )

    def __eq__(self, other: object) -> bool:
        """The same relative error, the same counts in every bucket, the same extremes."""
        if not isinstance(other, QuantileSketch):
            return NotImplemented
        same_stores = all(
            a.lo == b.lo and np.array_equal(a.counts, b.counts)
            for a, b in ((self._pos, other._pos), (self._neg, other._neg))
        )
        return same_stores and self._scalars() == other._scalars()

    __hash__ = None  # type: ignore[assignment]

    def __getstate__(self) -> tuple[Any, ...]:
        """The pickled state: the relative error, both stores (sparse), the other scalars."""
        alpha, *rest = self._scalars()
        return (alpha, self._pos.sparse(), self._neg.sparse(), *rest)

    def __setstate__(self, state: tuple[Any, ...]) -> None:
        alpha, pos, neg, zeros, nan, posinf, neginf, lo, hi = state
        self.__init__(alpha)  # type: ignore[misc]
        self._pos = _Store.from_sparse(*pos)
        self._neg = _Store.from_sparse(*neg)
        self.zeros, self.nan, self.posinf, self.neginf = zeros, nan, posinf, neginf
        self._min, self._max = lo, hi

    def __repr__(self) -> str:
        return (
            f"QuantileSketch(relative_error={self.relative_error:g}, count={self.count}, "
            f"buckets={self.buckets})"
        )
