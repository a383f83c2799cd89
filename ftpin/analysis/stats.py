"""Sample statistics of the fault-tolerance indices over many configurations.

Over N configurations (random within the joint limits, or given), the distribution of each
summary index -- minimum, quantiles, mean -- and the fraction of configurations where some
single (double, ...) locked or free-swinging failure is fault-intolerant, plus a histogram
plot. The configurations are streamed in chunks through
:func:`ftpin.analysis.batch.iter_analyze`, so the working memory is O(chunk); what is kept
is one float64 per configuration and summary index (about 10 values, 80 MB for 10^6
configurations), so that the quantiles are exact.

Summary indices (one value per configuration):

* ``manipulability``, ``min_singular_value``, ``condition_number`` (4.1), (6.7) of J;
* ``worst_relative:f`` -- min over all f-joint locked sets of rho_S (4.4), for f = 1..F;
* with dynamics: ``dynamic_manipulability`` d (4.8), ``min_dynamic_locked:f`` and
  ``min_dynamic_free:f`` -- the smallest locked (physical, SPEC §3) and free-swinging (4.19)
  dynamic index over the f-joint sets.

Singular configurations (rank J < m) have undefined relative indices; they are counted in
:attr:`SampleStatistics.fraction_singular` and left out of the distributions of the relative
indices and of the fault-intolerance fractions (whose denominator is the number of
non-singular configurations). A condition number of ``inf`` is left out of its distribution.
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin.analysis.batch import (
    DEFAULT_CHUNK,
    BatchReport,
    _check_chunk,
    iter_analyze,
)
from ftpin.analysis.report import jsonable
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError, FtpinError
from ftpin.execution import resolve_execution
from ftpin.io.files import check_writable, write_bytes_atomic
from ftpin.tasks import Task

__all__ = [
    "DEFAULT_QUANTILES",
    "IndexStatistics",
    "SampleStatistics",
    "batch_statistics",
    "plot_histogram",
    "sample_statistics",
    "statistics_of",
]

FloatArray = NDArray[np.float64]

DEFAULT_QUANTILES: tuple[float, ...] = (0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99)
"""Quantiles reported by default (besides min, max and mean)."""


@dataclass(frozen=True)
class IndexStatistics:
    """Distribution of one summary index over the configurations where it is defined.

    Attributes:
        name: Summary index name (see the module docstring).
        count: Number of configurations where it is defined (finite).
        min, max, mean, std: Of those values (``nan`` when count is 0).
        quantiles: Quantile level -> value (linear interpolation, numpy's default).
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
        cls, name: str, values: FloatArray, quantiles: Sequence[float] = DEFAULT_QUANTILES
    ) -> IndexStatistics:
        """Statistics of the finite entries of ``values``."""
        v = np.asarray(values, dtype=float)
        v = v[np.isfinite(v)]
        if v.size == 0:
            nan = float("nan")
            return cls(name, 0, nan, nan, nan, nan, {float(p): nan for p in quantiles})
        qs = np.quantile(v, list(quantiles)) if quantiles else np.array([])
        return cls(
            name=name,
            count=int(v.size),
            min=float(v.min()),
            max=float(v.max()),
            mean=float(v.mean()),
            std=float(v.std()),
            quantiles={float(p): float(x) for p, x in zip(quantiles, qs, strict=True)},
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
        indices: Summary index name -> :class:`IndexStatistics`.
        values: Summary index name -> the per-configuration values ``(N,)`` (for plots).
        bounds: f -> the bound sqrt(C(r, f) / C(n, f)) (4.37) of ``worst_relative:f``.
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
    values: Mapping[str, FloatArray]
    bounds: Mapping[int, float]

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
            "fraction_intolerant": {
                str(k): jsonable(v) for k, v in self.fraction_intolerant.items()
            },
            "fraction_free_intolerant": None
            if self.fraction_free_intolerant is None
            else {str(k): jsonable(v) for k, v in self.fraction_free_intolerant.items()},
            "bounds": {str(k): jsonable(v) for k, v in self.bounds.items()},
            "indices": {k: s.to_dict() for k, s in self.indices.items()},
        }

    def to_text(self) -> str:
        """A readable table."""
        src = f"seed {self.seed}" if self.seed is not None else "given configurations"
        lines = [
            f"robot {self.robot}   task {self.task}   {self.count} configurations ({src})",
            f"singular configurations: {100 * self.fraction_singular:.3g} %",
        ]
        for f, fr in self.fraction_intolerant.items():
            line = f"some {f}-joint locked failure fault-intolerant: {100 * fr:.3g} %"
            if self.fraction_free_intolerant is not None:
                line += f"   free-swinging: {100 * self.fraction_free_intolerant[f]:.3g} %"
            lines.append(line)
        qs = next(iter(self.indices.values())).quantiles if self.indices else {}
        head = (
            f"{'index':<26} {'min':>10} "
            + " ".join(f"{'q' + format(p, 'g'):>10}" for p in qs)
            + f" {'max':>10} {'mean':>10}"
        )
        lines += ["", head]
        for name, s in self.indices.items():
            cells = (
                [_fmt(s.min)]
                + [_fmt(v) for v in s.quantiles.values()]
                + [_fmt(s.max), _fmt(s.mean)]
            )
            lines.append(f"{name:<26} " + " ".join(f"{c:>10}" for c in cells))
        for f, b in self.bounds.items():
            lines.append(f"(bound (4.37) on worst_relative:{f}: {b:.6g})")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.to_text()

    def histogram(
        self, index: str, path: str | os.PathLike[str], *, bins: int = 50, force: bool = False
    ) -> None:
        """Save a histogram of one summary index (see :func:`plot_histogram`)."""
        plot_histogram(self, index, path, bins=bins, force=force)


def _fmt(x: float) -> str:
    if not np.isfinite(x):
        return "-" if np.isnan(x) else "inf"
    return f"{x:.4g}"


# --------------------------------------------------------------------------- accumulation
class _Accumulator:
    """Per-configuration summary values of a stream of batch reports."""

    def __init__(self) -> None:
        self.parts: dict[str, list[FloatArray]] = {}
        self.intolerant: dict[int, int] = {}
        self.free_intolerant: dict[int, int] = {}
        self.count = 0
        self.singular = 0
        self.meta: _Meta | None = None

    def add(self, b: BatchReport) -> None:
        if self.meta is None:
            self.meta = _meta_of(b)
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
            self.intolerant[f] = self.intolerant.get(f, 0) + int(
                np.sum(ok & (wc.relative_manipulability == 0.0))
            )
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
                    self._put(f"min_dynamic_locked:{f}", np.min(np.stack(dl, axis=1), axis=1))
                if du:
                    mdu = np.min(np.stack(du, axis=1), axis=1)
                    self._put(f"min_dynamic_free:{f}", mdu)
                    self.free_intolerant[f] = self.free_intolerant.get(f, 0) + int(
                        np.sum(ok & (mdu == 0.0))
                    )

    def _put(self, name: str, v: FloatArray) -> None:
        self.parts.setdefault(name, []).append(np.asarray(v, dtype=float).copy())

    def merge(self, other: _Accumulator) -> None:
        """Append another accumulator's configurations after this one's (chunk order)."""
        if self.meta is None:
            self.meta = other.meta
        for k, v in other.parts.items():
            self.parts.setdefault(k, []).extend(v)
        for mine, theirs in (
            (self.intolerant, other.intolerant),
            (self.free_intolerant, other.free_intolerant),
        ):
            for f, c in theirs.items():
                mine[f] = mine.get(f, 0) + c
        self.count += other.count
        self.singular += other.singular

    def result(self, quantiles: Sequence[float], seed: int | None) -> SampleStatistics:
        b = self.meta
        if b is None:  # pragma: no cover - callers check N >= 1
            raise ConfigurationError("no configurations")
        values = {k: np.concatenate(v) for k, v in self.parts.items()}
        nonsing = self.count - self.singular
        frac = {f: (c / nonsing if nonsing else float("nan")) for f, c in self.intolerant.items()}
        ffrac = None
        if b.dynamic_manipulability is not None:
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
            indices={k: IndexStatistics.of(k, v, quantiles) for k, v in values.items()},
            values=values,
            bounds=dict(b.bounds),
        )


@dataclass(frozen=True)
class _Meta:
    """What a :class:`SampleStatistics` needs of the batch reports besides their values."""

    robot: str
    task: str
    joints: tuple[str, ...]
    dynamic_manipulability: object  # not None when the dynamic indices were computed
    bounds: Mapping[int, float]  # f -> bound (4.37), for f = 1..F


def _meta_of(b: BatchReport) -> _Meta:
    dyn = None if b.dynamic_manipulability is None else True
    bounds = {f: wc.bound for f, wc in b.worst_case.items()}
    return _Meta(b.robot, b.task, b.joints, dyn, bounds)


def _check_quantiles(quantiles: Iterable[float]) -> tuple[float, ...]:
    qs = tuple(float(q) for q in quantiles)
    bad = [q for q in qs if not 0.0 <= q <= 1.0]
    if bad:
        raise FtpinError(f"quantile levels must be in [0, 1]; got {bad}")
    return qs


def batch_statistics(
    batch: BatchReport, quantiles: Sequence[float] = DEFAULT_QUANTILES
) -> SampleStatistics:
    """Sample statistics of an in-memory :class:`BatchReport`."""
    acc = _Accumulator()
    acc.add(batch)
    return acc.result(_check_quantiles(quantiles), None)


def statistics_of(
    arm: Arm,
    Q: ArrayLike,
    *,
    task: str | Sequence[str] | Task | None = None,
    failures: int | None = None,
    dynamics: bool | None = None,
    rtol: float = ix.SINGULAR_RTOL,
    tol: float = ix.INTOLERANT_TOL,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
    quantiles: Sequence[float] = DEFAULT_QUANTILES,
) -> SampleStatistics:
    """Sample statistics over given configurations ``Q`` ``(N, n)``, streamed in chunks.

    Raises:
        ConfigurationError: Q is empty, of the wrong shape, or has a NaN row (named).
    """
    qs = _check_quantiles(quantiles)
    acc = _Accumulator()
    for b in iter_analyze(
        arm,
        Q,
        task=task,
        failures=failures,
        dynamics=dynamics,
        rtol=rtol,
        tol=tol,
        chunk=chunk,
        progress=progress,
    ):
        acc.add(b)
    return acc.result(qs, None)


def sample_statistics(
    arm: Arm,
    count: int,
    *,
    seed: int | None = 0,
    task: str | Sequence[str] | Task | None = None,
    failures: int | None = None,
    dynamics: bool | None = None,
    rtol: float = ix.SINGULAR_RTOL,
    tol: float = ix.INTOLERANT_TOL,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
    quantiles: Sequence[float] = DEFAULT_QUANTILES,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> SampleStatistics:
    """Sample statistics over ``count`` uniform random configurations within the limits.

    The configurations are the rows of ``arm.sample(count, seed=seed)`` (same random stream),
    drawn chunk by chunk, so memory does not grow with the configurations themselves. Chunk
    ``k`` draws its rows itself, from the generator of ``seed`` advanced past the rows before
    it (``PCG64.advance``), so the chunks can run anywhere (see :mod:`ftpin.execution`) and
    the numbers are the same, bit for bit, in this process or on any number of Dask workers.

    Args:
        arm: The arm.
        count: N >= 1.
        seed: Random seed (``None``: fresh entropy, whose seed is drawn and reported in
            :attr:`SampleStatistics.seed`, so the sample can be redrawn).
        task, failures, dynamics, rtol, tol: As :func:`ftpin.analyze`.
        chunk: Configurations per chunk.
        progress: Progress bar (``None``: on a terminal, after 1 s).
        quantiles: Quantile levels in [0, 1].
        client, workers, scheduler: Where the chunks run: a Dask client, a local cluster of
            this many worker processes, or a scheduler address (``tcp://HOST:PORT``); default
            this process (see :func:`ftpin.execution.resolve_execution`).

    Raises:
        ConfigurationError: ``count`` is not a positive integer.
        ExecutionError: Bad ``workers``/``scheduler``, an unreachable scheduler.
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count <= 0:
        raise ConfigurationError(f"number of samples must be a positive integer; got {count!r}")
    step = _check_chunk(chunk)
    qs = _check_quantiles(quantiles)
    if seed is None:  # fresh entropy, but say which: "given configurations" would be wrong
        seed = int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
    job = _SampleJob(arm, seed, task, failures, dynamics, rtol, tol)
    spans = [(s, min(step, int(count) - s)) for s in range(0, int(count), step)]
    with resolve_execution(client, workers, scheduler) as ex:
        parts = ex.map(
            _sample_chunk,
            spans,
            shared=job,
            progress=f"sample {arm.name}",
            show_progress=progress,
            weights=[c for _, c in spans],
            unit="config",
        )
    acc = _Accumulator()
    for part in parts:  # chunk order: the same concatenation wherever the chunks ran
        acc.merge(part)
    return acc.result(qs, seed)


@dataclass(frozen=True)
class _SampleJob:
    """What every chunk of :func:`sample_statistics` shares (shipped once per worker)."""

    arm: Arm
    seed: Any
    task: str | Sequence[str] | Task | None
    failures: int | None
    dynamics: bool | None
    rtol: float
    tol: float


def _sample_chunk(job: _SampleJob, span: tuple[int, int]) -> _Accumulator:
    """The summary values of rows ``start .. start + count`` of ``arm.sample(N, seed)``.

    ``arm.sample`` draws one double (one PCG64 step) per entry, row by row, so advancing the
    generator by ``start * n`` steps gives the same rows as drawing them in sequence.
    """
    start, count = span
    bits = np.random.PCG64(job.seed)  # what np.random.default_rng(seed) wraps
    bits.advance(start * job.arm.n)
    Q = job.arm.sample(count, rng=np.random.Generator(bits))
    acc = _Accumulator()
    for b in iter_analyze(
        job.arm,
        Q,
        task=job.task,
        failures=job.failures,
        dynamics=job.dynamics,
        rtol=job.rtol,
        tol=job.tol,
        chunk=count,
        progress=False,
    ):
        acc.add(b)
    return acc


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
        FtpinError: Unknown index (lists the available ones), bad ``bins``, or a path that
            is not .png/.svg.
        OutputExistsError: The file exists and ``force`` is false.
    """
    if index not in stats.values:
        raise FtpinError(
            f"no summary index {index!r} in these statistics; available: {', '.join(stats.values)}"
        )
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or not 1 <= bins <= 10000:
        raise FtpinError(f"bins must be an integer in 1..10000; got {bins!r}")
    fmt = _image_format(path)
    check_writable(path, force=force)
    from matplotlib.figure import Figure  # not pyplot: the caller's backend is left alone

    v = stats.values[index]
    v = v[np.isfinite(v)]
    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.subplots()
    ax.hist(v, bins=int(bins), color="#4c72b0")
    if index.startswith("worst_relative:"):
        b = stats.bounds.get(int(index.split(":")[1]))
        if b is not None:
            ax.axvline(b, color="k", ls="--", lw=1, label=f"bound (4.37) = {b:.3g}")
            ax.legend()
    ax.set_xlabel(index)
    ax.set_ylabel("configurations")
    ax.set_title(f"{stats.robot}, task {stats.task}, N = {stats.count}")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=120, bbox_inches="tight")
    write_bytes_atomic(path, buf.getvalue(), force=force)


def _image_format(path: str | os.PathLike[str]) -> str:
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in (".png", ".svg"):
        raise FtpinError(f"image file {os.fspath(path)!r} must end in .png or .svg")
    return ext[1:]
