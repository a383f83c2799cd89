"""``ftpin.analyze``: every fault-tolerance index of an arm at a configuration."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin.analysis.batch import run_batch
from ftpin.analysis.report import FailureResult, Report, WorstCaseResult
from ftpin.analysis.request import AnalysisRequest
from ftpin.arm import Arm
from ftpin.errors import FtpinWarning
from ftpin.tasks import Task

__all__ = ["SingularReferenceWarning", "analyze"]

FloatArray = NDArray[np.float64]


class SingularReferenceWarning(FtpinWarning):
    """The arm's reference configuration (used because no configuration was given) is
    singular for the task: the relative indices there are undefined.

    Attributes:
        robot: The arm's name.
        task: The task's name.
        reference_source: Where the reference configuration came from.
    """

    def __init__(self, robot: str, task: str, reference_source: str) -> None:
        self.robot = robot
        self.task = task
        self.reference_source = reference_source
        super().__init__(
            f"the reference configuration of {robot!r} ({reference_source}) is singular "
            f"for task {task}; pass another configuration"
        )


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
    if q is not None and np.ndim(q) == 2:
        return run_batch(arm, q, req)  # type: ignore[return-value]
    t, f, L, F = req.task, req.failures, req.locked, req.free
    rtol, tol, dynamics = req.rtol, req.tol, req.dynamics
    n, m = arm.n, t.m
    Q = np.array(arm.q_ref) if q is None else arm.check_configuration(q)
    J = arm.jacobian(Q, t, warn_limits=False)  # checked (and warned about) above
    H = arm.inertia(Q, warn_limits=False) if dynamics else None
    singular = bool(ix.is_singular(J, rtol))
    if singular and q is None:
        warnings.warn(
            SingularReferenceWarning(arm.name, t.name, arm.reference_source), stacklevel=2
        )
    at = _Point(J, H, arm.joint_names, singular, req)
    results: list[FailureResult] = []
    worst: dict[int, WorstCaseResult] = {}
    for k in range(1, f + 1):
        wc = ix.worst_case(J, k, rtol=rtol, tol=tol)
        sets = [tuple(int(i) for i in S) for S in wc.sets]
        results += [at.locked(S, float(rho)) for S, rho in zip(sets, wc.all_values, strict=True)]
        if H is not None:
            results += [at.free(S) for S in sets]
        worst[k] = at.worst(wc)
    return Report(
        robot=arm.name,
        tip=arm.tip,
        task=t.name,
        task_rows=t.rows,
        joints=arm.joint_names,
        q=Q,
        m=m,
        n=n,
        jacobian=J,
        inertia=H,
        manipulability=float(ix.manipulability(J, rtol)),
        min_singular_value=float(ix.min_singular_value(J, rtol)),
        condition_number=float(ix.condition_number(J, rtol)),
        dynamic_manipulability=at.d,
        singular=singular,
        failures=tuple(results),
        worst_case=worst,
        scenario=at.scenario(L, F) if req.has_scenario else None,
        dynamics_unavailable=None if dynamics else (arm.dynamics_problem or "not requested"),
        tolerances=req.tolerances,
        joint_types=arm.joint_types,
    )


class _Point:
    """The indices of one configuration: J, H and the request, one failure set at a time."""

    def __init__(
        self,
        J: FloatArray,
        H: FloatArray | None,
        names: tuple[str, ...],
        singular: bool,
        req: AnalysisRequest,
    ) -> None:
        self.J, self.H, self.names, self.singular = J, H, names, singular
        self.rtol, self.tol = req.rtol, req.tol
        self.d = self.dyn(ix.dynamic_manipulability)

    def dyn(self, fn: Callable[..., object], *a: object) -> float | None:
        """A dynamic index ``fn(J, H, *a)``, or ``None`` without H."""
        if self.H is None:
            return None
        return float(fn(self.J, self.H, *a, rtol=self.rtol))  # type: ignore[arg-type]

    def rel_dyn(self, value: float | None) -> float | None:
        """value / d (``nan`` where d = 0, ``None`` without dynamics)."""
        if value is None or self.d is None:
            return None
        return float("nan") if self.d == 0.0 else value / self.d

    def _intolerant(self, value: float | None) -> bool | None:
        return None if self.singular else value == 0.0

    def _names(self, S: Sequence[int]) -> tuple[str, ...]:
        return tuple(self.names[i] for i in S)

    def locked(self, S: tuple[int, ...], rho: float) -> FailureResult:
        """The result of locking the joints ``S`` (rho_S given)."""
        dl = self.dyn(ix.dynamic_locked, S)
        red = 0.0 if self.singular else float(ix.reduced_manipulability(self.J, S, rtol=self.rtol))
        return FailureResult(
            locked=self._names(S),
            reduced_manipulability=red,
            relative_manipulability=rho,
            fault_intolerant=self._intolerant(rho),
            dynamic_locked=dl,
            dynamic_locked_published=self.dyn(ix.dynamic_locked_published, S),
            relative_dynamic=self.rel_dyn(dl),
        )

    def free(self, S: tuple[int, ...]) -> FailureResult:
        """The result of the joints ``S`` swinging free (needs H)."""
        du = self.dyn(ix.dynamic_free, S)
        return FailureResult(
            locked=(),
            free=self._names(S),
            dynamic_free=du,
            fault_intolerant=self._intolerant(du),
            relative_dynamic=self.rel_dyn(du),
        )

    def worst(self, wc: ix.WorstCase) -> WorstCaseResult:
        """The worst case of one failure-set size."""
        sing = self.singular
        return WorstCaseResult(
            f=wc.f,
            joints=() if sing else self._names([int(i) for i in np.atleast_1d(wc.joints)]),
            relative_manipulability=float(wc.value),
            bound=wc.bound,
            attaining=() if sing else tuple(self._names(s) for s in wc.attaining()),
        )

    def scenario(self, L: tuple[int, ...], F: tuple[int, ...]) -> FailureResult:
        """The named scenario: ``L`` locked, ``F`` free-swinging."""
        J, H, rtol = self.J, self.H, self.rtol
        if not F:
            rho = float(ix.relative_manipulability(J, L, rtol=rtol, tol=self.tol))
            dl = self.dyn(ix.dynamic_locked, L)
            return FailureResult(
                locked=self._names(L),
                reduced_manipulability=float(ix.reduced_manipulability(J, L, rtol=rtol)),
                relative_manipulability=rho,
                fault_intolerant=self._intolerant(rho),
                dynamic_locked=dl,
                dynamic_locked_published=self.dyn(ix.dynamic_locked_published, L),
                relative_dynamic=self.rel_dyn(dl),
            )
        if H is None:
            return FailureResult(locked=self._names(L), free=self._names(F))
        if not L:
            return self.free(F)
        dm = self.dyn(ix.dynamic_mixed, L, F)
        return FailureResult(
            locked=self._names(L),
            free=self._names(F),
            dynamic_mixed=dm,
            dynamic_mixed_published=self.dyn(ix.dynamic_mixed_published, L, F),
            fault_intolerant=self._intolerant(dm),
            relative_dynamic=self.rel_dyn(dm),
        )
