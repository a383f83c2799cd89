"""Sample statistics of the fault-tolerance indices over many configurations.

Over N configurations (random within the joint limits, :func:`sample_statistics`, or given,
:func:`statistics_of`), the distribution of each summary index -- minimum, quantiles, mean --
and the fraction of configurations where some single (double, ...) locked or free-swinging
failure is fault-intolerant, plus a histogram plot. The configurations are analysed in chunks
(:func:`~ftpin.analysis.analyze.analyze_chunk`), so the working memory is O(chunk); the chunks
of :func:`sample_statistics` run through :meth:`ftpin.execution.Execution.imap`, in this
process or on Dask workers, each returning a small :class:`StatisticsAccumulator` that is
merged in chunk order as it arrives. What is kept per summary index is either

* every value (one float64 per configuration and summary index, about 10 values; from
  :data:`FLOAT32_FROM` configurations one float32, 40 MB for 10^6 configurations), so that
  the quantiles are exact (numpy's linear interpolation; of the values rounded to float32,
  within relative :data:`FLOAT32_ERROR` of float64's) and the mean and standard deviation
  are numpy's over all values; or
* (``relative_error`` alpha, the default of :func:`sample_statistics` above
  :data:`ftpin.limits.MAX_STATISTICS_MB`) a :class:`~ftpin.analysis.sketch.QuantileSketch`
  and the :class:`Moments` of each chunk: every reported quantile is then within relative
  alpha of the value whose rank is the requested one (``floor(q (N - 1))``, numpy's
  ``method="lower"``), min, max and the counts are exact, and the mean and standard deviation
  come from per-chunk sums merged in chunk order (Chan, Golub & LeVeque 1979), so they equal
  the exact ones to rounding. The memory is then bounded by the range of the values, not N.

Summary indices (one value per configuration):

* ``manipulability``, ``min_singular_value``, ``condition_number`` (4.1), (6.7) of J;
* ``worst_relative:f`` -- min over all f-joint locked sets of rho_S (4.4), for f = 1..F;
* with dynamics: ``dynamic_manipulability`` d (4.8), ``min_dynamic_locked:f`` and
  ``min_dynamic_free:f`` -- the smallest locked (physical, docs/theory.md §3) and
  free-swinging (4.19) dynamic index over the f-joint sets.

Singular configurations (rank J < m) have undefined relative indices; they are counted in
:attr:`SampleStatistics.fraction_singular` and left out of the distributions of the relative
indices and of the fault-intolerance fractions (whose denominator is the number of
non-singular configurations). A condition number of ``inf`` is left out of its distribution.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import reduce
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.analysis.sketch import QuantileSketch
from ftpin.analysis.units import IndexUnits, index_words, labelled
from ftpin.errors import ConfigurationError, FtpinError
from ftpin.io.files import as_path, check_writable, write_figure

__all__ = [
    "DEFAULT_QUANTILES",
    "FLOAT32_ERROR",
    "FLOAT32_FROM",
    "IndexStatistics",
    "Moments",
    "SampleStatistics",
    "StatisticsAccumulator",
    "StatisticsMeta",
    "batch_statistics",
    "check_quantiles",
    "image_format",
    "plot_histogram",
]

FloatArray = NDArray[np.float64]
Values = NDArray[np.floating[Any]]  # float64, or float32 (FLOAT32_FROM)

DEFAULT_QUANTILES: tuple[float, ...] = (0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99)
"""Quantiles reported by default (besides min, max and mean)."""

FLOAT32_FROM: int = 500_000
"""Configurations from which the kept values are float32 [configurations]: each is then the
value rounded to float32 (relative error at most 2^-24 = 6e-8), half the memory of float64.
That is far below the sampling error of a quantile of N configurations, sqrt(q (1 - q) / N)
/ f(x_q) with f the density, of order 1e-3 relative at N = 500 000. An index with a
non-zero value outside float32's normal range is kept in float64."""

FLOAT32_ERROR: float = 2.0**-24
"""Relative rounding error of a value kept as float32 [1]."""

_F32 = np.finfo(np.float32)


def jsonable(x: Any) -> Any:
    """Convert numpy values to JSON-ready Python; ``nan``/``inf`` become ``None``."""
    if isinstance(x, np.ndarray):
        return [jsonable(v) for v in x.tolist()] if x.ndim else jsonable(x.item())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, Mapping):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    return x


@dataclass(frozen=True)
class IndexStatistics:
    """Distribution of one summary index over the configurations where it is defined.

    Attributes:
        name: Summary index name (see the module docstring).
        count: Number of configurations where it is defined (finite).
        min, max, mean, std: Of those values (``nan`` when count is 0); std is the
            population standard deviation (numpy's ``ddof=0``).
        quantiles: Quantile level -> value: exact (linear interpolation, numpy's default),
            or from a sketch (:meth:`from_sketch`: within relative alpha of the value of rank
            ``floor(q (count - 1))``).
    """

    name: str
    count: int
    min: float
    max: float
    mean: float
    std: float
    quantiles: Mapping[float, float]

    @classmethod
    def of(
        cls, name: str, values: Values, quantiles: Sequence[float] = DEFAULT_QUANTILES
    ) -> IndexStatistics:
        """Statistics of the finite entries of ``values`` (in float64; ``values`` is left as
        it is, and at most one float64 copy of it is made)."""
        v = np.asarray(values, dtype=float)
        own = v is not values  # a copy of ours: the quantiles may reorder it
        finite = np.isfinite(v)
        if not finite.all():
            v, own = v[finite], True
        if v.size == 0:
            nan = float("nan")
            return cls(name, 0, nan, nan, nan, nan, {float(p): nan for p in quantiles})
        low, high, mean, std = float(v.min()), float(v.max()), float(v.mean()), float(v.std())
        qs: Any = np.quantile(v, list(quantiles), overwrite_input=own) if quantiles else []
        return cls(
            name=name,
            count=int(v.size),
            min=low,
            max=high,
            mean=mean,
            std=std,
            quantiles={float(p): float(x) for p, x in zip(quantiles, qs, strict=True)},
        )

    @classmethod
    def from_sketch(
        cls,
        name: str,
        sketch: QuantileSketch,
        moments: Moments,
        quantiles: Sequence[float] = DEFAULT_QUANTILES,
    ) -> IndexStatistics:
        """Statistics from a quantile sketch (exact count, min, max; quantiles within its
        relative error) and the merged moments of the finite values (mean, std)."""
        nan = float("nan")
        if sketch.count == 0:
            return cls(name, 0, nan, nan, nan, nan, {float(p): nan for p in quantiles})
        return cls(
            name=name,
            count=sketch.count,
            min=sketch.min,
            max=sketch.max,
            mean=moments.mean,
            std=moments.std,
            quantiles={float(p): sketch.quantile(float(p)) for p in quantiles},
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (``nan`` -> ``null``)."""
        return {
            "count": self.count,
            "min": jsonable(self.min),
            "max": jsonable(self.max),
            "mean": jsonable(self.mean),
            "std": jsonable(self.std),
            "quantiles": {f"{p:g}": jsonable(v) for p, v in self.quantiles.items()},
        }


@dataclass(frozen=True)
class Moments:
    """Count, mean and sum of squared deviations of a set of values, mergeable.

    :meth:`merged` combines two sets by the pairwise formula of Chan, Golub & LeVeque (1979):
    with d = mean_b - mean_a and n = n_a + n_b, mean = mean_a + d n_b / n and
    m2 = m2_a + m2_b + d^2 n_a n_b / n. Merging the chunks' moments in chunk order gives the
    same numbers wherever the chunks ran.

    Attributes:
        count: Number of values.
        mean: Their mean (0 when count is 0).
        m2: Sum of squared deviations from the mean.
    """

    count: int = 0
    mean: float = 0.0
    m2: float = 0.0

    @classmethod
    def of(cls, values: FloatArray) -> Moments:
        """The moments of the finite entries of ``values``."""
        v = np.asarray(values, dtype=float)
        v = v[np.isfinite(v)]
        if v.size == 0:
            return cls()
        mean = float(v.mean())
        return cls(int(v.size), mean, float(np.sum((v - mean) ** 2)))

    def merged(self, other: Moments) -> Moments:
        """The moments of both sets of values (this one's first)."""
        if other.count == 0:
            return self
        if self.count == 0:
            return other
        n = self.count + other.count
        d = other.mean - self.mean
        return Moments(
            n,
            self.mean + d * other.count / n,
            self.m2 + other.m2 + d * d * self.count * other.count / n,
        )

    @property
    def std(self) -> float:
        """Population standard deviation sqrt(m2 / count) (``nan`` when empty)."""
        return float(np.sqrt(self.m2 / self.count)) if self.count else float("nan")


@dataclass(frozen=True)
class SampleStatistics:
    """Statistics of the indices of an arm over N configurations.

    Attributes:
        robot, task, joints: The arm, its task and joints.
        count: N.
        failures: Largest failure-set size F analysed.
        seed: Random seed of the sample, or ``None`` for given configurations.
        fraction_singular: Fraction of configurations where J is singular.
        fraction_intolerant: f -> fraction of non-singular configurations where some f-joint
            locked failure is fault-intolerant (rho_S = 0, within
            :data:`ftpin.indices.INTOLERANT_TOL`).
        fraction_free_intolerant: f -> the same for free-swinging failures (d^u_F = 0), or
            ``None`` without dynamics.
        intolerant_by_set: f -> the failure set (joint names) -> the fraction of
            non-singular configurations where that locked failure is fault-intolerant (the
            per-joint breakdown of ``fraction_intolerant``; the sets' shares overlap).
        free_intolerant_by_set: The same for free-swinging failures (empty without
            dynamics).
        indices: Summary index name -> :class:`IndexStatistics`.
        values: Summary index name -> the per-configuration values ``(N,)`` (for plots):
            float64, or float32 from :data:`FLOAT32_FROM` configurations; empty when the
            quantiles come from sketches.
        bounds: f -> the bound sqrt(C(r, f) / C(n, f)) (4.37) of ``worst_relative:f``.
        units: Summary index name -> its unit (:mod:`ftpin.analysis.units`).
        relative_error: ``None`` when the quantiles are exact (every value kept), else the
            relative error alpha of the quantile sketches they come from.
        sketches: Summary index name -> its :class:`~ftpin.analysis.sketch.QuantileSketch`
            (for plots), when the quantiles come from sketches.
        weighted: The limit weighting of the indices (``"effort"``, ``"velocity"``) or
            ``None`` (docs/theory.md §3).
    """

    robot: str
    task: str
    joints: tuple[str, ...]
    count: int
    failures: int
    seed: int | None
    fraction_singular: float
    fraction_intolerant: Mapping[int, float]
    fraction_free_intolerant: Mapping[int, float] | None
    indices: Mapping[str, IndexStatistics]
    values: Mapping[str, Values]
    bounds: Mapping[int, float]
    units: Mapping[str, str] = field(default_factory=dict)
    intolerant_by_set: Mapping[int, Mapping[tuple[str, ...], float]] = field(default_factory=dict)
    free_intolerant_by_set: Mapping[int, Mapping[tuple[str, ...], float]] = field(
        default_factory=dict
    )
    relative_error: float | None = None
    sketches: Mapping[str, QuantileSketch] = field(default_factory=dict)
    weighted: str | None = None

    @property
    def quantile_method(self) -> str:
        """``"exact"``, ``"exact of float32 values (relative error 6e-08)"`` or ``"sketch
        (relative error ALPHA)"``."""
        if self.relative_error is not None:
            return f"sketch (relative error {self.relative_error:g})"
        return (
            f"exact of float32 values (relative error {FLOAT32_ERROR:.1g})"
            if self.float32
            else "exact"
        )

    @property
    def float32(self) -> tuple[str, ...]:
        """The summary indices whose values are kept as float32 (:data:`FLOAT32_FROM`): their
        min, quantiles, max and mean are within relative :data:`FLOAT32_ERROR` of float64's."""
        return tuple(k for k, v in self.values.items() if v.dtype == np.float32)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (without the per-configuration values)."""
        return {
            "robot": self.robot,
            "task": self.task,
            "joints": list(self.joints),
            "count": self.count,
            "failures": self.failures,
            "seed": self.seed,
            "fraction_singular": jsonable(self.fraction_singular),
            "fraction_intolerant": jsonable(self.fraction_intolerant),
            "fraction_free_intolerant": jsonable(self.fraction_free_intolerant),
            "intolerant_by_set": _by_set_json(self.intolerant_by_set),
            "free_intolerant_by_set": _by_set_json(self.free_intolerant_by_set)
            if self.fraction_free_intolerant is not None
            else None,
            "bounds": jsonable(self.bounds),
            "indices": {k: s.to_dict() for k, s in self.indices.items()},
            "units": dict(self.units),
            "quantiles": {"sketch": {"relative_error": self.relative_error}}
            if self.relative_error is not None
            else {"float32": {"relative_error": FLOAT32_ERROR, "indices": list(self.float32)}}
            if self.float32
            else "exact",
            "weighted": self.weighted,
        }

    def __str__(self) -> str:
        """A readable table."""
        src = f"seed {self.seed}" if self.seed is not None else "given configurations"
        lines = [
            f"robot {self.robot}   task {self.task}   {self.count} configurations ({src})",
            f"singular configurations: {100 * self.fraction_singular:.3g} %",
        ]
        if self.weighted:
            lines.append(
                f"indices limit-weighted by the {self.weighted} limits (docs/theory.md §3)"
            )
        for f, fr in self.fraction_intolerant.items():
            shares = [("locked", fr, self.intolerant_by_set)]
            if self.fraction_free_intolerant is not None:
                shares.append(
                    ("free-swinging", self.fraction_free_intolerant[f], self.free_intolerant_by_set)
                )
            lines += [
                f"some {f}-joint {kind} failure fault-intolerant: {_share(v, by.get(f, {}))}"
                for kind, v, by in shares
            ]
        qs = next(iter(self.indices.values())).quantiles if self.indices else {}
        head = (
            f"{'index':<26} {'min':>10} "
            + " ".join(f"{'q' + format(p, 'g'):>10}" for p in qs)
            + f" {'max':>10} {'mean':>10}  unit"
        )
        lines += ["", head]
        for name, s in self.indices.items():
            cells = (
                [_fmt(s.min)]
                + [_fmt(v) for v in s.quantiles.values()]
                + [_fmt(s.max), _fmt(s.mean)]
            )
            unit = f"  [{self.units[name]}]" if name in self.units else ""
            lines.append(f"{name:<26} " + " ".join(f"{c:>10}" for c in cells) + unit)
        for f, b in self.bounds.items():
            lines.append(f"(bound (4.37) on worst_relative:{f}: {b:.6g})")
        if self.relative_error is not None:
            lines.append(
                f"(quantiles from a sketch: each within relative {self.relative_error:g} of "
                f"the value of its rank; min, max and counts exact)"
            )
        elif self.float32:
            lines.append(
                f"(values kept as float32: min, quantiles, max and mean within relative "
                f"{FLOAT32_ERROR:.1g} of float64's; counts exact)"
            )
        return "\n".join(lines)

    def histogram(
        self, index: str, path: str | os.PathLike[str], *, bins: int = 50, force: bool = False
    ) -> None:
        """Save a histogram of one summary index (see :func:`plot_histogram`)."""
        plot_histogram(self, index, path, bins=bins, force=force)


def _fmt(x: float) -> str:
    if not np.isfinite(x):
        return "-" if np.isnan(x) else "inf"
    return f"{x:.4g}"


_SHOWN_SETS = 4
"""The statistics text names at most this many failure sets per share (the JSON all)."""


def _share(total: float, by_set: Mapping[tuple[str, ...], float]) -> str:
    """``"100 % (panda_joint7: 100 %, others 0 %)"``: a share over all failures and the sets'
    shares, largest first (no breakdown when it is 0)."""
    text = f"{100 * total:.3g} %"
    if not total > 0 or not by_set:
        return text
    if len(set(by_set.values())) == 1:
        return f"{text} (each of the {len(by_set)} sets: {100 * next(iter(by_set.values())):.3g} %)"
    ranked = sorted(by_set.items(), key=lambda kv: -kv[1])
    shown = [kv for kv in ranked[:_SHOWN_SETS] if kv[1] > 0]
    rest = [v for _, v in ranked[len(shown) :]]
    parts = [f"{'+'.join(k)}: {100 * v:.3g} %" for k, v in shown]
    if rest:
        top = max(rest)
        parts.append(f"others {'0' if top == 0 else f'<= {100 * top:.3g}'} %")
    return f"{text} ({', '.join(parts)})"


def _by_set_json(by_set: Mapping[int, Mapping[tuple[str, ...], float]]) -> dict[str, Any]:
    return {str(f): {"+".join(k): jsonable(v) for k, v in d.items()} for f, d in by_set.items()}


# --------------------------------------------------------------------------- accumulation
class _Column:
    """The values of one summary index in order: one array, grown by doubling (one block of
    memory, which a long run's many small chunks would fragment), float64 or -- from
    :data:`FLOAT32_FROM` configurations -- float32, until a value would leave float32's normal
    range (then float64 from there on)."""

    __slots__ = ("data", "size")

    def __init__(self, capacity: int = 0) -> None:
        dtype = np.float32 if capacity >= FLOAT32_FROM else np.float64
        self.data: Values = np.empty(max(int(capacity), 0), dtype)
        self.size = 0

    def extend(self, a: Values) -> None:
        if self.data.dtype == np.float32:
            big = np.abs(a[np.isfinite(a) & (a != 0.0)])
            if big.size and not _F32.tiny <= big.min() <= big.max() <= _F32.max:
                self.data = self.data.astype(np.float64)
        need = self.size + a.size
        if need > self.data.size:
            grown = np.empty(max(need, 2 * self.data.size), self.data.dtype)
            grown[: self.size] = self.data[: self.size]
            self.data = grown
        self.data[self.size : need] = a
        self.size = need

    def view(self) -> Values:
        return self.data[: self.size]

    def __getstate__(self) -> Values:
        return self.view()

    def __setstate__(self, values: Values) -> None:
        self.data, self.size = values, values.size


class StatisticsAccumulator:
    """Per-configuration summary values of a stream of batch reports.

    :meth:`add` the :class:`~ftpin.analysis.Report` of each batch (or chunk), or
    :meth:`merge` another accumulator, then :meth:`result`. Only the summary values are kept
    (one float64 per configuration and summary index, float32 from :data:`FLOAT32_FROM`
    configurations) -- or, with ``relative_error``, one
    :class:`~ftpin.analysis.sketch.QuantileSketch` per summary index and the
    :class:`Moments` of each batch (folded in batch order by :meth:`result`, so the mean and
    std depend on the batches, not on how batches were grouped into accumulators and merged)
    -- and a small :class:`StatisticsMeta` of the first batch, so an accumulator is
    small and picklable: a Dask worker returns one per chunk (:mod:`ftpin.execution`), never
    a whole batch report.

    Args:
        relative_error: ``None`` (default): keep every value, exact quantiles. A number
            alpha: keep quantile sketches of that relative error instead (memory bounded by
            the range of the values, not their number).
        capacity: The number of configurations expected (the kept values are allocated for
            it once); more are accepted.
    """

    def __init__(self, relative_error: float | None = None, capacity: int = 0) -> None:
        if relative_error is not None:
            QuantileSketch(relative_error)  # checks it
        self.relative_error = relative_error
        self.capacity = capacity
        self.parts: dict[str, _Column] = {}
        self.sketches: dict[str, QuantileSketch] = {}
        self.moments: dict[str, list[Moments]] = {}  # per batch, in batch order
        self.intolerant: Counter[int] = Counter()
        self.free_intolerant: Counter[int] = Counter()
        self.by_set: Counter[tuple[bool, tuple[str, ...]]] = Counter()  # (free?, joints)
        self.count = 0
        self.singular = 0
        self.meta: StatisticsMeta | None = None

    def add(self, b: Any) -> None:
        """Accumulate the summary values of one batch."""
        if self.meta is None:
            self.meta = StatisticsMeta.of(b)
        sing = b.singular
        ok = ~sing
        self.count += len(b)
        self.singular += int(sing.sum())
        self._put("manipulability", b.manipulability)
        self._put("min_singular_value", b.min_singular_value)
        self._put("condition_number", b.condition_number)
        if b.dynamic_manipulability is not None:
            self._put("dynamic_manipulability", b.dynamic_manipulability)
        for f, wc in b.worst_case.items():
            self._put(f"worst_relative:{f}", wc.relative_manipulability)
            self.intolerant[f] += int(np.sum(ok & (wc.relative_manipulability == 0.0)))
        if b.dynamic_manipulability is not None:
            for f in b.worst_case:
                dl = [
                    fr.dynamic_locked
                    for fr in b.failures
                    if len(fr.locked) == f and not fr.free and fr.dynamic_locked is not None
                ]
                du = [
                    fr.dynamic_free
                    for fr in b.failures
                    if len(fr.free) == f and not fr.locked and fr.dynamic_free is not None
                ]
                if dl:
                    self._put(f"min_dynamic_locked:{f}", np.minimum.reduce(dl))
                if du:
                    mdu = np.minimum.reduce(du)
                    self._put(f"min_dynamic_free:{f}", mdu)
                    self.free_intolerant[f] += int(np.sum(ok & (mdu == 0.0)))
        for fr in b.failures:
            if fr.fault_intolerant is None or bool(fr.locked) == bool(fr.free):
                continue  # mixed failures have no share of their own
            if fr.free and b.dynamic_manipulability is None:
                continue
            key = (bool(fr.free), fr.free or fr.locked)
            self.by_set[key] += int(np.sum(ok & fr.fault_intolerant))

    def _put(self, name: str, v: FloatArray) -> None:
        a = np.asarray(v, dtype=float)
        if self.relative_error is None:
            if name not in self.parts:
                self.parts[name] = _Column(self.capacity)
            self.parts[name].extend(a)
            return
        if name not in self.sketches:
            self.sketches[name] = QuantileSketch(self.relative_error)
        self.sketches[name].add(a)
        self.moments.setdefault(name, []).append(Moments.of(a))

    def merge(self, other: StatisticsAccumulator) -> None:
        """Append another accumulator's configurations after this one's (chunk order).

        Merging the accumulators of consecutive chunks in their order gives the same values,
        bit for bit, as adding all their batches to one accumulator (exact values); with
        sketches, the same sketches (integer counts) and the same moments wherever the
        chunks ran.

        Raises:
            FtpinError: The two accumulators keep different things (exact values and
                sketches, or sketches of different relative errors).
        """
        if other.relative_error != self.relative_error:
            raise FtpinError(
                f"cannot merge statistics with quantiles {_method(other.relative_error)} into "
                f"statistics with quantiles {_method(self.relative_error)}"
            )
        if self.meta is None:
            self.meta = other.meta
        for k, v in other.parts.items():
            if k not in self.parts:
                self.parts[k] = _Column(self.capacity)
            self.parts[k].extend(v.view())
        for k, sk in other.sketches.items():
            if k not in self.sketches:
                self.sketches[k] = QuantileSketch(sk.relative_error)
            self.sketches[k].merge(sk)
            self.moments.setdefault(k, []).extend(other.moments[k])
        self.intolerant.update(other.intolerant)  # adds the counts
        self.free_intolerant.update(other.free_intolerant)
        self.by_set.update(other.by_set)
        self.count += other.count
        self.singular += other.singular

    def result(self, quantiles: Sequence[float], seed: int | None) -> SampleStatistics:
        """The statistics of everything added (``seed``: of the sample, or ``None``)."""
        b = self.meta
        if b is None:  # pragma: no cover - callers check N >= 1
            raise ConfigurationError("no configurations")
        values = {k: col.view() for k, col in self.parts.items()}
        if self.relative_error is None:
            indices = {k: IndexStatistics.of(k, v, quantiles) for k, v in values.items()}
        else:
            indices = {
                k: IndexStatistics.from_sketch(
                    k, sk, reduce(Moments.merged, self.moments[k], Moments()), quantiles
                )
                for k, sk in self.sketches.items()
            }
        nonsing = self.count - self.singular
        frac = {f: (c / nonsing if nonsing else float("nan")) for f, c in self.intolerant.items()}
        ffrac = None
        if b.dynamic:
            ffrac = {
                f: (c / nonsing if nonsing else float("nan"))
                for f, c in self.free_intolerant.items()
            }
        return SampleStatistics(
            robot=b.robot,
            task=b.task,
            joints=b.joints,
            count=self.count,
            failures=max(b.bounds) if b.bounds else 0,
            seed=seed,
            fraction_singular=self.singular / self.count,
            fraction_intolerant=frac,
            fraction_free_intolerant=ffrac,
            indices=indices,
            values=values,
            bounds=dict(b.bounds),
            units={k: b.units.of_index(k) for k in indices},
            intolerant_by_set=self._shares(False, nonsing),
            free_intolerant_by_set=self._shares(True, nonsing) if b.dynamic else {},
            relative_error=self.relative_error,
            sketches=dict(self.sketches),
            weighted=b.weighted,
        )

    def _shares(self, free: bool, nonsing: int) -> dict[int, dict[tuple[str, ...], float]]:
        """f -> set -> the share of the non-singular configurations where it is intolerant."""
        out: dict[int, dict[tuple[str, ...], float]] = {}
        for (is_free, joints), c in self.by_set.items():
            if is_free == free:
                share = c / nonsing if nonsing else float("nan")
                out.setdefault(len(joints), {})[joints] = share
        return out


def _method(relative_error: float | None) -> str:
    return (
        "exact" if relative_error is None else f"from sketches of relative error {relative_error:g}"
    )


@dataclass(frozen=True)
class StatisticsMeta:
    """What a :class:`SampleStatistics` needs of the batch reports besides their values.

    Attributes:
        robot, task, joints: The arm, its task and joints.
        dynamic: Whether the dynamic indices were computed.
        bounds: f -> the bound sqrt(C(r, f) / C(n, f)) (4.37), for f = 1..F.
        units: The units of the indices.
        weighted: The limit weighting of the indices, or ``None``.
    """

    robot: str
    task: str
    joints: tuple[str, ...]
    dynamic: bool
    bounds: Mapping[int, float]
    units: IndexUnits
    weighted: str | None = None

    @classmethod
    def of(cls, b: Any) -> StatisticsMeta:
        """The meta data of one batch report."""
        return cls(
            robot=b.robot,
            task=b.task,
            joints=tuple(b.joints),
            dynamic=b.dynamic_manipulability is not None,
            bounds={f: float(wc.bound) for f, wc in b.worst_case.items()},
            units=b.units,
            weighted=b.weighted,
        )


def check_quantiles(quantiles: Iterable[float]) -> tuple[float, ...]:
    """Quantile levels, checked to be in [0, 1].

    Raises:
        FtpinError: A level outside [0, 1].
    """
    try:
        qs = tuple(float(q) for q in quantiles)
    except (TypeError, ValueError):
        raise FtpinError(
            f"quantile levels must be a list of numbers in [0, 1]; got {quantiles!r}"
        ) from None
    bad = [q for q in qs if not 0.0 <= q <= 1.0]
    if bad:
        raise FtpinError(f"quantile levels must be in [0, 1]; got {bad}")
    return qs


def batch_statistics(
    batch: Any, quantiles: Sequence[float] = DEFAULT_QUANTILES
) -> SampleStatistics:
    """Sample statistics of the :class:`~ftpin.analysis.Report` of a batch.

    Raises:
        FtpinError: ``batch`` is not the report of a batch; bad quantile levels.
    """
    if not getattr(batch, "shape", ()) or not hasattr(batch, "worst_case"):
        raise FtpinError(
            "batch_statistics needs the report of a batch (ftpin.analyze of an (N, n) array); "
            f"got {batch!r:.80} of type {type(batch).__name__}"
        )
    acc = StatisticsAccumulator(capacity=len(batch))
    acc.add(batch)
    return acc.result(check_quantiles(quantiles), None)


# --------------------------------------------------------------------------- plot
def plot_histogram(
    stats: SampleStatistics,
    index: str,
    path: str | os.PathLike[str],
    *,
    bins: int = 50,
    force: bool = False,
) -> None:
    """Histogram of one summary index over the configurations, saved as PNG or SVG.

    ``worst_relative:f`` plots also mark the bound (4.37). The file is written atomically
    (an interrupted run leaves no partial file) and never overwrites one unless ``force``.

    Raises:
        FtpinError: ``stats`` not a SampleStatistics, unknown index (lists the available ones),
            bad ``bins``, or a path that is not .png/.svg.
        OutputExistsError: The file exists and ``force`` is false.
    """
    if not isinstance(stats, SampleStatistics):
        raise FtpinError(
            f"plot_histogram needs a SampleStatistics (from sample_statistics); got "
            f"{stats!r:.80} of type {type(stats).__name__}"
        )
    if index not in stats.indices:
        raise FtpinError(
            f"no summary index {index!r} in these statistics; available: {', '.join(stats.indices)}"
        )
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or not 1 <= bins <= 10000:
        raise FtpinError(f"bins must be an integer in 1..10000; got {bins!r}")
    fmt = image_format(path)
    check_writable(path, force=force)
    from matplotlib.figure import Figure  # lazy (import time); not pyplot: backend left alone

    if index in stats.values:
        v = stats.values[index]
        v = v[np.isfinite(v)]
        w = None
    else:  # sketched: each bucket's value, weighted by its count (bins wider than alpha)
        v, counts = stats.sketches[index].histogram()
        w = counts.astype(float)
    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.subplots()
    ax.hist(v, bins=int(bins), weights=w, color="#4c72b0")
    if index.startswith("worst_relative:"):
        b = stats.bounds.get(int(index.split(":")[1]))
        if b is not None:
            ax.axvline(b, color="k", ls="--", lw=1, label=f"bound (4.37) = {b:.3g}")
            ax.legend()
    unit = stats.units.get(index)
    ax.set_xlabel(labelled(index_words(index), unit) if unit else index_words(index))
    ax.set_ylabel("number of configurations")
    ax.set_title(f"{stats.robot}, task {stats.task}, N = {stats.count}")
    write_figure(path, fig, dpi=120, fmt=fmt, force=force)


def image_format(path: str | os.PathLike[str]) -> str:
    """The image format of an output path: ``"png"`` or ``"svg"`` from its extension.

    Raises:
        FtpinError: The path is not a path, or ends in neither ``.png`` nor ``.svg``.
    """
    ext = os.path.splitext(as_path(path, "image"))[1].lower()
    if ext not in (".png", ".svg"):
        raise FtpinError(f"image file {os.fspath(path)!r} must end in .png or .svg")
    return ext[1:]
