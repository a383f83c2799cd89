"""ftpin: fault tolerance of robot arms to locked and free-swinging joint failures, on Pinocchio.

Quick start::

    import ftpin
    arm = ftpin.Arm.from_example("panda")
    report = ftpin.analyze(arm, task="spatial", failures=2)
    print(report)
"""

from __future__ import annotations

from ftpin import indices
from ftpin.analysis import FailureResult, Report, WorstCaseResult, analyze
from ftpin.arm import Arm, FtpinWarning
from ftpin.errors import (
    ConfigurationError,
    DesignError,
    DynamicsUnavailableError,
    FailureSetError,
    FtpinError,
    OutputExistsError,
    TaskError,
    UnknownFrameError,
    UnknownJointError,
    UnknownRobotError,
    UrdfError,
)
from ftpin.robots import EXAMPLE_ROBOTS
from ftpin.tasks import Task

__version__ = "0.1.0"

__all__ = [
    "EXAMPLE_ROBOTS",
    "Arm",
    "ConfigurationError",
    "DesignError",
    "DynamicsUnavailableError",
    "FailureResult",
    "FailureSetError",
    "FtpinError",
    "FtpinWarning",
    "OutputExistsError",
    "Report",
    "Task",
    "TaskError",
    "UnknownFrameError",
    "UnknownJointError",
    "UnknownRobotError",
    "UrdfError",
    "WorstCaseResult",
    "__version__",
    "analyze",
    "indices",
]
