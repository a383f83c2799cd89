"""Optimal artificial joint limits: the A ⊆ Φ that maximise the FTW's area or volume.

docs/theory.md §7.6. Each joint's artificial range is parametrised by its centre and
width inside the physical range (a base joint on the full circle about the task's normal only
rotates every set, so its centre is fixed at 0). The FTW measure is piecewise constant on a
grid and its gradient jumps where the FTW's boundary changes (Bader & Maciejewski 2020), so
the search is derivative-free: random multi-start at a coarse resolution, then a Nelder-Mead
polish of the best starts at the requested resolution. A grid flatters the winner of a search
(the search picks limits whose cells happen to count high), so every polished candidate is
evaluated again, finer, and the best by that evaluation wins; its area or volume is reported
with an error bound. For a planar 3R (the exact method) every evaluation is the polar
quadrature :meth:`~ftpin.workspace.Planar3R.ftw_area`, smooth in the limits, and the final one
has steps four times finer than the polish's (its change from the polish's value is the error
stated); otherwise the candidates are evaluated on a grid of half the resolution, whose
boundary band bounds the error. The
starts, the polishes and the final evaluations are tasks of :mod:`ftpin.execution` (in this
process or on Dask workers), with one random stream per start, so the result does not depend
on where they run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.errors import FtpinError
from ftpin.execution import best_starts, resolve_execution, spawn_seeds
from ftpin.limits import MAX_TASKS, limit_error
from ftpin.progress import ProgressCallback, progress_meter
from ftpin.tasks import Task
from ftpin.workspace.errors import PlanarArmError
from ftpin.workspace.ftw import (
    check_failures,
    default_task,
    failure_tolerant_workspace,
    percent,
    workspace_tables,
)
from ftpin.workspace.grid import check_resolution, position_axes
from ftpin.workspace.joint_limits import JointLimits, physical_limits
from ftpin.workspace.planar import Planar3R
from ftpin.workspace.tables import FailureTables

__all__ = [
    "POLISH",
    "SAMPLED_EVALUATIONS",
    "SAMPLED_POLISH",
    "START_TIE_RTOL",
    "OptimalLimits",
    "limits_from_parameters",
    "optimal_limits",
    "polish_budget",
    "quadrature",
]

FloatArray = NDArray[np.float64]

_MIN_WIDTH = 1e-3  # narrowest artificial range the search considers [rad | m]


def quadrature(reach: float, h: float) -> tuple[int, int, int]:
    """Steps (radii, azimuths, elbow angles) of :meth:`Planar3R.ftw_area` worth a grid of
    cell edge ``h`` [m] over a reach of ``reach`` [m]: rings and arcs of about h/2 (the
    azimuths a multiple of 64). The search evaluates its starts at the coarse resolution,
    its polish at the resolution and the winners at a quarter of it, and states as the error
    of the winner's area its change from the polish's quadrature. At 4 cm on three limit
    sets of the equal-link 3R that is 6e-4, 1.1e-3 and 2.3e-3 m^2, while the final areas
    differ from an independent evaluation on 2.5 mm pixels by 6e-5, 5e-5 and 9.7e-4 m^2
    (docs/theory.md §7.6)."""
    radii = max(8, math.ceil(2 * reach / h))
    return radii, 64 * max(1, math.ceil(4 * math.pi * reach / h / 64)), 256


START_TIE_RTOL: float = 1e-9
"""Relative tolerance within which two starts' FTW measures tie [1]: the first start, in
start order, within it of the best wins (:func:`ftpin.execution.best_starts`), so rounding
in another process never changes the winner."""


@dataclass(frozen=True)
class OptimalLimits:
    """Result of :func:`optimal_limits`.

    Attributes:
        limits: The best artificial limits found.
        measure: FTW area [m^2] or volume [m^3] with them, evaluated again after the search
            (see :attr:`evaluation`).
        error: Bound on the error of :attr:`measure` [m^2 | m^3] (see :attr:`evaluation`).
        evaluation: How :attr:`measure` and :attr:`error` were computed.
        search_measure: The FTW measure the search saw for these limits (at
            :attr:`resolution`; a grid flatters the winner of a search).
        w_measure: W's measure with them, at :attr:`resolution`.
        resolution: Cell edge of the polish [m].
        method: Workspace method used.
        starts: Random starts evaluated.
        start_measures: FTW measure of every random start (coarse resolution): what random
            limits give.
        full_circle_measure: FTW measure with A = Φ at :attr:`resolution`.
        evaluations: Workspace evaluations in total.
        seconds: Wall time [s].
    """

    limits: JointLimits
    measure: float
    error: float
    evaluation: str
    search_measure: float
    w_measure: float
    resolution: float
    method: str
    starts: int
    start_measures: tuple[float, ...]
    full_circle_measure: float
    evaluations: int
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """JSON description (rad, m^2 or m^3, s)."""
        return {
            "artificial_limits": self.limits.to_dict(),
            "ftw": self.measure,
            "ftw_error": self.error,
            "ftw_evaluation": self.evaluation,
            "ftw_in_search": self.search_measure,
            "w": self.w_measure,
            "share_of_w": self.measure / self.w_measure if self.w_measure > 0 else 0.0,
            "resolution": self.resolution,
            "method": self.method,
            "starts": self.starts,
            "random_starts_best": max(self.start_measures, default=0.0),
            "random_starts_median": float(np.median(self.start_measures))
            if self.start_measures
            else 0.0,
            "full_circle_ftw": self.full_circle_measure,
            "evaluations": self.evaluations,
            "seconds": self.seconds,
        }

    def summary(self, unit: str = "") -> str:
        """Two lines for the terminal: the limits, the FTW with its error bound."""
        share = self.measure / self.w_measure if self.w_measure > 0 else 0.0
        best = max(self.start_measures, default=0.0)
        return (
            f"optimal artificial limits {self.limits.describe()}\n"
            f"FTW {self.measure:.4g} ± {self.error:.2g} {unit} ({percent(share)} of W; "
            f"{self.evaluation}); the search saw {self.search_measure:.4g} at "
            f"{self.resolution:g} m; best random start {best:.4g}, full-circle limits "
            f"{self.full_circle_measure:.4g}"
        )


def _free_centres(arm: Arm, phys: JointLimits, task: Task) -> list[bool]:
    """Joints whose centre is a free parameter (not a full-circle base joint)."""
    out = [True] * arm.n
    if phys.full_circle[0] and arm.joint_types[0] != "prismatic":
        out[0] = False
    return out


def limits_from_parameters(phys: JointLimits, x: FloatArray, free: list[bool]) -> JointLimits:
    """Limits from parameters: per joint (width share in (0, 1], centre share in [0, 1]).

    The width is share * span(Φ_k); the centre slides the range within Φ_k (joints with a
    fixed centre get the range centred on 0, clipped to Φ_k).
    """
    lo, hi = [], []
    i = 0
    for k in range(len(phys.lower)):
        span = phys.upper[k] - phys.lower[k]
        width = float(np.clip(x[i], _MIN_WIDTH / span, 1.0)) * span
        i += 1
        if free[k]:
            c = float(np.clip(x[i], 0.0, 1.0))
            i += 1
            a = phys.lower[k] + c * (span - width)
        else:
            a = max(phys.lower[k], -width / 2)
        lo.append(a)
        hi.append(min(a + width, phys.upper[k]))
    return JointLimits(phys.joint_names, tuple(lo), tuple(hi), phys.angular)


@dataclass(frozen=True)
class _Search:
    """What every start and polish task needs (shipped once per worker).

    ``report`` is set only in this process (a callback does not travel to a worker).
    """

    arm: Arm
    phys: JointLimits
    free: tuple[bool, ...]
    task: Task
    failures: int
    method: str
    seed: int
    coarse: float
    resolution: float
    planar: Planar3R | None = None
    report: Callable[[float], None] | None = None
    tables: dict[float, FailureTables] | None = None
    rounds: tuple[tuple[str, float, float, float], ...] = ()


def _measure(s: _Search, x: FloatArray, stage: str) -> float:
    """FTW measure of the limits of parameters ``x`` at a ``stage`` of the search (``start``:
    the coarse resolution, ``polish``: the resolution), in this process."""
    lim = limits_from_parameters(s.phys, x, list(s.free))
    h = s.coarse if stage == "start" else s.resolution
    if s.planar is not None:
        return s.planar.ftw_area(lim, *quadrature(sum(s.planar.lengths), h))
    tables = s.tables.get(h) if s.tables else None
    return _grid(s, lim, h, w_area=False, tables=tables).ftw_measure


def _grid(
    s: _Search, lim: JointLimits | None, h: float, *, w_area: bool, tables: Any = None
) -> Any:
    """The FTW of ``lim`` (None: A = Φ) on a grid of cell edge ``h``, in this process (with
    the failure ``tables`` of every A, :func:`ftpin.workspace.sampled.failure_tables`)."""
    return failure_tolerant_workspace(
        s.arm,
        lim,
        task=s.task,
        failures=s.failures,
        resolution=h,
        method=s.method,
        seed=s.seed,
        progress=False,
        w_area=w_area,
        tables=tables,
    )


def _start_task(s: _Search, x: FloatArray) -> float:
    """One random start: the FTW measure of its limits at the coarse resolution."""
    value = _measure(s, x, "start")
    if s.report is not None:
        s.report(value)
    return value


POLISH = (("start", 0.08, 1e-3, 1e-4), ("polish", 0.02, 1e-5, 1e-5), ("polish", 0.005, 1e-5, 1e-5))
"""The polish of a start: Nelder-Mead (adaptive) rounds of (stage of the measure, simplex
step, xatol, fatol), each from the best point of the one before, at most 40 evaluations per
parameter each: coarse first, then restarts with smaller simplices at the resolution
(one Nelder-Mead run stalls: on the equal-link 3R a restart gains 0.2 %)."""

SAMPLED_POLISH = (("start", 0.08, 1e-3, 1e-3), ("polish", 0.02, 1e-3, 1e-3))
"""The polish of an arm of the sampled method (coarse to fine, at most
:data:`SAMPLED_EVALUATIONS` evaluations per parameter each): its measure is a count of
cells, flat below a cell's change, so the fine restarts of :data:`POLISH` gain nothing."""

SAMPLED_EVALUATIONS = 4
"""Evaluations per parameter of each round of :data:`SAMPLED_POLISH` (the exact planar
method's rounds make 40)."""


def _polish_task(s: _Search, x0: FloatArray) -> tuple[float, FloatArray, tuple[float, ...]]:
    """Nelder-Mead rounds (:data:`POLISH`) from ``x0``: (best FTW at the resolution, its
    parameters, the FTW of every evaluation in order)."""
    from scipy.optimize import minimize  # scipy loads slowly (0.5 s); only the search needs it

    trace: list[float] = []
    x, best = np.asarray(x0, dtype=float), -math.inf
    for stage, step, xatol, fatol in s.rounds:

        def objective(v: FloatArray, stage: str = stage) -> float:
            value = _measure(s, np.clip(v, 0.0, 1.0), stage)
            trace.append(value)
            if s.report is not None:
                s.report(value)
            return -value

        res = minimize(
            objective,
            x,
            method="Nelder-Mead",
            options={
                "maxfev": polish_budget(x.size, sampled=s.planar is None) // len(s.rounds),
                "xatol": xatol,
                "fatol": fatol,
                "adaptive": True,
                "initial_simplex": _simplex(x, step),
            },
        )
        x = np.clip(res.x, 0.0, 1.0)
        best = -float(res.fun)
    return best, x, tuple(trace)


def _final_task(s: _Search, x: FloatArray | None) -> tuple[float, float, str, float, str]:
    """A candidate evaluated again, finer than the search: (FTW, its error bound, how, W at
    the resolution, method); ``None``: A = Φ at the resolution (error 0 by convention)."""
    if x is None:
        r = _grid(s, None, s.resolution, w_area=False)
        return r.ftw_measure, 0.0, "", r.w_measure, r.method
    lim = limits_from_parameters(s.phys, x, list(s.free))
    r = _grid(s, lim, s.resolution, w_area=True)
    if s.planar is not None:
        reach = sum(s.planar.lengths)
        radii, azimuths, scan = quadrature(reach, s.resolution / 4)
        fine = s.planar.ftw_area(lim, radii, azimuths, scan)
        coarse = s.planar.ftw_area(lim, *quadrature(reach, s.resolution))
        how = f"polar quadrature of {radii} x {azimuths} cells; error: its change from 1/4"
        return fine, abs(fine - coarse), how, r.w_measure, r.method
    how = f"{r.method} method at {s.resolution:g} m cells; error: its boundary band"
    return r.ftw_measure, r.band, how, r.w_measure, r.method


def _check_search(
    arm: Arm,
    task: str | Task | None,
    failures: int,
    resolution: float,
    coarse: float | None,
    starts: int,
    polish: int,
    method: str,
) -> tuple[Task, float, float]:
    """The options checked before any work: (task, resolution, coarse resolution)."""
    for name, v in (("starts", starts), ("polish", polish)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise FtpinError(f"{name} must be an integer >= 1; got {v!r}")
    if starts < 1 or polish < 1:
        raise FtpinError(f"starts and polish must be >= 1; got {starts}, {polish}")
    if starts > MAX_TASKS:
        raise limit_error("random starts", int(starts), "MAX_TASKS", hint="use fewer starts")
    check_failures(failures, method)
    t = default_task(arm) if task is None else Task.parse(task)
    position_axes(t)  # a task that is not positional fails before any work
    h = check_resolution(resolution)
    h_coarse = check_resolution(coarse) if coarse is not None else 2.0 * h
    return t, h, h_coarse


def optimal_limits(
    arm: Arm,
    *,
    task: str | Task | None = None,
    failures: int = 1,
    resolution: float = 0.02,
    coarse: float | None = None,
    starts: int = 200,
    polish: int = 3,
    seed: int | None = 0,
    method: str = "auto",
    progress: bool | ProgressCallback | None = False,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> OptimalLimits:
    """Artificial limits maximising the FTW (see the module docstring).

    The random starts, the polish of the best few and the two final evaluations run as
    tasks through :func:`ftpin.execution.resolve_execution` (in this process, or on Dask
    workers that receive the arm once); start ``i`` draws its parameters from
    ``numpy.random.default_rng(spawn_seeds(seed, starts)[i])``, and the polished starts and
    the winner are picked with :func:`ftpin.execution.best_starts` (the first start, in
    start order, within :data:`START_TIE_RTOL` of the best), so the result is the same
    wherever the tasks run.

    Args:
        arm: The arm.
        task: Positional task (default :func:`ftpin.workspace.default_task`).
        failures: f = 1 or 2.
        resolution: Cell edge of the polish and the final evaluation [m].
        coarse: Cell edge of the random starts [m]; default 2 * resolution.
        starts: Random starts (>= 1, at most :data:`ftpin.limits.MAX_TASKS`).
        polish: Best starts polished with Nelder-Mead (>= 1).
        seed: Random seed of the starts (and the sampled method); ``None``: one drawn.
        method: Workspace method (see :func:`ftpin.workspace.failure_tolerant_workspace`).
        progress: A :data:`ftpin.progress.ProgressCallback`, or the terminal bar (``None``:
            on a terminal, ``True`` always, ``False`` never): one count of evaluations over
            the whole search, with the best FTW so far as its note and an estimate of the
            time left. Each polish counts :func:`polish_budget` evaluations (the ones it did
            not need are counted when it ends). In this process every evaluation is counted
            as it ends; with Dask each task when it arrives.
        client, workers, scheduler: Where the tasks run (a Dask client, a local cluster of
            this many worker processes, a scheduler address; default this process), as in
            :func:`ftpin.execution.resolve_execution`.

    Raises:
        FtpinError: starts or polish < 1, an unknown method.
        TaskError, FailureSetError, ResolutionError: A task that is not positional, f not 1
            or 2, a resolution <= 0 (before any work).
        LimitError: More starts than :data:`ftpin.limits.MAX_TASKS`.
        ftpin.ExecutionError: A bad seed or bad ``client``/``workers``/``scheduler``.
    """
    t, h, h_coarse = _check_search(arm, task, failures, resolution, coarse, starts, polish, method)
    t0 = time.perf_counter()
    children = spawn_seeds(seed, int(starts))
    drawn = int(children[0].entropy)  # type: ignore[arg-type]
    phys = physical_limits(arm).one_turn()
    free = _free_centres(arm, phys, t)
    dim = arm.n + sum(free)
    X = np.array([np.random.default_rng(c).uniform(0.0, 1.0, dim) for c in children])
    best = [0.0]
    planar = _planar(arm, t, phys, method, int(failures))
    budget = polish_budget(dim, sampled=planar is None)
    rounds = POLISH if planar is not None else SAMPLED_POLISH
    search = _Search(
        arm, phys, tuple(free), t, int(failures), method, drawn, h_coarse, h, planar, rounds=rounds
    )
    n_polish = min(int(polish), int(starts))
    with (
        resolve_execution(client, workers, scheduler) as ex,
        progress_meter(progress, "workspace optimum", unit="evaluation") as meter,
    ):
        here = ex.client is None
        if planar is None:  # the failure passes once per resolution, for every A
            tables = {
                r: workspace_tables(arm, t, int(failures), r, seed=drawn, execution=ex)
                for r in sorted({h_coarse, h})
            }
            search = replace(search, tables=tables)

        def report(value: float) -> None:  # one evaluation done (in this process)
            best[0] = max(best[0], value)
            meter.advance(1, note=f"best FTW {best[0]:.4g}")

        if here:  # every evaluation is counted by report as it ends
            meter.add(int(starts) + n_polish * budget)
        shared = replace(search, report=report) if here else search
        per_task = (lambda _t: 0.0) if here else None
        start_values = ex.map(_start_task, list(X), shared=shared, weight=per_task, progress=meter)
        chosen = sorted(best_starts(start_values, n_polish, rtol=START_TIE_RTOL))  # start order
        polished = ex.map(
            _polish_task,
            [X[i] for i in chosen],
            shared=shared,
            weight=per_task if here else (lambda _t: float(budget)),
            progress=meter,
        )
        if here:  # the evaluations the polishes did not need
            meter.advance(sum(budget - len(p[2]) for p in polished))
        finals = ex.map(
            _final_task, [p[1] for p in polished] + [None], shared=search, progress=meter
        )
        win = best_starts([f[0] for f in finals[:-1]], 1, rtol=START_TIE_RTOL)[0]
    (ftw, err, how, w, used), full = finals[win], finals[-1][0]
    return OptimalLimits(
        limits_from_parameters(phys, polished[win][1], free),
        ftw,
        err,
        how,
        polished[win][0],
        w,
        h,
        used,
        int(starts),
        tuple(start_values),
        full,
        len(start_values) + sum(len(p[2]) for p in polished) + len(finals),
        time.perf_counter() - t0,
    )


def polish_budget(dim: int, *, sampled: bool = False) -> int:
    """Evaluations one polish of ``dim`` parameters makes at most (:data:`POLISH`, or
    :data:`SAMPLED_POLISH` for an arm of the ``sampled`` method)."""
    if sampled:
        return len(SAMPLED_POLISH) * SAMPLED_EVALUATIONS * dim
    return len(POLISH) * 40 * dim


def _planar(arm: Arm, task: Task, phys: JointLimits, method: str, failures: int) -> Planar3R | None:
    """The planar 3R of the exact method, when it applies to the search (f = 1)."""
    if method == "sampled" or failures != 1:
        return None
    try:
        return Planar3R.from_arm(arm, position_axes(task), phys)
    except PlanarArmError:
        if method == "exact":
            raise
        return None


def _simplex(x0: FloatArray, step: float) -> FloatArray:
    """A Nelder-Mead start simplex of the given steps (kept inside the unit box)."""
    pts = [x0]
    for i in range(x0.size):
        e = x0.copy()
        e[i] = e[i] + step if e[i] < 1.0 - step else e[i] - step
        pts.append(e)
    return np.array(pts)
