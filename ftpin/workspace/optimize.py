"""Optimal artificial joint limits: the A ⊆ Φ that maximise the FTW's area or volume.

docs/theory.md §7.6. Each joint's artificial range is parametrised by its centre and
width inside the physical range (a base joint on the full circle about the task's normal only
rotates every set, so its centre is fixed at 0). The FTW measure is piecewise constant on a
grid and its gradient jumps where the FTW's boundary changes (Bader & Maciejewski 2020), so
the search is derivative-free: random multi-start at a coarse resolution, then a Nelder-Mead
polish of the best starts at the requested resolution.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from ftpin.arm import Arm
from ftpin.errors import FtpinError
from ftpin.tasks import Task
from ftpin.workspace.ftw import default_task, failure_tolerant_workspace
from ftpin.workspace.limits import JointLimits, physical_limits

__all__ = ["OptimalLimits", "limits_from_parameters", "optimal_limits"]

FloatArray = NDArray[np.float64]

_MIN_WIDTH = 1e-3  # narrowest artificial range the search considers [rad | m]


@dataclass(frozen=True)
class OptimalLimits:
    """Result of :func:`optimal_limits`.

    Attributes:
        limits: The best artificial limits found.
        measure: FTW area [m^2] or volume [m^3] with them, at :attr:`resolution`.
        w_measure: W's measure with them.
        resolution: Cell edge of the final evaluation [m].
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
    progress: Callable[[int, float], None] | None = None,
) -> OptimalLimits:
    """Artificial limits maximising the FTW (see the module docstring).

    Args:
        arm: The arm.
        task: Positional task (default :func:`ftpin.workspace.default_task`).
        failures: f = 1 or 2.
        resolution: Cell edge of the polish and the final evaluation [m].
        coarse: Cell edge of the random starts [m]; default 2 * resolution.
        starts: Random starts (>= 1).
        polish: Best starts polished with Nelder-Mead (>= 1).
        seed: Random seed of the starts (and the sampled method).
        method: Workspace method (see :func:`ftpin.workspace.failure_tolerant_workspace`).
        progress: Called as ``progress(evaluations, best)`` after each evaluation.

    Raises:
        FtpinError: starts or polish < 1.
    """
    if starts < 1 or polish < 1:
        raise FtpinError(f"starts and polish must be >= 1; got {starts}, {polish}")
    t0 = time.perf_counter()
    t = default_task(arm) if task is None else Task.parse(task)
    phys = physical_limits(arm)
    free = _free_centres(arm, phys, t)
    dim = arm.n + sum(free)
    h_coarse = coarse if coarse is not None else 2.0 * resolution
    count = [0]
    best = [0.0]

    def measure(x: FloatArray, h: float) -> float:
        lim = limits_from_parameters(phys, x, free)
        r = failure_tolerant_workspace(
            arm,
            lim,
            task=t,
            failures=failures,
            resolution=h,
            method=method,
            seed=seed,
            progress=False,
            w_area=False,
        )
        count[0] += 1
        best[0] = max(best[0], r.ftw_measure)
        if progress is not None:
            progress(count[0], best[0])
        return r.ftw_measure

    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 1.0, (starts, dim))
    start_values = [measure(x, h_coarse) for x in X]
    order = np.argsort(start_values)[::-1][:polish]
    results = []
    for i in order:
        res = minimize(
            lambda x: -measure(np.clip(x, 0.0, 1.0), resolution),
            X[i],
            method="Nelder-Mead",
            options={
                "maxfev": 60 * dim,
                "xatol": 1e-3,
                "fatol": 1e-4,
                "initial_simplex": _simplex(X[i]),
            },
        )
        results.append((-float(res.fun), np.clip(res.x, 0.0, 1.0)))
    _value, x_best = max(results, key=lambda r: r[0])
    lim = limits_from_parameters(phys, x_best, free)
    final = failure_tolerant_workspace(
        arm,
        lim,
        task=t,
        failures=failures,
        resolution=resolution,
        method=method,
        seed=seed,
        progress=False,
    )
    full = failure_tolerant_workspace(
        arm,
        None,
        task=t,
        failures=failures,
        resolution=resolution,
        method=method,
        seed=seed,
        progress=False,
        w_area=False,
    )
    return OptimalLimits(
        lim,
        final.ftw_measure,
        final.w_measure,
        resolution,
        final.method,
        starts,
        tuple(start_values),
        full.ftw_measure,
        count[0] + 2,
        time.perf_counter() - t0,
    )


def _simplex(x0: FloatArray) -> FloatArray:
    """A Nelder-Mead start simplex of steps 0.08 (kept inside the unit box)."""
    pts = [x0]
    for i in range(x0.size):
        e = x0.copy()
        e[i] = e[i] + 0.08 if e[i] < 0.9 else e[i] - 0.08
        pts.append(e)
    return np.array(pts)
