"""Does a motion survive a joint locking at any instant? :func:`check_trajectory`.

docs/theory.md §10.2. For every failure set F (1..f joints) and instant t_i, F locks at
q_F(t_i) and the other joints, starting from q(t_i), try to track the rest of the tool path
(samples after i) within their limits (:class:`ftpin.motion.continuation.Tracker`). Each entry
is

* ``survivable``: the tracker followed the path to its end (its largest task error and the
  largest deviation of a joint from the planned motion are reported);
* ``not survivable``: proven, because a later path point lies outside the post-failure
  workspace W_F(q_F(t_i)) by more than the tolerance (the exact annuli of a planar 3R,
  :class:`ftpin.workspace.Planar3R`, or the reach of the joints after the first free one),
  or because the free joints have no redundancy and their unique continuation reaches a joint
  limit, a singularity or leaves the path;
* ``undecided``: the free joints are redundant and the local tracker failed (a global method
  might find a continuation); the reason is kept.

The entries are independent, so they run as chunks on the execution layer
(:mod:`ftpin.execution`) with the same results wherever they run.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import is_real
from ftpin.errors import FailureSetError, FtpinError
from ftpin.execution import resolve_execution
from ftpin.indices import count_failure_sets
from ftpin.io.files import check_writable, write_figure
from ftpin.limits import MAX_CHECK_STEPS, limit_error
from ftpin.motion.continuation import TRACKING_TOL, Tracker
from ftpin.motion.path import ToolPath
from ftpin.motion.reach import ReachProof
from ftpin.motion.trajectory import Trajectory
from ftpin.progress import progress_meter
from ftpin.tasks import Task

__all__ = [
    "NOT_SURVIVABLE",
    "STATUSES",
    "SURVIVABLE",
    "UNDECIDED",
    "TrajectoryCheck",
    "check_trajectory",
    "select_instants",
]

FloatArray = NDArray[np.float64]

SURVIVABLE, NOT_SURVIVABLE, UNDECIDED = 0, 1, 2
STATUSES: tuple[str, ...] = ("survivable", "not survivable", "undecided")
"""The names of the status codes 0, 1, 2."""


@dataclass(frozen=True)
class TrajectoryCheck:
    """The status of every failure set at every instant of a motion.

    Attributes:
        robot: The arm's name.
        task: The task rows tracked.
        failures: f; the sets have 1..f joints.
        tolerance: Largest task error a continuation may have at a sample [m | rad].
        instants: The samples at which failures are tried, ``(I,)``.
        times: Their times, ``(I,)`` [s].
        progress: The share of the tool path's length done at each instant, ``(I,)``.
        failure_sets: The sets of joint names, ``(F,)``.
        status: ``(F, I)`` codes 0 survivable, 1 not survivable, 2 undecided (:data:`STATUSES`).
        max_error: ``(F, I)`` largest task error of the continuation [m | rad]; NaN where the
            entry is not survivable.
        deviation: ``(F, I)`` largest change of a joint from the planned motion that the
            continuation needs [rad | m]; NaN where not survivable.
        reasons: ``(F, I)`` why an entry is not survivable or undecided (``""`` if survivable).
        seconds: Wall time of the check [s].
    """

    robot: str
    task: Task
    failures: int
    tolerance: float
    instants: NDArray[np.intp]
    times: FloatArray
    progress: FloatArray
    failure_sets: tuple[tuple[str, ...], ...]
    status: NDArray[np.int8]
    max_error: FloatArray
    deviation: FloatArray
    reasons: tuple[tuple[str, ...], ...]
    seconds: float

    @staticmethod
    def key(failure_set: tuple[str, ...]) -> str:
        """The JSON key of a failure set: its joint names joined with ``+``."""
        return "+".join(failure_set)

    def share_survivable(self, i: int) -> float:
        """Share of the instants at which failure set ``i`` is survivable."""
        return float(np.mean(self.status[i] == SURVIVABLE))

    def first_not_survivable(self, i: int) -> int | None:
        """The first instant (a sample index) at which set ``i`` is not survivable or
        undecided, or ``None``."""
        bad = np.flatnonzero(self.status[i] != SURVIVABLE)
        return int(self.instants[bad[0]]) if bad.size else None

    def worst_instant(self, i: int) -> int | None:
        """The survivable instant (a sample index) of set ``i`` whose continuation needs the
        largest joint deviation, or ``None`` when none is survivable: the hardest recovery,
        the instant to animate or to study further (e.g. the joint-velocity jump)."""
        ok = self.status[i] == SURVIVABLE
        if not np.any(ok):
            return None
        j = int(np.argmax(np.where(ok, self.deviation[i], -np.inf)))
        return int(self.instants[j])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``instants``, ``times``, ``progress``, ``failure_sets``,
        ``status[set][instant]``, ``max_error`` and ``deviation`` (null where not survivable),
        ``reason``, ``summary`` per set, ``max_error_overall``, and the settings."""
        keys = [self.key(s) for s in self.failure_sets]

        def col(a: FloatArray, i: int) -> list[float | None]:
            return [None if math.isnan(v) else float(v) for v in a[i]]

        ok = self.status == SURVIVABLE
        overall = float(np.max(self.max_error[ok])) if np.any(ok) else None
        return {
            "robot": self.robot,
            "task": list(self.task.rows),
            "failures": self.failures,
            "tolerance": self.tolerance,
            "instants": [int(k) for k in self.instants],
            "times": [float(v) for v in self.times],
            "progress": [float(v) for v in self.progress],
            "failure_sets": keys,
            "status": {k: [STATUSES[c] for c in self.status[i]] for i, k in enumerate(keys)},
            "max_error": {k: col(self.max_error, i) for i, k in enumerate(keys)},
            "deviation": {k: col(self.deviation, i) for i, k in enumerate(keys)},
            "reason": {k: list(self.reasons[i]) for i, k in enumerate(keys)},
            "summary": {
                k: {
                    "share_survivable": self.share_survivable(i),
                    "counts": {s: int(np.sum(self.status[i] == c)) for c, s in enumerate(STATUSES)},
                    "first_not_survivable": self.first_not_survivable(i),
                    "worst_instant": self.worst_instant(i),
                }
                for i, k in enumerate(keys)
            },
            "max_error_overall": overall,
            "seconds": self.seconds,
        }

    def summary(self) -> str:
        """A few lines for the terminal: per failure set, the share of survivable instants,
        the first instant that is not, the worst one, and why entries are undecided."""
        n_inst = len(self.instants)
        lines = [
            f"{self.robot}: {len(self.failure_sets)} failure sets x {n_inst} instants, task "
            f"{self.task.name}, tolerance {self.tolerance:g}"
        ]
        for i, s in enumerate(self.failure_sets):
            first = self.first_not_survivable(i)
            worst = self.worst_instant(i)
            counts = [int(np.sum(self.status[i] == c)) for c in range(3)]
            text = f"  {self.key(s)}: survivable {100 * self.share_survivable(i):.1f} %"
            text += f" ({counts[1]} not survivable, {counts[2]} undecided)"
            if first is not None:
                text += f"; first not survivable at sample {first}"
            if worst is not None:
                text += f"; worst survivable instant {worst}"
            lines.append(text)
        undecided = sorted(
            {
                r
                for i, row in enumerate(self.reasons)
                for r, c in zip(row, self.status[i], strict=True)
                if c == UNDECIDED
            }
        )
        if undecided:
            lines.append(
                f"undecided ({int(np.sum(self.status == UNDECIDED))}): the local tracker stopped at"
            )
            lines += [f"  {r}" for r in undecided[:5]]
        ok = self.status == SURVIVABLE
        if np.any(ok):
            lines.append(f"largest tracking error {float(np.max(self.max_error[ok])):.2g}")
        lines.append(f"time {self.seconds:.2f} s")
        return "\n".join(lines)

    def plot(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """PNG heat map: failure sets x instants, three colours, the instants placed at the
        tool path's progress."""
        check_writable(path, force=force)
        from matplotlib.colors import ListedColormap
        from matplotlib.figure import Figure  # not pyplot: the caller's backend stays
        from matplotlib.patches import Patch

        colours = ("#2ca02c", "#d62728", "#bbbbbb")
        fig = Figure(figsize=(8.0, 1.2 + 0.3 * len(self.failure_sets)))
        ax = fig.subplots()
        edges = _edges(100 * self.progress)
        ax.pcolormesh(
            edges,
            np.arange(len(self.failure_sets) + 1),
            self.status,
            cmap=ListedColormap(colours),
            vmin=-0.5,
            vmax=2.5,
        )
        ax.set_yticks(np.arange(len(self.failure_sets)) + 0.5)
        ax.set_yticklabels([self.key(s) for s in self.failure_sets])
        ax.set_xlabel("tool path progress at the instant of the failure [%]")
        ax.set_ylabel("locked joint(s)")
        ax.set_title(f"{self.robot}: is the rest of the path reachable after the lock?")
        ax.legend(
            handles=[Patch(color=c, label=s) for c, s in zip(colours, STATUSES, strict=True)],
            loc="upper center",
            bbox_to_anchor=(0.5, -0.35 - 0.02 * len(self.failure_sets)),
            ncol=3,
        )
        write_figure(path, fig, dpi=110, force=force)


def _edges(x: FloatArray) -> FloatArray:
    """Cell edges around the points ``x`` (increasing): midpoints, and the ends extended."""
    if x.size == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = (x[1:] + x[:-1]) / 2
    return np.concatenate([[2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]])


def select_instants(samples: int, count: int | None) -> NDArray[np.intp]:
    """``count`` sample indices spread evenly over ``0 .. samples - 1`` (all when ``None``).

    Raises:
        FtpinError: ``count`` is not an integer in 1..samples.
    """
    if count is None:
        return np.arange(samples, dtype=np.intp)
    if (
        isinstance(count, bool)
        or not isinstance(count, (int, np.integer))
        or not 1 <= count <= samples
    ):
        raise FtpinError(
            f"instants must be an integer in 1..{samples} (the samples); got {count!r}"
        )
    return np.unique(np.round(np.linspace(0, samples - 1, int(count))).astype(np.intp))


@dataclass(frozen=True)
class _Problem:
    """What every chunk needs (shipped once per Dask worker)."""

    arm: Arm
    trajectory: Trajectory
    path: ToolPath
    sets: tuple[tuple[int, ...], ...]
    tol: float
    proof: ReachProof


def _problem(arm: Arm, trajectory: Trajectory, task: Task, failures: int, tol: float) -> _Problem:
    path = ToolPath.traced(arm, trajectory, task)
    sets = tuple(s for f in range(1, failures + 1) for s in combinations(range(arm.n), f))
    return _Problem(arm, trajectory, path, sets, tol, ReachProof.of(arm, task))


def _outside(p: _Problem, tracker: Tracker, F: tuple[int, ...], i: int) -> str:
    """Why a later path point is outside W_F(q_F(t_i)) by more than the tolerance, or ``""``."""
    out, how = p.proof.outside(tracker, F, p.trajectory.q[i], p.path.positions[i + 1 :], p.tol)
    return f"sample {int(np.argmax(out)) + i + 1} is {how}" if how else ""


def _chunk(
    p: _Problem, entries: tuple[tuple[int, int], ...]
) -> list[tuple[int, float, float, str]]:
    """(status, max error, deviation, reason) of each (failure set, instant) entry: the
    proofs first, then the tracker on the others, all at once (what a worker runs)."""
    tracker = Tracker(p.arm, p.path, p.tol)
    out: list[tuple[int, float, float, str]] = []
    rows: list[int] = []
    for j, (s, i) in enumerate(entries):
        why = "" if i == p.path.samples - 1 else _outside(p, tracker, p.sets[s], i)
        out.append((NOT_SURVIVABLE, math.nan, math.nan, why) if why else (SURVIVABLE, 0.0, 0.0, ""))
        if not why and i < p.path.samples - 1:
            rows.append(j)
    free = np.ones((len(rows), p.arm.n), dtype=bool)
    for r, j in enumerate(rows):
        free[r, list(p.sets[entries[j][0]])] = False
    starts = [entries[j][1] for j in rows]
    Q = p.trajectory.q
    cont = tracker.track_many(Q[starts], starts, free, reference=Q, keep=False)
    for r, (j, c) in enumerate(zip(rows, cont, strict=True)):
        i = starts[r]
        if c.tracked:
            out[j] = (SURVIVABLE, c.max_error, c.deviation, "")
        elif tracker.non_redundant(Q[i], free[r]):
            out[j] = (
                NOT_SURVIVABLE,
                math.nan,
                math.nan,
                f"the unique continuation reaches {c.detail}",
            )
        else:
            out[j] = (UNDECIDED, math.nan, math.nan, f"{c.reason}: {c.detail}")
    return out


def check_trajectory(
    arm: Arm,
    Q: ArrayLike | Trajectory,
    t: ArrayLike | None = None,
    *,
    task: str | Task | None = None,
    failures: int = 1,
    instants: int | None = None,
    tol: float = TRACKING_TOL,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | None = None,
) -> TrajectoryCheck:
    """Whether the motion ``Q`` at times ``t`` survives every set of 1..f locked joints at
    every instant (module docstring; docs/theory.md §10.2).

    Args:
        arm: The arm.
        Q: Joint trajectory ``(S, n)`` [rad | m], or a :class:`Trajectory` (then no ``t``).
        t: Sample times ``(S,)`` [s].
        task: The task rows the tool path has (default the arm's task).
        failures: f: sets of 1..f joints lock (1 <= f < n).
        instants: Number of instants tried, spread evenly over the samples (default all).
        tol: Largest task error of a continuation at a sample [m | rad].
        client, workers, scheduler: Where the chunks run
            (:func:`ftpin.execution.resolve_execution`); the same result wherever they run.
        progress: Progress bar (``None``: on a terminal).

    Raises:
        TrajectoryError: A malformed trajectory (:meth:`Trajectory.of`).
        FailureSetError: f not an integer in 1..n-1.
        LimitError: Failure sets x instants x remaining samples over
            :data:`ftpin.limits.MAX_CHECK_STEPS` (before any work), or a trajectory over its bounds.
        FtpinError: A bad ``instants`` or ``tol``.
    """
    t0 = time.perf_counter()
    if isinstance(Q, Trajectory) != (t is None):
        raise FtpinError("give a Trajectory, or the joint values Q and their times t")
    traj = Q if isinstance(Q, Trajectory) else Trajectory.of(arm, Q, t)  # type: ignore[arg-type]
    if (
        isinstance(failures, bool)
        or not isinstance(failures, (int, np.integer))
        or not 1 <= failures < arm.n
    ):
        raise FailureSetError(
            f"failures must be an integer in 1..{arm.n - 1} (joints that lock); got {failures!r}"
        )
    n_sets = count_failure_sets(arm.n, int(failures))
    if not (is_real(tol) and 0 < float(tol) < math.inf):
        raise FtpinError(f"tol must be a positive number [m | rad]; got {tol!r}")
    tk = Task.parse(arm.default_task if task is None else task)
    chosen = select_instants(traj.samples, instants)
    steps = n_sets * int(np.sum(traj.samples - 1 - chosen))
    if steps > MAX_CHECK_STEPS:
        raise limit_error(
            "the path samples to track (failure sets x instants x samples after each)",
            f"{steps:,}",
            "MAX_CHECK_STEPS",
            hint="try fewer instants (--instants N)",
        )
    with resolve_execution(client, workers, scheduler, lazy=True) as ex:
        p = _problem(arm, traj, tk, int(failures), float(tol))
        # one chunk per worker, of the entries of every set at every g-th instant (early
        # instants track longer paths: interleaving balances the chunks' rows and batched
        # steps, where contiguous runs of instants leave every substep of the hard samples
        # to the first chunk); a batch only speeds its rows up, never changes their results
        # (Tracker.track_many)
        groups = min(len(chosen), ex.n_workers)
        tasks = [
            tuple((s, int(i)) for i in chosen[g::groups] for s in range(len(p.sets)))
            for g in range(groups)
        ]
        with progress_meter(progress, "trajectory check", unit="entry") as meter:
            parts = ex.map(_chunk, tasks, shared=p, weight=len, progress=meter)
    status = np.empty((len(p.sets), len(chosen)), dtype=np.int8)
    err = np.empty(status.shape)
    dev = np.empty(status.shape)
    why = [[""] * len(chosen) for _ in p.sets]
    pos = {int(i): j for j, i in enumerate(chosen)}
    for entries, res in zip(tasks, parts, strict=True):
        for (s, i), (c, e, d, r) in zip(entries, res, strict=True):
            j = pos[i]
            status[s, j], err[s, j], dev[s, j], why[s][j] = c, e, d, r
    names = tuple(tuple(arm.joint_names[j] for j in s) for s in p.sets)
    return TrajectoryCheck(
        arm.name,
        tk,
        int(failures),
        float(tol),
        chosen,
        traj.t[chosen],
        p.path.progress()[chosen],
        names,
        status,
        err,
        dev,
        tuple(tuple(r) for r in why),
        time.perf_counter() - t0,
    )
