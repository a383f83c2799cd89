"""ftpin: fault tolerance of robot arms to locked and free-swinging joint failures, on Pinocchio.

Quick start::

    import ftpin
    arm = ftpin.Arm.from_example("panda")
    report = ftpin.analyze(arm, task="spatial", failures=2)
    print(report)
"""

from __future__ import annotations

import importlib
from typing import Any

from ftpin import indices, physics
from ftpin.analysis import (
    BatchReport,
    ConfigurationMap,
    FailureResult,
    Report,
    SampleStatistics,
    WorstCaseResult,
    analyze,
    configuration_map,
    iter_analyze,
    sample_statistics,
)
from ftpin.arm import Arm
from ftpin.dh import DHTable
from ftpin.errors import (
    ConfigurationError,
    DesignError,
    DynamicsUnavailableError,
    FailureSetError,
    FtpinError,
    FtpinWarning,
    MatrixError,
    OutputExistsError,
    TaskError,
    UnknownFrameError,
    UnknownJointError,
    UnknownRobotError,
    UrdfError,
)
from ftpin.motion.errors import PlanningError, TrajectoryError
from ftpin.physics.errors import ActuatorLimitError, PhysicsError
from ftpin.robots import BUILTIN_ROBOTS, EXAMPLE_ROBOTS
from ftpin.tasks import Task

__version__ = "0.1.0"

__all__ = [
    "BUILTIN_ROBOTS",
    "EXAMPLE_ROBOTS",
    "ActuatorLimitError",
    "Arm",
    "BatchReport",
    "ConfigurationError",
    "ConfigurationMap",
    "DHTable",
    "DesignError",
    "DynamicsUnavailableError",
    "FailureResult",
    "FailureSetError",
    "FtpinError",
    "FtpinWarning",
    "MatrixError",
    "OutputExistsError",
    "PhysicsError",
    "PlanningError",
    "Report",
    "SampleStatistics",
    "Task",
    "TaskError",
    "TrajectoryError",
    "UnknownFrameError",
    "UnknownJointError",
    "UnknownRobotError",
    "UrdfError",
    "WorstCaseResult",
    "__version__",
    "analyze",
    "configuration_map",
    "design",
    "indices",
    "iter_analyze",
    "motion",
    "physics",
    "sample_statistics",
    "urdf",
    "viz",
    "workspace",
]

# Subpackages loaded on first use: ``ftpin.viz`` pulls in MeshCat, ZMQ and IPython (~0.5 s),
# which analysis alone does not need.
_LAZY = {
    "design": "ftpin.design",
    "motion": "ftpin.motion",
    "urdf": "ftpin.io.urdf",
    "viz": "ftpin.viz",
    "workspace": "ftpin.workspace",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(_LAZY[name])
        globals()[name] = module
        return module
    raise AttributeError(f"module 'ftpin' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
