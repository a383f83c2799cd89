"""``ftpin.analyze``: every fault-tolerance index of an arm at one configuration or many.

One configuration is a batch of one: its J and H are filled by the same Pinocchio calls
(:func:`~ftpin.analysis.matrices.fill_matrices`) and its indices come from the same compiled
kernel (:mod:`ftpin.kernel`) as those of a million, so ``analyze(arm, Q)[k]`` and
``analyze(arm, Q[k])`` are the same numbers. The configurations run in chunks of
:data:`~ftpin.analysis.request.DEFAULT_CHUNK` (a progress bar counts them);
:func:`iter_analyze` yields one report per chunk for unbounded N.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import replace
from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin import kernel
from ftpin.analysis.errors import SingularReferenceWarning
from ftpin.analysis.matrices import fill_matrices
from ftpin.analysis.report import FailureResult, Report, WorstCaseResult
from ftpin.analysis.request import DEFAULT_CHUNK, AnalysisRequest, BoundRequest, check_chunk
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError
from ftpin.limits import MAX_BATCH_MB, limit_error
from ftpin.progress import progress_bar
from ftpin.tasks import Task

__all__ = ["analyze", "analyze_chunk", "iter_analyze"]

FloatArray = NDArray[np.float64]
TaskLike = str | Sequence[str] | Task


def _request(request: AnalysisRequest | None, **keywords: Any) -> AnalysisRequest:
    return AnalysisRequest.given(request, **keywords)


@overload
def analyze(
    arm: Arm,
    q: None = None,
    *,
    request: AnalysisRequest | None = None,
    task: TaskLike | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float | None = None,
    tol: float | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Report[float]: ...
@overload
def analyze(
    arm: Arm,
    q: Sequence[float],
    *,
    request: AnalysisRequest | None = None,
    task: TaskLike | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float | None = None,
    tol: float | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Report[float]: ...
@overload
def analyze(
    arm: Arm,
    q: Sequence[Sequence[float]],
    *,
    request: AnalysisRequest | None = None,
    task: TaskLike | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float | None = None,
    tol: float | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Report[FloatArray]: ...
@overload
def analyze(
    arm: Arm,
    q: ArrayLike,
    *,
    request: AnalysisRequest | None = None,
    task: TaskLike | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float | None = None,
    tol: float | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Report[Any]: ...
def analyze(
    arm: Arm,
    q: ArrayLike | None = None,
    *,
    request: AnalysisRequest | None = None,
    task: TaskLike | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float | None = None,
    tol: float | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Report[Any]:
    """Analyse the fault tolerance of ``arm`` at ``q`` (one configuration or a batch).

    Computes manipulability, sigma_min, condition number and dynamic manipulability, the
    reduced and relative manipulability and the locked-joint dynamic indices (physical and
    published) of every locked set of size 1..f, the free-swinging dynamic index of every
    free set of size 1..f, the worst case per size with its bound (4.37), and the named
    scenario (``locked`` and/or ``free``), if any.

    Args:
        arm: The arm.
        q: Configuration ``(n,)`` [rad | m], or a batch ``(N, n)``; default ``arm.q_ref``.
        request: The settings as one :class:`AnalysisRequest` (or give them as keywords:
            ``task``, ``failures``, ``locked``, ``free``, ``dynamics``, ``rtol``, ``tol``, as
            its attributes).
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
        LimitError: A batch report over :data:`ftpin.limits.MAX_BATCH_MB`.
        FtpinError: Both ``request`` and keywords.
    """
    req = _request(
        request, task=task, failures=failures, locked=locked, free=free, dynamics=dynamics,
        rtol=rtol, tol=tol,
    ).bind(arm)  # fmt: skip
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
    A = _batch(arm, Q)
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
    parts = list(_chunks(arm, A, req, step, progress))
    return parts[0] if len(parts) == 1 else _concatenate(parts)


def iter_analyze(
    arm: Arm,
    Q: ArrayLike,
    *,
    request: AnalysisRequest | None = None,
    task: TaskLike | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float | None = None,
    tol: float | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Iterator[Report[FloatArray]]:
    """Analyse a batch ``Q`` ``(N, n)`` chunk by chunk, yielding one :class:`Report` per chunk.

    Memory stays O(chunk) whatever N is. Settings as :func:`analyze`; the request and the
    configurations are checked here, before the first report is asked for.
    """
    req = _request(
        request, task=task, failures=failures, locked=locked, free=free, dynamics=dynamics,
        rtol=rtol, tol=tol,
    ).bind(arm)  # fmt: skip
    return _chunks(arm, _batch(arm, arm.check_configuration(Q)), req, check_chunk(chunk), progress)


def _batch(arm: Arm, A: FloatArray) -> FloatArray:
    if A.ndim != 2:
        raise ConfigurationError(f"a batch of configurations has shape (N, {arm.n}); got {A.shape}")
    if A.shape[0] == 0:
        raise ConfigurationError(
            f"the batch of configurations is empty (N = 0); give N >= 1 rows of {arm.n} "
            "joint values"
        )
    return A


def _chunks(
    arm: Arm, A: FloatArray, req: BoundRequest, step: int, progress: bool | None
) -> Iterator[Report[FloatArray]]:
    N = A.shape[0]
    with progress_bar(N, desc=f"analyze {arm.name}", progress=progress) as bar:
        for start in range(0, N, step):
            part = A[start : start + step]
            yield analyze_chunk(arm, part, req)
            bar.update(part.shape[0])


def analyze_chunk(arm: Arm, Q: FloatArray, req: BoundRequest) -> Report[FloatArray]:
    """The report of the checked configurations ``Q`` ``(N, n)`` for a bound request: J and H
    from Pinocchio, every index from the kernel."""
    J, H = fill_matrices(arm, Q, req.task, dynamics=req.dynamics)
    res = kernel.evaluate(J, H, req.kernel_failures, rtol=req.rtol, tol=req.tol)
    names, n, m = arm.joint_names, arm.n, req.task.m
    d = res.dynamic_manipulability if req.dynamics else None
    with np.errstate(divide="ignore", invalid="ignore"):
        relative_dynamic = (
            None if d is None else np.where(d[:, None] > 0, res.dynamic / d[:, None], np.nan)
        )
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
        cols = [c for c in range(count) if len(failures[c][0]) == k]
        rho = res.relative[:, cols]
        wc = ix.WorstCase.of(rho, ix.failure_sets(n, k), ix.worst_case_bound(n, m, k))
        worst[k] = WorstCaseResult(k, wc.value, wc.joints, wc.bound, names, rho, wc.sets)
    scenario = None
    if req.has_scenario:
        scenario = result(count, req.locked, req.free)
        scenario = FailureResult(  # the joints in the order named
            tuple(names[i] for i in req.locked),
            tuple(names[i] for i in req.free),
            **{k: v for k, v in vars(scenario).items() if k not in ("locked", "free")},
        )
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
    )


def _concatenate(parts: list[Report[FloatArray]]) -> Report[FloatArray]:
    """One report of the chunks' reports, in order."""

    def cat(values: list[Any]) -> Any:
        return None if values[0] is None else np.concatenate(values)

    def fr(items: list[FailureResult[FloatArray]]) -> FailureResult[FloatArray]:
        first = items[0]
        kw = {
            k: cat([vars(x)[k] for x in items]) for k in vars(first) if k not in ("locked", "free")
        }
        return FailureResult(first.locked, first.free, **kw)

    first = parts[0]
    worst = {
        f: WorstCaseResult(
            f,
            cat([p.worst_case[f].relative_manipulability for p in parts]),
            cat([p.worst_case[f].joint_indices for p in parts]),
            wc.bound,
            wc.joint_names,
            cat([p.worst_case[f].all_values for p in parts]),
            wc.sets,
        )
        for f, wc in first.worst_case.items()
    }
    arrays = {
        k: cat([vars(p)[k] for p in parts])
        for k in (
            "q", "jacobian", "inertia", "manipulability", "min_singular_value",
            "condition_number", "dynamic_manipulability", "singular",
        )
    }  # fmt: skip
    return replace(
        first,
        **arrays,
        failures=tuple(fr([p.failures[c] for p in parts]) for c in range(len(first.failures))),
        worst_case=worst,
        scenario=None if first.scenario is None else fr([p.scenario for p in parts]),  # type: ignore[misc]
    )
