"""Plan a motion that survives: :func:`plan_trajectory`.

docs/theory.md §10.4. The joints follow the tool path sample by sample (the tracker of
:mod:`ftpin.motion.continuation`: minimum-norm Newton steps, error at most the tolerance at
every sample, within the joint limits) and spend the redundancy on the fault-tolerance
measure: before each sample they move in the null space of the task Jacobian along
P_N grad m_p (:func:`ftpin.motion.measures.measure_gradient`), by at most ``rate`` x the
sample interval per joint (and at most :data:`MAX_NULL_STEP`), halving the step until the
smooth measure m_p grows by at least half of what its gradient predicts (a backtracking line
search with Armijo's condition, :data:`ARMIJO`). The baseline is the same tracker
without the null-space step: the pseudo-inverse (minimum-norm) motion from the same start.
Both are then checked (:func:`ftpin.motion.check_trajectory`) and compared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import is_real
from ftpin.errors import FailureSetError, FtpinError
from ftpin.motion.continuation import TRACKING_TOL, Continuation, Tracker
from ftpin.motion.errors import PlanningError
from ftpin.motion.measures import check_measure, measure_gradient
from ftpin.motion.path import ToolPath
from ftpin.motion.survival import SURVIVABLE, TrajectoryCheck, check_trajectory
from ftpin.motion.trajectory import LIMIT_SLACK, Trajectory

__all__ = [
    "ARMIJO",
    "CHECK_INSTANTS",
    "MAX_NULL_STEP",
    "MotionSummary",
    "PlannedMotion",
    "plan_trajectory",
]

FloatArray = NDArray[np.float64]

MAX_NULL_STEP = 0.1
"""Largest null-space change of one joint before a sample [rad | m]."""

ARMIJO = 0.5
"""A null-space step is taken when the smooth measure grows by at least this share of the
growth its gradient predicts (Armijo's condition): on a quadratic model, no step then passes
the maximum along its direction, so the motion does not zigzag about a maximum."""

CHECK_INSTANTS = 50
"""Instants at which :func:`plan_trajectory` checks both motions by default."""


@dataclass(frozen=True)
class MotionSummary:
    """One motion of a comparison.

    Attributes:
        trajectory: The joint motion, or ``None`` when the tracker could not follow the path.
        index: The measure at each sample, ``(S,)`` (empty without a trajectory).
        worst: Its minimum along the path.
        max_error: Largest task error at a sample [m | rad].
        check: The trajectory check of the motion, or ``None``.
        failure: Why the tracker stopped (``""`` when it followed the path).
    """

    trajectory: Trajectory | None
    index: FloatArray
    worst: float
    max_error: float
    check: TrajectoryCheck | None
    failure: str

    @property
    def share_survivable(self) -> float | None:
        """Share of the checked (failure set, instant) entries that are survivable."""
        if self.check is None:
            return None
        return float(np.mean(self.check.status == SURVIVABLE))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready numbers of the motion."""
        return {
            "tracked": self.trajectory is not None,
            "failure": self.failure,
            "worst_index": self.worst if self.trajectory is not None else None,
            "mean_index": float(np.mean(self.index)) if self.index.size else None,
            "max_error": self.max_error if self.trajectory is not None else None,
            "share_survivable": self.share_survivable,
        }


@dataclass(frozen=True)
class PlannedMotion:
    """The planned motion and the pseudo-inverse motion from the same start.

    Attributes:
        robot: The arm's name.
        measure: ``"relative"`` or ``"sigma"``.
        failures: f of the measure and of the checks.
        task: The task rows of the path.
        start: The start configuration used (on the path) [rad | m].
        start_moved: How far the given start was moved onto the path's first point (largest
            joint change) [rad | m].
        planned: The planned motion.
        baseline: The pseudo-inverse motion.
    """

    robot: str
    measure: str
    failures: int
    task: tuple[str, ...]
    start: FloatArray
    start_moved: float
    planned: MotionSummary
    baseline: MotionSummary

    @property
    def trajectory(self) -> Trajectory:
        """The planned joint trajectory."""
        assert self.planned.trajectory is not None  # plan_trajectory raises otherwise
        return self.planned.trajectory

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the settings and both motions' numbers."""
        return {
            "robot": self.robot,
            "measure": self.measure,
            "failures": self.failures,
            "task": list(self.task),
            "start": [float(v) for v in self.start],
            "start_moved": self.start_moved,
            "planned": self.planned.to_dict(),
            "pseudo_inverse": self.baseline.to_dict(),
        }

    def summary(self) -> str:
        """The comparison, a few lines."""
        name = {"relative": "relative manipulability", "sigma": "post-failure sigma_min"}
        lines = [
            f"{self.robot}: worst-case {name[self.measure]} (f = {self.failures}) along the path"
        ]
        for label, m in (("planned", self.planned), ("pseudo-inverse", self.baseline)):
            if m.trajectory is None:
                lines.append(f"  {label}: not tracked ({m.failure})")
                continue
            share = m.share_survivable
            surv = (
                "" if share is None else f", survivable {100 * share:.1f} % of the checked entries"
            )
            lines.append(
                f"  {label}: worst {m.worst:.4g}, mean {float(np.mean(m.index)):.4g}{surv}, "
                f"max error {m.max_error:.2g}"
            )
        if self.start_moved > 0:
            lines.append(
                f"the start was moved onto the path (largest joint change {self.start_moved:.3g})"
            )
        return "\n".join(lines)


def _null_stepper(
    tracker: Tracker, measure: str, failures: int, path: ToolPath, rate: float
) -> Any:
    """The planner's step before each sample: along P_N grad m_p, backtracking until m_p grows."""
    dt = np.diff(path.t)
    rows = tracker.rows

    def step(q: FloatArray, J: FloatArray, free: NDArray[np.bool_], k: int) -> FloatArray:
        M = measure_gradient(tracker.jacobian6(q), rows, measure, failures)
        Jf = J[:, free]
        g = M.gradient[free]
        d = g - Jf.T @ np.linalg.solve(Jf @ Jf.T, Jf @ g)  # P_N g of the free joints
        top = float(np.max(np.abs(d)))
        if top <= 1e-15:
            return np.zeros_like(q)
        full = np.zeros_like(q)
        full[free] = d
        t = min(rate * float(dt[k]), MAX_NULL_STEP) / top
        with np.errstate(divide="ignore", invalid="ignore"):  # stay within the limits
            room = np.where(
                full > 0,
                (tracker.upper - q) / full,
                np.where(full < 0, (tracker.lower - q) / full, np.inf),
            )
        t = min(t, float(np.min(room)))
        slope = float(M.gradient @ full)  # d m_p / dt along full: |P_N g|^2 of the free joints
        for _ in range(8):  # Armijo: half the predicted growth, so no step passes the maximum
            new = measure_gradient(tracker.jacobian6(q + t * full), rows, measure, failures)
            if new.smooth > M.smooth + ARMIJO * t * slope:
                return t * full
            t *= 0.5
        return np.zeros_like(q)

    return step


def _summary(
    arm: Arm,
    path: ToolPath,
    c: Continuation,
    measure: str,
    failures: int,
    check: dict[str, Any] | None,
) -> MotionSummary:
    if not c.tracked:
        return MotionSummary(None, np.zeros(0), math.nan, math.nan, None, f"{c.reason}: {c.detail}")
    traj = Trajectory.of(arm, c.q, path.t, source="the planned motion")
    tracker = Tracker(arm, path)
    index = np.array(
        [measure_gradient(tracker.jacobian6(q), tracker.rows, measure, failures).value for q in c.q]
    )
    res = None
    if check is not None:
        count = check["instants"]
        settings = {**check, "instants": None if count is None else min(count, traj.samples)}
        res = check_trajectory(arm, traj, task=path.task, failures=failures, **settings)
    return MotionSummary(traj, index, float(index.min()), c.max_error, res, "")


def plan_trajectory(
    arm: Arm,
    path: ToolPath,
    start: ArrayLike | None = None,
    *,
    measure: str = "relative",
    failures: int = 1,
    rate: float = 1.0,
    tol: float = TRACKING_TOL,
    check: bool = True,
    instants: int | None = CHECK_INSTANTS,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> PlannedMotion:
    """A joint motion that tracks ``path`` and maximises the worst-case fault tolerance along
    it, compared with the pseudo-inverse motion from the same start (module docstring).

    Args:
        arm: A redundant arm for the path's task.
        path: The tool path (:func:`ftpin.motion.read_path`, or :meth:`ToolPath.traced`).
        start: Start configuration (n,) [rad | m], default :attr:`Arm.q_ref`; moved onto the
            path's first point by Newton's method when it is not on it.
        measure: ``"relative"`` (worst-case relative manipulability) or ``"sigma"``
            (worst-case post-failure sigma_min).
        failures: f of the measure and of the checks.
        rate: Largest null-space joint rate [rad/s | m/s]; the step before a sample is at most
            ``rate`` x its interval (and :data:`MAX_NULL_STEP`).
        tol: Largest task error at a sample [m | rad].
        check: Check both motions (:func:`ftpin.motion.check_trajectory`).
        instants: Instants of those checks (default :data:`CHECK_INSTANTS`; ``None``: all).
        client, workers, scheduler: Where the checks run.

    Raises:
        PlanningError: The planner cannot follow the path from the start within the limits.
        FtpinError: A bad measure, rate or tolerance; a start of the wrong length.
        FailureSetError: f not in 1..n-1.
    """
    check_measure(measure)
    if not isinstance(path, ToolPath):
        raise FtpinError(
            f"path must be a ToolPath (ftpin.motion.read_path); got {type(path).__name__}"
        )
    if (
        isinstance(failures, bool)
        or not isinstance(failures, (int, np.integer))
        or not 1 <= failures < arm.n
    ):
        raise FailureSetError(f"failures must be an integer in 1..{arm.n - 1}; got {failures!r}")
    for name, v in (("rate", rate), ("tol", tol)):
        if not (is_real(v) and 0 < float(v) < math.inf):
            raise FtpinError(f"{name} must be a positive number; got {v!r}")
    q0 = arm.q_ref if start is None else arm.check_configuration(start, warn_limits=False)
    if q0.ndim != 1:
        raise FtpinError("start is one configuration of shape (n,)")
    if np.any((q0 < arm.lower - LIMIT_SLACK) | (q0 > arm.upper + LIMIT_SLACK)):
        raise PlanningError(
            "the start configuration is outside the joint limits", sample=0, reason="joint limit"
        )
    tracker = Tracker(arm, path, tol)
    free = np.ones(arm.n, dtype=bool)
    tracker.jacobian6(q0)  # the tool's placement at the start, then along a segment to the path
    M = tracker.data.oMf[arm.tip_id]
    to_path = ToolPath(
        np.array([0.0, 1.0]),
        np.stack([M.translation, path.positions[0]]),
        np.stack([M.rotation, path.rotations[0]]),
        path.task,
    )
    onto = Tracker(arm, to_path, tol).track(q0, 0, free)
    if not onto.tracked:
        raise PlanningError(
            f"the start configuration cannot be moved onto the path's first point: {onto.detail}",
            sample=0,
            reason=onto.reason,
        )
    q = onto.q[-1]
    planned = tracker.track(
        q, 0, free, null_step=_null_stepper(tracker, measure, int(failures), path, float(rate))
    )
    if not planned.tracked:
        raise PlanningError(
            f"the planned motion cannot follow the path: {planned.detail}",
            sample=planned.start + len(planned.q),
            reason=planned.reason,
        )
    baseline = Tracker(arm, path, tol).track(q, 0, free)
    where = (
        None
        if not check
        else {
            "instants": instants,
            "tol": tol,
            "client": client,
            "workers": workers,
            "scheduler": scheduler,
            "progress": False,
        }
    )
    return PlannedMotion(
        arm.name,
        measure,
        int(failures),
        path.task.rows,
        q,
        float(np.max(np.abs(q - q0))),
        _summary(arm, path, planned, measure, int(failures), where),
        _summary(arm, path, baseline, measure, int(failures), where),
    )
