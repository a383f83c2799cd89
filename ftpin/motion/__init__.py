"""Failure-tolerant motion: does a motion survive a joint locking at any instant, and which
motion of a redundant arm does (docs/theory.md §9).

* :class:`Trajectory`, :func:`read_trajectory`: joint trajectories ``t,<joint names>``;
* :class:`ToolPath`, :func:`read_path`: the tool path a trajectory traces, or one of points.
"""

from __future__ import annotations

from ftpin.motion.errors import PlanningError, TrajectoryError
from ftpin.motion.path import ToolPath, read_path
from ftpin.motion.trajectory import TRAJECTORY_SUFFIXES, Trajectory, read_trajectory

__all__ = [
    "TRAJECTORY_SUFFIXES",
    "PlanningError",
    "ToolPath",
    "Trajectory",
    "TrajectoryError",
    "read_path",
    "read_trajectory",
]
