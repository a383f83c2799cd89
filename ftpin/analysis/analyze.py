"""``ftpin.analyze``: every fault-tolerance index of an arm at one configuration or many, and
the sample statistics over many (:func:`sample_statistics`, :func:`statistics_of`).

One configuration is a batch of one: its J and H are filled by the same Pinocchio calls
(:func:`~ftpin.analysis.matrices.fill_matrices`) and its indices come from the same compiled
kernel (:mod:`ftpin.kernel`) as those of a million, so ``analyze(arm, Q)[k]`` and
``analyze(arm, Q[k])`` are the same numbers. The configurations run in chunks of
:data:`~ftpin.analysis.request.DEFAULT_CHUNK` (a progress bar counts them);
:func:`iter_analyze` yields one report per chunk for unbounded N.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin import kernel, limits
from ftpin.analysis.errors import SingularReferenceWarning
from ftpin.analysis.matrices import fill_matrices
from ftpin.analysis.report import FailureResult, Report, WorstCaseResult
from ftpin.analysis.request import (
    DEFAULT_CHUNK,
    AnalysisRequest,
    BoundRequest,
    Settings,
    check_chunk,
)
from ftpin.analysis.sketch import DEFAULT_RELATIVE_ERROR
from ftpin.analysis.statistics import (
    DEFAULT_QUANTILES,
    SampleStatistics,
    StatisticsAccumulator,
    check_quantiles,
)
from ftpin.arm import Arm, check_seed
from ftpin.errors import ConfigurationError
from ftpin.execution import Job, resolve_execution
from ftpin.limits import MAX_BATCH_MB, limit_error
from ftpin.progress import ProgressCallback, progress_meter

__all__ = [
    "TASK_CONFIGURATIONS",
    "analyze",
    "analyze_chunk",
    "check_batch",
    "iter_analyze",
    "sample_statistics",
    "statistics_of",
]

if TYPE_CHECKING:  # pragma: no cover
    from typing_extensions import Unpack

FloatArray = NDArray[np.float64]
Progress = bool | ProgressCallback | None


@overload
def analyze(
    arm: Arm,
    q: Sequence[float] | None = None,
    *,
    request: AnalysisRequest | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: Progress = None,
    **settings: Unpack[Settings],
) -> Report[float]: ...
@overload
def analyze(
    arm: Arm,
    q: Sequence[Sequence[float]],
    *,
    request: AnalysisRequest | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: Progress = None,
    **settings: Unpack[Settings],
) -> Report[FloatArray]: ...
@overload
def analyze(
    arm: Arm,
    q: ArrayLike,
    *,
    request: AnalysisRequest | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: Progress = None,
    **settings: Unpack[Settings],
) -> Report[Any]: ...
def analyze(
    arm: Arm, q: ArrayLike | None = None, *, request: AnalysisRequest | None = None,
    chunk: int = DEFAULT_CHUNK, progress: Progress = None, **settings: Unpack[Settings],
) -> Report[Any]:  # fmt: skip
    """Analyse the fault tolerance of ``arm`` at ``q`` (one configuration or a batch).

    Computes manipulability, sigma_min, condition number and dynamic manipulability, the
    reduced and relative manipulability and the locked-joint dynamic indices (physical and
    published) of every locked set of size 1..f, the free-swinging dynamic index of every
    free set of size 1..f, the worst case per size with its bound (4.37), and the named
    scenario (``locked`` and/or ``free``), if any.

    Args:
        arm: The arm.
        q: Configuration ``(n,)`` [rad | m], or a batch ``(N, n)``; default ``arm.q_ref``.
        request: The settings as one :class:`AnalysisRequest`, or:
        settings: The same as keywords (``task``, ``failures``, ``locked``, ``free``,
            ``dynamics``, ``rtol``, ``tol``, ``weighted``: the attributes of
            :class:`AnalysisRequest`; ``weighted="effort"`` gives the dynamic indices of
            J H⁻¹ T, T = diag(τ_max), ``"velocity"`` the kinematic ones of J diag(q̇_max),
            docs/theory.md §3 *Limit-weighted indices*).
        chunk: Configurations per chunk of a batch.
        progress: Progress bar of a batch: ``None`` on a terminal after 1 s, ``False`` never.

    Returns:
        A :class:`Report` of shape ``()`` for one configuration, ``(N,)`` for a batch.

    Raises:
        ConfigurationError: ``q`` of the wrong shape, N = 0, or NaN/inf (names the row).
        TaskError: Unknown task row.
        FailureSetError: f out of range, or a joint both locked and free.
        UnknownJointError: ``locked``/``free`` name a joint that is not an arm joint.
        DynamicsUnavailableError: Dynamic indices asked for on an arm without inertia.
        ActuatorLimitError: ``weighted`` on an arm whose URDF lacks those limits or states
            them as zero or negative (names the joints).
        LimitError: A batch report over :data:`ftpin.limits.MAX_BATCH_MB`.
        FtpinError: Both ``request`` and keywords.
    """
    req = AnalysisRequest.given(request, settings).bind(arm)
    step = check_chunk(chunk)
    Q = np.array(arm.q_ref) if q is None else arm.check_configuration(q)
    if Q.ndim == 1:
        one = analyze_chunk(arm, Q[None, :], req)[0]
        if one.singular and q is None:
            warnings.warn(
                SingularReferenceWarning(arm.name, req.task.name, arm.reference_source),
                stacklevel=2,
            )
        return one
    A = check_batch(arm, Q)
    N = A.shape[0]
    mb = N * req.bytes_per_configuration() / 1e6
    if mb > MAX_BATCH_MB:
        raise limit_error(
            f"the batch report of {N:,} configurations",
            f"about {mb:,.0f}",
            "MAX_BATCH_MB",
            unit="MB",
            hint="stream it with iter_analyze, summarise it with sample_statistics or "
            "statistics_of (bounded memory), or analyse fewer configurations",
        )
    N, m, n = A.shape[0], req.task.m, arm.n
    J, H = np.empty((N, m, n)), np.empty((N, n, n)) if req.dynamics else None
    res = kernel.KernelResult.allocate(N, len(req.kernel_failures))
    for k, part in _chunks(arm, A, step, progress):  # each chunk into its rows k:e
        e = k + part.shape[0]
        into = kernel.KernelResult(res.summary[k:e], res.fail[k:e])
        _evaluate(arm, part, req, J[k:e], None if H is None else H[k:e], into)
    return _report(arm, req, A, J, H, res)


def iter_analyze(
    arm: Arm,
    Q: ArrayLike,
    *,
    request: AnalysisRequest | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: Progress = None,
    **settings: Unpack[Settings],
) -> Iterator[Report[FloatArray]]:
    """Analyse a batch ``Q`` ``(N, n)`` chunk by chunk, yielding one :class:`Report` per chunk.

    Memory stays O(chunk) whatever N is. Settings as :func:`analyze`; the request and the
    configurations are checked here, before the first report is asked for.
    """
    req = AnalysisRequest.given(request, settings).bind(arm)
    A = check_batch(arm, arm.check_configuration(Q))
    return (
        analyze_chunk(arm, part, req) for _, part in _chunks(arm, A, check_chunk(chunk), progress)
    )


def check_batch(arm: Arm, A: FloatArray) -> FloatArray:
    """A checked configuration array, checked to be a batch ``(N, n)`` with N >= 1.

    Raises:
        ConfigurationError: Not 2-D, or empty.
    """
    if A.ndim != 2:
        raise ConfigurationError(f"a batch of configurations has shape (N, {arm.n}); got {A.shape}")
    if A.shape[0] == 0:
        raise ConfigurationError(
            f"the batch of configurations is empty (N = 0); give N >= 1 rows of {arm.n} "
            "joint values"
        )
    return A


def _chunks(
    arm: Arm, A: FloatArray, step: int, progress: Progress
) -> Iterator[tuple[int, FloatArray]]:
    """(first row, rows) of every chunk of ``step`` configurations, under one progress meter."""
    with progress_meter(progress, f"analyze {arm.name}", total=A.shape[0], unit="config") as meter:
        for start in range(0, A.shape[0], step):
            part = A[start : start + step]
            yield start, part
            meter.advance(part.shape[0])


def _evaluate(
    arm: Arm,
    Q: FloatArray,
    req: BoundRequest,
    J_out: FloatArray | None = None,
    H_out: FloatArray | None = None,
    out: kernel.KernelResult | None = None,
) -> tuple[FloatArray, FloatArray | None, kernel.KernelResult]:
    """J and H of the configurations from Pinocchio, and every index from the kernel (written
    into the ``*_out`` and ``out`` arrays where given)."""
    J, H = fill_matrices(arm, Q, req.task, dynamics=req.dynamics, J_out=J_out, H_out=H_out)
    res = kernel.evaluate(
        J, H, req.kernel_failures, rtol=req.rtol, tol=req.tol, out=out, **req.scales
    )
    return J, H, res


def analyze_chunk(arm: Arm, Q: FloatArray, req: BoundRequest) -> Report[FloatArray]:
    """The report of the checked configurations ``Q`` ``(N, n)`` for a bound request."""
    return _report(arm, req, Q, *_evaluate(arm, Q, req))


def _report(
    arm: Arm,
    req: BoundRequest,
    Q: FloatArray,
    J: FloatArray,
    H: FloatArray | None,
    res: kernel.KernelResult,
) -> Report[FloatArray]:
    names, n, m = arm.joint_names, arm.n, req.task.m
    d = res.dynamic_manipulability if req.dynamics else None
    relative_dynamic = None if d is None else res.over_d(res.dynamic)
    intolerant = (res.relative == 0.0) & ~res.singular[:, None]

    def result(c: int, L: Sequence[int], F: Sequence[int]) -> FailureResult[FloatArray]:
        def col(a: FloatArray | None) -> FloatArray | None:
            return None if a is None else a[:, c]

        dyn = res.dynamic if req.dynamics else None
        pub = res.published if req.dynamics else None
        Ln, Fn = tuple(names[i] for i in L), tuple(names[i] for i in F)
        kinds: dict[str, Any] = {"relative_index": res.relative[:, c]}
        if not F:
            kinds.update(
                reduced_manipulability=res.reduced[:, c],
                relative_manipulability=res.relative[:, c],
                dynamic_locked=col(dyn),
                dynamic_locked_published=col(pub),
            )
        elif not L:
            kinds["dynamic_free"] = col(dyn)
        else:
            kinds.update(dynamic_mixed=col(dyn), dynamic_mixed_published=col(pub))
        return FailureResult(
            Ln, Fn, fault_intolerant=intolerant[:, c], relative_dynamic=col(relative_dynamic),
            **kinds,
        )  # fmt: skip

    failures = req.kernel_failures
    count = len(failures) - (1 if req.has_scenario else 0)
    worst: dict[int, WorstCaseResult[FloatArray]] = {}
    for k in range(1, req.failures + 1):
        first = next(c for c in range(count) if len(failures[c][0]) == k)  # the locked sets
        rho = res.relative[:, first : first + math.comb(n, k)]  # of size k, in a row
        wc = ix.WorstCase.of(rho, ix.failure_sets(n, k), ix.worst_case_bound(n, m, k))
        worst[k] = WorstCaseResult(k, wc.value, wc.joints, wc.bound, names, rho, wc.sets)
    scenario = result(count, req.locked, req.free) if req.has_scenario else None  # as named
    return Report(
        robot=arm.name,
        tip=arm.tip,
        task=req.task.name,
        task_rows=req.task.rows,
        joints=names,
        q=Q,
        m=m,
        n=n,
        jacobian=J,
        inertia=H,
        manipulability=res.manipulability,
        min_singular_value=res.min_singular_value,
        condition_number=res.condition_number,
        dynamic_manipulability=d,
        singular=res.singular,
        failures=tuple(result(c, *failures[c]) for c in range(count)),
        worst_case=worst,
        scenario=scenario,
        dynamics_unavailable=None if req.dynamics else (arm.dynamics_problem or "not requested"),
        tolerances=req.tolerances,
        joint_types=arm.joint_types,
        weighted=req.weighted,
        limits=req.limits,
    )


# --------------------------------------------------------------------------- over samples
def _check_memory(count: int, req: BoundRequest, *, hint: str | None) -> bool:
    """Whether the summary values kept for ``count`` configurations fit
    :data:`MAX_STATISTICS_MB`; with a ``hint``, they are refused if not."""
    per = 3 + req.failures + ((1 + 2 * req.failures) if req.dynamics else 0)  # per config
    mb = count * per * 8 / 1e6
    if mb > limits.MAX_STATISTICS_MB and hint:
        raise limit_error(
            f"the statistics of {count:,} configurations ({per} summary values each)",
            f"about {mb:,.0f}",
            "MAX_STATISTICS_MB",
            unit="MB",
            hint=hint,
        )
    return mb <= limits.MAX_STATISTICS_MB


def _relative_error(count: int, req: BoundRequest, exact: bool | None) -> float | None:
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
        exact = _check_memory(count, req, hint=None)
    return None if exact else DEFAULT_RELATIVE_ERROR


def statistics_of(
    arm: Arm,
    Q: ArrayLike,
    *,
    request: AnalysisRequest | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: Progress = None,
    quantiles: Sequence[float] = DEFAULT_QUANTILES,
    **settings: Unpack[Settings],
) -> SampleStatistics:
    """Sample statistics over given configurations ``Q`` ``(N, n)``, analysed in chunks.

    Settings as :func:`ftpin.analyze` (``request=`` or keywords).

    Raises:
        ConfigurationError: Q is empty, of the wrong shape, or has a NaN row (named).
    """
    qs = check_quantiles(quantiles)
    req = AnalysisRequest.given(request, settings).bind(arm)
    rows = int(np.shape(Q)[0]) if np.ndim(Q) == 2 else 1
    _check_memory(rows, req, hint="the quantiles are exact, so every value is kept: use fewer")
    A = check_batch(arm, arm.check_configuration(Q))
    step = check_chunk(chunk)
    acc = StatisticsAccumulator(capacity=A.shape[0])
    for _, part in _chunks(arm, A, step, progress):
        acc.add(analyze_chunk(arm, part, req))
    return acc.result(qs, None)


def sample_statistics(
    arm: Arm,
    count: int,
    *,
    seed: int | None = 0,
    request: AnalysisRequest | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: Progress = None,
    quantiles: Sequence[float] = DEFAULT_QUANTILES,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    exact_quantiles: bool | None = None,
    **settings: Unpack[Settings],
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
        request, settings: As :func:`ftpin.analyze`.
        chunk: Configurations per chunk.
        progress: Progress bar (``None``: on a terminal, after 1 s).
        quantiles: Quantile levels in [0, 1].
        client, workers, scheduler: Where the chunks run: a Dask client, a local cluster of
            this many worker processes, or a scheduler address (``tcp://HOST:PORT``); default
            this process (see :func:`ftpin.execution.resolve_execution`).
        exact_quantiles: ``None`` (default): exact quantiles while every value fits
            :data:`ftpin.limits.MAX_STATISTICS_MB` (one float64 per configuration and summary
            index; float32 from :data:`~ftpin.analysis.statistics.FLOAT32_FROM`
            configurations), quantile sketches above; ``True``: exact (refused above that bound);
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
    req = AnalysisRequest.given(request, settings).bind(arm)
    alpha = _relative_error(int(count), req, exact_quantiles)
    if seed is None:  # fresh entropy, but say which: "given configurations" would be wrong
        seed = int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
    job = _SampleJob(arm, check_seed(seed), req, alpha, step)
    acc = StatisticsAccumulator(alpha, capacity=int(count))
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
0.4 s of work for the Panda at f = 2, against a scheduler cost of a few ms per task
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
    request: BoundRequest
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
    acc = StatisticsAccumulator(job.relative_error, capacity=count)
    for s in range(0, count, job.chunk):
        acc.add(analyze_chunk(job.arm, Q[s : s + job.chunk], job.request))
    return acc
