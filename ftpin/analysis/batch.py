"""Batched analysis: every fault-tolerance index of an arm at many configurations at once.

:func:`analyze_batch` (reached through ``ftpin.analyze(arm, Q)`` with ``Q`` of shape
``(N, n)``) returns a :class:`~ftpin.analysis.BatchReport`: the fields of
:class:`ftpin.analysis.Report` with a leading batch axis, e.g.
``batch.worst_case[2].relative_manipulability`` has shape ``(N,)``.

The driver: the request is checked once (:class:`~ftpin.analysis.request.AnalysisRequest`),
the configurations are cut into chunks of :data:`DEFAULT_CHUNK`, whose Jacobians and inertias
are filled from Pinocchio (:func:`~ftpin.analysis.matrices.fill_matrices`) and whose indices
come from :class:`~ftpin.analysis.batch_indices.BatchIndices` (formulas and precision there).
Memory: the math works on one chunk at a time; :func:`iter_analyze` yields one report per
chunk for unbounded N.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin.analysis.batch_indices import HARD_CONDITION, BatchIndices
from ftpin.analysis.batch_report import BatchFailureResult, BatchReport, BatchWorstCase
from ftpin.analysis.matrices import fill_matrices
from ftpin.analysis.request import DEFAULT_CHUNK, AnalysisRequest, check_chunk
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError
from ftpin.limits import MAX_BATCH_MB, limit_error
from ftpin.progress import progress_meter
from ftpin.tasks import Task

__all__ = [
    "DEFAULT_CHUNK",
    "HARD_CONDITION",
    "BatchReport",
    "analyze_batch",
    "iter_analyze",
    "iter_batch",
    "run_batch",
]

FloatArray = NDArray[np.float64]
Blocks = dict[str, np.ndarray]


def _chunk_blocks(
    arm: Arm,
    Q: FloatArray,
    req: AnalysisRequest,
    J_out: FloatArray | None = None,
    H_out: FloatArray | None = None,
) -> Blocks:
    """Every index of one chunk, as arrays with a leading chunk axis (J and H written into
    ``J_out`` and ``H_out`` where given)."""
    t, f, dynamics = req.task, req.failures, req.dynamics
    J, H = fill_matrices(arm, Q, t, dynamics=dynamics, J_out=J_out, H_out=H_out)
    bi = BatchIndices(J, H, rtol=req.rtol, tol=req.tol)
    n = arm.n
    out: Blocks = {
        "q": Q,
        "J": J,
        "w": bi.manipulability,
        "smin": bi.min_singular_value,
        "cond": bi.condition_number,
        "singular": bi.singular,
    }
    if dynamics and H is not None:
        out["H"] = H
        out["d"] = bi.dynamic_manipulability
    for k in range(1, f + 1):
        sets = ix.failure_sets(n, k)
        rho = bi.relative(sets)
        out[f"rho{k}"] = rho
        trivial = k > bi.r  # fewer joints left than task rows: every index is 0
        zero = np.broadcast_to(np.float64(0.0), (Q.shape[0], len(sets)))
        out[f"red{k}"] = zero if trivial else bi.reduced(sets)
        if dynamics:
            if trivial:
                for key in ("dl", "dp", "du"):
                    out[f"{key}{k}"] = zero
                # 0 / d: 0, or undefined (nan) where d = 0
                rel0 = np.where(bi.dynamic_manipulability > 0, 0.0, np.nan)[:, None]
                out[f"rdl{k}"] = out[f"rdu{k}"] = np.broadcast_to(rel0, zero.shape)
            else:
                dl = bi.dynamic_locked(sets)
                out[f"dl{k}"] = dl
                out[f"dp{k}"] = bi.dynamic_locked(sets, published=True)
                out[f"rdl{k}"] = bi.relative_dynamic(dl)
                du = bi.dynamic_free(sets)
                out[f"du{k}"] = du
                out[f"rdu{k}"] = bi.relative_dynamic(du)
        if trivial:  # every set is 0 (nan where singular): the first one attains it
            out[f"worst{k}"] = rho[:, 0].copy()
            out[f"wj{k}"] = np.where(bi.singular[:, None], -1, sets[0][None, :])
        else:
            arg = np.argmin(np.where(np.isnan(rho), np.inf, rho), axis=1)
            out[f"worst{k}"] = np.take_along_axis(rho, arg[:, None], axis=1)[:, 0]
            out[f"wj{k}"] = np.where(bi.singular[:, None], -1, sets[arg])
    if req.has_scenario:
        Ls, Fs = sorted(req.locked), sorted(req.free)
        if not Fs:
            rho = bi.relative([Ls])
            out["sc_rho"] = rho[:, 0]
            out["sc_red"] = bi.reduced([Ls])[:, 0]
            if dynamics:
                out["sc_dl"] = bi.dynamic_locked([Ls])[:, 0]
                out["sc_dp"] = bi.dynamic_locked([Ls], published=True)[:, 0]
                out["sc_rd"] = bi.relative_dynamic(out["sc_dl"])
        elif dynamics and not Ls:
            out["sc_du"] = bi.dynamic_free([Fs])[:, 0]
            out["sc_rd"] = bi.relative_dynamic(out["sc_du"])
        elif dynamics:
            out["sc_dm"] = bi.dynamic_mixed(Ls, Fs)
            out["sc_dmp"] = bi.dynamic_mixed(Ls, Fs, published=True)
            out["sc_rd"] = bi.relative_dynamic(out["sc_dm"])
    return out


def _build_report(arm: Arm, req: AnalysisRequest, b: Blocks) -> BatchReport:
    t, f, dynamics = req.task, req.failures, req.dynamics
    names = arm.joint_names
    n, m = arm.n, t.m
    sing = b["singular"]
    failures: list[BatchFailureResult] = []
    worst: dict[int, BatchWorstCase] = {}
    for k in range(1, f + 1):
        sets = ix.failure_sets(n, k)
        rho = b[f"rho{k}"]
        fi = (rho == 0.0) & ~sing[:, None]
        for c, S in enumerate(sets):
            failures.append(
                BatchFailureResult(
                    locked=tuple(names[int(i)] for i in S),
                    reduced_manipulability=b[f"red{k}"][:, c],
                    relative_manipulability=rho[:, c],
                    fault_intolerant=fi[:, c],
                    dynamic_locked=b[f"dl{k}"][:, c] if dynamics else None,
                    dynamic_locked_published=b[f"dp{k}"][:, c] if dynamics else None,
                    relative_dynamic=b[f"rdl{k}"][:, c] if dynamics else None,
                )
            )
        if dynamics:
            du = b[f"du{k}"]
            fu = (du == 0.0) & ~sing[:, None]
            for c, S in enumerate(sets):
                failures.append(
                    BatchFailureResult(
                        locked=(),
                        free=tuple(names[int(i)] for i in S),
                        dynamic_free=du[:, c],
                        fault_intolerant=fu[:, c],
                        relative_dynamic=b[f"rdu{k}"][:, c],
                    )
                )
        worst[k] = BatchWorstCase(
            f=k,
            relative_manipulability=b[f"worst{k}"],
            joint_indices=b[f"wj{k}"],
            bound=ix.worst_case_bound(n, m, k),
            joint_names=names,
            all_values=rho,
            sets=sets,
        )
    scenario = None
    if req.has_scenario:
        Ln = tuple(names[i] for i in req.locked)
        Fn = tuple(names[i] for i in req.free)
        if "sc_rho" in b:
            scenario = BatchFailureResult(
                locked=Ln,
                reduced_manipulability=b["sc_red"],
                relative_manipulability=b["sc_rho"],
                fault_intolerant=(b["sc_rho"] == 0.0) & ~sing,
                dynamic_locked=b.get("sc_dl"),
                dynamic_locked_published=b.get("sc_dp"),
                relative_dynamic=b.get("sc_rd"),
            )
        elif "sc_du" in b:
            scenario = BatchFailureResult(
                locked=(),
                free=Fn,
                dynamic_free=b["sc_du"],
                fault_intolerant=(b["sc_du"] == 0.0) & ~sing,
                relative_dynamic=b["sc_rd"],
            )
        elif "sc_dm" in b:
            scenario = BatchFailureResult(
                locked=Ln,
                free=Fn,
                dynamic_mixed=b["sc_dm"],
                dynamic_mixed_published=b["sc_dmp"],
                fault_intolerant=(b["sc_dm"] == 0.0) & ~sing,
                relative_dynamic=b["sc_rd"],
            )
        else:
            scenario = BatchFailureResult(locked=Ln, free=Fn)
    return BatchReport(
        robot=arm.name,
        tip=arm.tip,
        task=t.name,
        task_rows=t.rows,
        joints=names,
        q=b["q"],
        m=m,
        n=n,
        jacobian=b["J"],
        inertia=b.get("H"),
        manipulability=b["w"],
        min_singular_value=b["smin"],
        condition_number=b["cond"],
        dynamic_manipulability=b.get("d"),
        singular=sing,
        failures=tuple(failures),
        worst_case=worst,
        scenario=scenario,
        dynamics_unavailable=None if dynamics else (arm.dynamics_problem or "not requested"),
        tolerances=req.tolerances,
        joint_types=arm.joint_types,
    )


def _checked_batch(arm: Arm, Q: ArrayLike) -> FloatArray:
    A = arm.check_configuration(Q)
    if A.ndim != 2:
        raise ConfigurationError(f"a batch of configurations has shape (N, {arm.n}); got {A.shape}")
    if A.shape[0] == 0:
        raise ConfigurationError(
            "the batch of configurations is empty (N = 0); give N >= 1 "
            f"rows of {arm.n} joint values"
        )
    return A


def iter_batch(
    arm: Arm,
    Q: ArrayLike,
    request: AnalysisRequest,
    *,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Iterator[BatchReport]:
    """:func:`iter_analyze` for a request checked already (see :class:`AnalysisRequest`).

    The configurations and ``chunk`` are checked here, before the first report is asked for.
    """
    A = _checked_batch(arm, Q)
    return _iterate(arm, A, request, check_chunk(chunk), progress)


def _iterate(
    arm: Arm, A: FloatArray, request: AnalysisRequest, step: int, progress: bool | None
) -> Iterator[BatchReport]:
    N = A.shape[0]
    with progress_meter(progress, f"analyze {arm.name}", total=N, unit="config") as meter:
        for start in range(0, N, step):
            part = A[start : start + step]
            yield _build_report(arm, request, _chunk_blocks(arm, part, request))
            meter.advance(part.shape[0])


def run_batch(
    arm: Arm,
    Q: ArrayLike,
    request: AnalysisRequest,
    *,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> BatchReport:
    """:func:`analyze_batch` for a request checked already (see :class:`AnalysisRequest`)."""
    A = _checked_batch(arm, Q)
    step = check_chunk(chunk)
    N = A.shape[0]
    mb = N * request.bytes_per_configuration(arm.n) / 1e6
    if mb > MAX_BATCH_MB:
        raise limit_error(
            f"the batch report of {N:,} configurations",
            f"about {mb:,.0f}",
            "MAX_BATCH_MB",
            unit="MB",
            hint="stream it with iter_analyze, summarise it with sample_statistics or "
            "statistics_of (bounded memory), or analyse fewer configurations",
        )
    acc: Blocks | None = None
    # several chunks: J and H are filled straight into the batch's arrays, not copied there
    J_all = np.empty((N, request.task.m, arm.n)) if step < N else None
    H_all = np.empty((N, arm.n, arm.n)) if step < N and request.dynamics else None
    with progress_meter(progress, f"analyze {arm.name}", total=N, unit="config") as meter:
        for start in range(0, N, step):
            part = A[start : start + step]
            stop = start + part.shape[0]
            blocks = _chunk_blocks(
                arm,
                part,
                request,
                None if J_all is None else J_all[start:stop],
                None if H_all is None else H_all[start:stop],
            )
            if step >= N:
                acc = blocks
            else:
                if acc is None:
                    acc = _allocate(blocks, N, J_all, H_all)
                for k, v in blocks.items():
                    if k not in ("J", "H") and acc[k].flags.writeable:
                        acc[k][start:stop] = v
            meter.advance(part.shape[0])
    if acc is None:  # pragma: no cover - N >= 1 is checked
        raise ConfigurationError("empty batch")
    return _build_report(arm, request, acc)


def _allocate(blocks: Blocks, N: int, J_all: FloatArray | None, H_all: FloatArray | None) -> Blocks:
    """Arrays for N rows shaped as one chunk's blocks (constant blocks stay broadcast)."""
    acc: Blocks = {
        k: np.broadcast_to(v.flat[0], (N, *v.shape[1:]))
        if v.size and not any(v.strides)
        else np.empty((N, *v.shape[1:]), dtype=v.dtype)
        for k, v in blocks.items()
        if k not in ("J", "H")
    }
    if J_all is not None:
        acc["J"] = J_all
    if H_all is not None:
        acc["H"] = H_all
    return acc


def iter_analyze(
    arm: Arm,
    Q: ArrayLike,
    *,
    task: str | Sequence[str] | Task | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float = ix.SINGULAR_RTOL,
    tol: float = ix.INTOLERANT_TOL,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Iterator[BatchReport]:
    """Analyse a batch chunk by chunk, yielding one :class:`BatchReport` per chunk.

    Memory stays O(chunk) whatever N is (:func:`ftpin.analysis.stats.sample_statistics`
    uses it for 10^6 configurations). Arguments as :func:`analyze_batch`.
    """
    req = AnalysisRequest.of(
        arm,
        task=task,
        failures=failures,
        locked=locked,
        free=free,
        dynamics=dynamics,
        rtol=rtol,
        tol=tol,
    )
    return iter_batch(arm, Q, req, chunk=chunk, progress=progress)


def analyze_batch(
    arm: Arm,
    Q: ArrayLike,
    *,
    task: str | Sequence[str] | Task | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float = ix.SINGULAR_RTOL,
    tol: float = ix.INTOLERANT_TOL,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> BatchReport:
    """Analyse ``arm`` at every configuration of ``Q`` (what ``ftpin.analyze`` does for 2-D q).

    Args:
        arm: The arm.
        Q: Configurations ``(N, n)`` [rad | m], N >= 1.
        task, failures, locked, free, dynamics, rtol, tol: As :func:`ftpin.analyze`.
        chunk: Configurations per chunk (working memory of the math).
        progress: Progress bar: ``None`` on a terminal after 1 s, ``False`` never.

    Returns:
        A :class:`BatchReport` (all N rows are kept; for very large N iterate with
        :func:`iter_analyze` or summarise with :func:`ftpin.analysis.stats.sample_statistics`).

    Raises:
        ConfigurationError: Q not ``(N, n)``, N = 0, or a row with NaN/inf (names the row).
        FailureSetError, UnknownJointError, TaskError, DynamicsUnavailableError: As
            :func:`ftpin.analyze`.
        LimitError: The report would keep more than :data:`ftpin.limits.MAX_BATCH_MB`.
    """
    req = AnalysisRequest.of(
        arm,
        task=task,
        failures=failures,
        locked=locked,
        free=free,
        dynamics=dynamics,
        rtol=rtol,
        tol=tol,
    )
    return run_batch(arm, Q, req, chunk=chunk, progress=progress)
