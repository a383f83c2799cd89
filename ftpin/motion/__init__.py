"""Failure-tolerant motion: does a motion survive a joint locking at any instant, and which
motion of a redundant arm does (docs/theory.md §10).

* :class:`Trajectory`, :func:`read_trajectory`: joint trajectories ``t,<joint names>``;
* :class:`ToolPath`, :func:`read_path`: the tool path a trajectory traces, or one of points;
* :func:`check_trajectory` -> :class:`TrajectoryCheck`: survivable, not survivable or undecided
  for every failure set and instant, on the execution layer;
* :class:`Tracker`, :class:`Continuation`: tracking a path with some joints locked;
* :func:`measure_gradient`, :func:`measure_values`: the worst-case relative manipulability and
  post-failure sigma_min, with analytic gradients (one place for the planner and the pink task);
* :func:`plan_trajectory` -> :class:`PlannedMotion`: a motion along a tool path that maximises
  the worst case by a null-space gradient, compared with the pseudo-inverse motion;
* :func:`safe_lock_angles` -> :class:`SafeLockAngles`: the lock angles of each joint (and
  pair) that keep every task point (:func:`task_points`) reachable; :class:`ReachProof`: what
  proves a point out of reach after a lock.
"""

from __future__ import annotations

from ftpin.motion.continuation import TRACKING_TOL, Continuation, Tracker
from ftpin.motion.errors import PlanningError, TrajectoryError
from ftpin.motion.lock_angles import SafeLockAngles, safe_lock_angles
from ftpin.motion.measures import MEASURES, Measure, measure_gradient, measure_values
from ftpin.motion.path import ToolPath, read_path
from ftpin.motion.planner import MotionSummary, PlannedMotion, plan_trajectory
from ftpin.motion.points import task_points
from ftpin.motion.reach import ReachProof
from ftpin.motion.survival import STATUSES, TrajectoryCheck, check_trajectory, select_instants
from ftpin.motion.trajectory import TRAJECTORY_SUFFIXES, Trajectory, read_trajectory

__all__ = [
    "MEASURES",
    "STATUSES",
    "TRACKING_TOL",
    "TRAJECTORY_SUFFIXES",
    "Continuation",
    "Measure",
    "MotionSummary",
    "PlannedMotion",
    "PlanningError",
    "ReachProof",
    "SafeLockAngles",
    "ToolPath",
    "Tracker",
    "Trajectory",
    "TrajectoryCheck",
    "TrajectoryError",
    "check_trajectory",
    "measure_gradient",
    "measure_values",
    "plan_trajectory",
    "read_path",
    "read_trajectory",
    "safe_lock_angles",
    "select_instants",
    "task_points",
]
