"""``ftpin.analyze``: every fault-tolerance index of an arm at a configuration."""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ftpin import indices as ix
from ftpin.analysis.report import FailureResult, Report, WorstCaseResult
from ftpin.arm import Arm
from ftpin.errors import FailureSetError, FtpinWarning
from ftpin.tasks import Task

__all__ = ["analyze", "default_failures", "resolve_request"]


def default_failures(n: int, m: int) -> int:
    """Default number of simultaneous failures analysed: min(2, r), at least 1."""
    return max(1, min(2, n - m))


def _check_failures(f: int, n: int) -> int:
    if isinstance(f, bool) or not isinstance(f, (int, np.integer)):
        raise FailureSetError(f"failures must be an integer in 1..{n}; got {f!r}")
    if not 1 <= int(f) <= n:
        raise FailureSetError(f"failures must be in 1..{n} (the arm has {n} joints); got {f}")
    return int(f)


def resolve_request(
    arm: Arm,
    task: str | Sequence[str] | Task | None,
    failures: int | None,
    locked: Iterable[str | int],
    free: Iterable[str | int],
    dynamics: bool | None,
) -> tuple[Task, int, tuple[int, ...], tuple[int, ...], bool]:
    """Check an analysis request; shared by :func:`analyze` and the batched analysis.

    Returns:
        (task, f, locked columns, free columns, whether to compute dynamic indices).

    Raises:
        TaskError, FailureSetError, UnknownJointError, DynamicsUnavailableError: As
        :func:`analyze`.
    """
    t = Task.parse(arm.default_task if task is None else task)
    n = arm.n
    f = default_failures(n, t.m) if failures is None else _check_failures(failures, n)
    L = arm.joint_indices(locked)
    F = arm.joint_indices(free)
    both = sorted(set(L) & set(F))
    if both:
        raise FailureSetError(
            f"joint(s) {', '.join(arm.joint_names[i] for i in both)} cannot be both locked and free"
        )
    if len(L) + len(F) >= n and (L or F):
        raise FailureSetError(f"the scenario fails all {n} joints; at least one must work")
    if dynamics is None:
        dynamics = arm.has_dynamics
    elif dynamics:
        arm.require_dynamics()
    if F and not dynamics:
        # a free-swinging failure only has dynamic indices: asking for one asks for dynamics
        arm.require_dynamics()
        raise FailureSetError(
            "free-swinging joints have only dynamic indices; do not switch "
            "dynamics off for a scenario with free joints"
        )
    return t, f, L, F, bool(dynamics)


def analyze(
    arm: Arm,
    q: ArrayLike | None = None,
    *,
    task: str | Sequence[str] | Task | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float = ix.SINGULAR_RTOL,
    tol: float = ix.INTOLERANT_TOL,
) -> Report:
    """Analyse the fault tolerance of ``arm`` at ``q``.

    Computes manipulability, sigma_min, condition number and dynamic manipulability, the
    reduced and relative manipulability and the locked-joint dynamic indices (physical and
    published) of every locked set of size 1..f, the free-swinging dynamic index of every
    free set of size 1..f, the worst case per size with its bound (4.37), and the named
    scenario (``locked`` and/or ``free``), if any.

    Args:
        arm: The arm.
        q: Configuration ``(n,)`` [rad | m]; default ``arm.q_ref``.
        task: Task rows (``spatial``, ``position``, ``orientation``, ``planar``, ``"vx,vy"``);
            default ``arm.default_task`` (the design's task for arms ftpin emitted, the
            robot's own for built-in examples, else ``spatial``).
        failures: Largest failure-set size f; default min(2, r) (at least 1).
        locked: Joints of the named scenario that are locked.
        free: Joints of the named scenario that swing free.
        dynamics: Compute dynamic indices; default: when the arm has physical inertia.
            ``True`` on an arm without it raises :class:`DynamicsUnavailableError`.
        rtol: Rank tolerance, see :data:`ftpin.indices.SINGULAR_RTOL`.
        tol: Fault-intolerance tolerance, see :data:`ftpin.indices.INTOLERANT_TOL`.

    Returns:
        A :class:`Report`.

    Raises:
        ConfigurationError: ``q`` of the wrong shape or non-finite.
        TaskError: Unknown task row.
        FailureSetError: f out of range, or a joint both locked and free.
        UnknownJointError: ``locked``/``free`` name a joint that is not an arm joint.
    """
    if q is not None and np.ndim(q) == 2:
        from ftpin.analysis import batch  # batched analysis lives beside this module

        # the batch checks the request and the configurations itself (once)
        return batch.analyze_batch(  # type: ignore[return-value]
            arm,
            q,
            task=task,
            failures=failures,
            locked=locked,
            free=free,
            dynamics=dynamics,
            rtol=rtol,
            tol=tol,
        )
    t, f, L, F, dynamics = resolve_request(arm, task, failures, locked, free, dynamics)
    n, m = arm.n, t.m
    Q = np.array(arm.q_ref) if q is None else arm.check_configuration(q)
    J = arm.jacobian(Q, t, warn_limits=False)  # checked (and warned about) above
    H = arm.inertia(Q, warn_limits=False) if dynamics else None
    singular = bool(ix.is_singular(J, rtol))
    if singular and q is None:
        warnings.warn(
            f"the reference configuration of {arm.name!r} ({arm.reference_source}) is singular "
            f"for task {t.name}; pass another configuration",
            FtpinWarning,
            stacklevel=2,
        )
    w = float(ix.manipulability(J, rtol))
    names = arm.joint_names

    def dyn(fn, *a):  # type: ignore[no-untyped-def]
        return float(fn(J, H, *a, rtol=rtol)) if H is not None else None

    d = dyn(ix.dynamic_manipulability)

    def rel_dyn(value: float | None) -> float | None:
        if value is None or d is None or d == 0.0:
            return None if value is None or d is None else float("nan")
        return value / d

    results: list[FailureResult] = []
    worst: dict[int, WorstCaseResult] = {}
    for k in range(1, f + 1):
        wc = ix.worst_case(J, k, rtol=rtol, tol=tol)
        rho_all = wc.all_values
        for s_idx, S in enumerate(wc.sets):
            S_t = tuple(int(i) for i in S)
            rho = float(rho_all[s_idx])
            dl = dyn(ix.dynamic_locked, S_t)
            results.append(
                FailureResult(
                    locked=tuple(names[i] for i in S_t),
                    reduced_manipulability=float(ix.reduced_manipulability(J, S_t, rtol=rtol))
                    if not singular
                    else 0.0,
                    relative_manipulability=rho,
                    fault_intolerant=(rho == 0.0) if not singular else None,
                    dynamic_locked=dl,
                    dynamic_locked_published=dyn(ix.dynamic_locked_published, S_t),
                    relative_dynamic=rel_dyn(dl),
                )
            )
        if H is not None:
            for S in wc.sets:
                S_t = tuple(int(i) for i in S)
                du = dyn(ix.dynamic_free, S_t)
                results.append(
                    FailureResult(
                        locked=(),
                        free=tuple(names[i] for i in S_t),
                        dynamic_free=du,
                        fault_intolerant=(du == 0.0) if not singular else None,
                        relative_dynamic=rel_dyn(du),
                    )
                )
        attaining = (
            tuple(tuple(names[i] for i in s) for s in wc.attaining()) if not singular else ()
        )
        worst[k] = WorstCaseResult(
            f=k,
            joints=tuple(names[int(i)] for i in np.atleast_1d(wc.joints)) if not singular else (),
            relative_manipulability=float(wc.value),
            bound=wc.bound,
            attaining=attaining,
        )

    scenario = None
    if L or F:
        scenario = _scenario(J, H, L, F, names, singular, rtol, tol, rel_dyn)

    return Report(
        robot=arm.name,
        tip=arm.tip,
        task=t.name,
        task_rows=t.rows,
        joints=names,
        q=Q,
        m=m,
        n=n,
        jacobian=J,
        inertia=H,
        manipulability=w,
        min_singular_value=float(ix.min_singular_value(J, rtol)),
        condition_number=float(ix.condition_number(J, rtol)),
        dynamic_manipulability=d,
        singular=singular,
        failures=tuple(results),
        worst_case=worst,
        scenario=scenario,
        dynamics_unavailable=None if dynamics else (arm.dynamics_problem or "not requested"),
        tolerances={"singular_rtol": rtol, "intolerant_tol": tol},
    )


def _scenario(J, H, L, F, names, singular, rtol, tol, rel_dyn):  # type: ignore[no-untyped-def]
    Ln = tuple(names[i] for i in L)
    Fn = tuple(names[i] for i in F)
    if not F:
        rho = float(ix.relative_manipulability(J, L, rtol=rtol, tol=tol))
        dl = float(ix.dynamic_locked(J, H, L, rtol=rtol)) if H is not None else None
        return FailureResult(
            locked=Ln,
            reduced_manipulability=float(ix.reduced_manipulability(J, L, rtol=rtol)),
            relative_manipulability=rho,
            fault_intolerant=(rho == 0.0) if not singular else None,
            dynamic_locked=dl,
            dynamic_locked_published=float(ix.dynamic_locked_published(J, H, L, rtol=rtol))
            if H is not None
            else None,
            relative_dynamic=rel_dyn(dl),
        )
    if H is None:
        return FailureResult(locked=Ln, free=Fn)
    if not L:
        du = float(ix.dynamic_free(J, H, F, rtol=rtol))
        return FailureResult(
            locked=(),
            free=Fn,
            dynamic_free=du,
            fault_intolerant=(du == 0.0) if not singular else None,
            relative_dynamic=rel_dyn(du),
        )
    dm = float(ix.dynamic_mixed(J, H, L, F, rtol=rtol))
    return FailureResult(
        locked=Ln,
        free=Fn,
        dynamic_mixed=dm,
        dynamic_mixed_published=float(ix.dynamic_mixed_published(J, H, L, F, rtol=rtol)),
        fault_intolerant=(dm == 0.0) if not singular else None,
        relative_dynamic=rel_dyn(dm),
    )
