"""Sample statistics over many configurations: given ones, or random within the limits.

The configurations are streamed in chunks through :func:`ftpin.analysis.batch.iter_batch`,
so the working memory is O(chunk); the statistics themselves (:class:`SampleStatistics`,
its summary indices, histograms) are defined in :mod:`ftpin.analysis.statistics`, whose
public names this module also offers. The chunks of :func:`sample_statistics` run as one
:class:`ftpin.execution.Job`, in this process or on Dask workers; each returns a small
:class:`~ftpin.analysis.statistics.StatisticsAccumulator`, merged in chunk order as it
arrives (a bounded number of chunk results exist at a time).

Quantiles are exact (every value kept) while the kept values fit
:data:`ftpin.limits.MAX_STATISTICS_MB`; above that, :func:`sample_statistics` reduces each
chunk on its worker to quantile sketches (:mod:`ftpin.analysis.sketch`, relative error
:data:`~ftpin.analysis.sketch.DEFAULT_RELATIVE_ERROR`): every reported quantile is then within
that relative error of the value whose rank is the requested one, and the memory does not
grow with N. The result says which (:attr:`SampleStatistics.relative_error`, the JSON key
``"quantiles"``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ftpin import indices as ix
from ftpin import limits
from ftpin.analysis.batch import iter_batch
from ftpin.analysis.request import DEFAULT_CHUNK, AnalysisRequest, check_chunk
from ftpin.analysis.sketch import DEFAULT_RELATIVE_ERROR, QuantileSketch
from ftpin.analysis.statistics import (
    DEFAULT_QUANTILES,
    IndexStatistics,
    SampleStatistics,
    StatisticsAccumulator,
    batch_statistics,
    check_quantiles,
    image_format,
    plot_histogram,
)
from ftpin.arm import Arm, check_seed
from ftpin.errors import ConfigurationError
from ftpin.execution import Job, resolve_execution
from ftpin.limits import limit_error
from ftpin.progress import progress_meter
from ftpin.tasks import Task

__all__ = [
    "DEFAULT_QUANTILES",
    "TASK_CONFIGURATIONS",
    "IndexStatistics",
    "QuantileSketch",
    "SampleStatistics",
    "batch_statistics",
    "image_format",
    "plot_histogram",
    "sample_statistics",
    "statistics_of",
]


def _values_mb(count: int, req: AnalysisRequest) -> tuple[int, float]:
    """Summary values per configuration, and the MB that keeping them all for ``count``
    configurations takes."""
    f = req.failures
    per = 3 + f + ((1 + 2 * f) if req.dynamics else 0)  # summary indices per configuration
    return per, count * per * 8 / 1e6


def _check_memory(count: int, req: AnalysisRequest, *, hint: str) -> None:
    """The summary values kept for ``count`` configurations fit :data:`MAX_STATISTICS_MB`."""
    per, mb = _values_mb(count, req)
    if mb > limits.MAX_STATISTICS_MB:
        raise limit_error(
            f"the statistics of {count:,} configurations ({per} summary values each)",
            f"about {mb:,.0f}",
            "MAX_STATISTICS_MB",
            unit="MB",
            hint=hint,
        )


def _relative_error(count: int, req: AnalysisRequest, exact: bool | None) -> float | None:
    """``None`` (exact quantiles) or the sketches' relative error, for ``exact_quantiles``."""
    if exact is not None and not isinstance(exact, bool):
        raise ConfigurationError(f"exact_quantiles must be True, False or None; got {exact!r}")
    if exact:
        _check_memory(
            count,
            req,
            hint="exact quantiles keep every value: use fewer samples, or leave "
            "exact_quantiles unset for quantile sketches",
        )
    if count > limits.MAX_CONFIGURATIONS:
        raise limit_error(
            "the number of samples",
            count,
            "MAX_CONFIGURATIONS",
            unit="configurations",
            hint="run several smaller runs with different seeds",
        )
    if exact is None:
        exact = _values_mb(count, req)[1] <= limits.MAX_STATISTICS_MB
    return None if exact else DEFAULT_RELATIVE_ERROR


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
    qs = check_quantiles(quantiles)
    req = AnalysisRequest.of(
        arm, task=task, failures=failures, dynamics=dynamics, rtol=rtol, tol=tol
    )
    rows = int(np.shape(Q)[0]) if np.ndim(Q) == 2 else 1
    _check_memory(rows, req, hint="the quantiles are exact, so every value is kept: use fewer")
    acc = StatisticsAccumulator()
    for b in iter_batch(arm, Q, req, chunk=chunk, progress=progress):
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
    exact_quantiles: bool | None = None,
) -> SampleStatistics:
    """Sample statistics over ``count`` uniform random configurations within the limits.

    The configurations are the rows of ``arm.sample(count, seed=seed)`` (same random stream),
    drawn chunk by chunk, so memory does not grow with the configurations themselves. Chunk
    ``k`` draws its rows itself, from the generator of ``seed`` advanced past the rows before
    it (``PCG64.advance``), so the chunks can run anywhere (see :mod:`ftpin.execution`) and
    the numbers are the same, bit for bit, in this process or on any number of Dask workers.

    In this process every chunk is one task. On Dask, up to :data:`TASK_CONFIGURATIONS`
    consecutive chunks form one task (fewer when that leaves under four tasks per worker),
    so the scheduler's cost per task is paid less often; each chunk is still analysed and
    reduced on its own, so the grouping changes no number.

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
        exact_quantiles: ``None`` (default): exact quantiles while every value fits
            :data:`ftpin.limits.MAX_STATISTICS_MB` (one float64 per configuration and summary
            index), quantile sketches above; ``True``: exact (refused above that bound);
            ``False``: sketches. A sketch's quantile is within relative
            :data:`~ftpin.analysis.sketch.DEFAULT_RELATIVE_ERROR` (0.001) of the value of
            rank ``floor(q (N - 1))``; min, max, counts and fractions stay exact, and mean
            and std come from per-chunk moments merged in chunk order (equal to the exact
            ones to rounding; they depend on ``chunk``, the quantiles do not). Either way the
            numbers do not depend on where the chunks run.

    Raises:
        ConfigurationError: ``count`` is not a positive integer, or ``seed`` not a
            non-negative integer.
        LimitError: ``count`` over :data:`ftpin.limits.MAX_CONFIGURATIONS`, exact quantiles
            asked for over :data:`ftpin.limits.MAX_STATISTICS_MB`, or ``workers`` over the
            machine's bound.
        ExecutionError: Bad ``workers``/``scheduler``, an unreachable scheduler.
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count <= 0:
        raise ConfigurationError(f"number of samples must be a positive integer; got {count!r}")
    step = check_chunk(chunk)
    qs = check_quantiles(quantiles)
    req = AnalysisRequest.of(
        arm, task=task, failures=failures, dynamics=dynamics, rtol=rtol, tol=tol
    )
    alpha = _relative_error(int(count), req, exact_quantiles)
    if seed is None:  # fresh entropy, but say which: "given configurations" would be wrong
        seed = int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
    job = _SampleJob(arm, check_seed(seed), req, alpha, step)
    acc = StatisticsAccumulator(alpha)
    with resolve_execution(client, workers, scheduler) as ex:
        per_task = step * _chunks_per_task(int(count), step, ex.client is not None, ex.n_workers)
        spans = [(s, min(per_task, int(count) - s)) for s in range(0, int(count), per_task)]
        with progress_meter(progress, f"sample {arm.name}", unit="config") as meter:
            # merged in chunk order: the same reduction wherever the chunks ran
            chunks = Job(_sample_chunk, [spans], job, acc.merge, weight=lambda span: span[1])
            ex.run(chunks, progress=meter)
    return acc.result(qs, seed)


TASK_CONFIGURATIONS: int = 65_536
"""Configurations per Dask task of :func:`sample_statistics` at most (whole chunks): about
0.6 s of work for the Panda at f = 2, against a scheduler cost of a few ms per task
(docs/scaling.md) [configurations]."""


def _chunks_per_task(count: int, chunk: int, dask: bool, workers: int) -> int:
    """Chunks per task: 1 in-process; on Dask up to TASK_CONFIGURATIONS, but at least four
    tasks per worker when there are enough chunks."""
    if not dask:
        return 1
    chunks = -(-count // chunk)
    return max(1, min(TASK_CONFIGURATIONS // chunk, -(-chunks // (4 * max(workers, 1)))))


@dataclass(frozen=True)
class _SampleJob:
    """What every chunk of :func:`sample_statistics` shares (shipped once per worker)."""

    arm: Arm
    seed: int
    request: AnalysisRequest
    relative_error: float | None = None  # None: keep the values (exact quantiles)
    chunk: int = DEFAULT_CHUNK  # configurations analysed and reduced at a time


def _sample_chunk(job: _SampleJob, span: tuple[int, int]) -> StatisticsAccumulator:
    """The summary values of rows ``start .. start + count`` of ``arm.sample(N, seed)``, in
    chunks of ``job.chunk`` rows (``start`` is a multiple of it).

    ``arm.sample`` draws one double (one PCG64 step) per entry, row by row, so advancing the
    generator by ``start * n`` steps gives the same rows as drawing them in sequence.
    """
    start, count = span
    bits = np.random.PCG64(job.seed)  # what np.random.default_rng(seed) wraps
    bits.advance(start * job.arm.n)
    Q = job.arm.sample(count, rng=np.random.Generator(bits))
    acc = StatisticsAccumulator(job.relative_error)
    for b in iter_batch(job.arm, Q, job.request, chunk=job.chunk, progress=False):
        acc.add(b)
    return acc
