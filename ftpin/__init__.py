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
    AnalysisRequest,
    ConfigurationMap,
    FailureResult,
    NotAnalysedError,
    Report,
    SampleStatistics,
    ScenarioNotAnalysedError,
    SingularReferenceWarning,
    SketchError,
    WorstCaseResult,
    analyze,
    configuration_map,
    iter_analyze,
    sample_statistics,
)
from ftpin.arm import Arm
from ftpin.dh import DHTable
from ftpin.errors import (
    CommandLineError,
    ConfigurationError,
    DesignError,
    DynamicsUnavailableError,
    FailureSetError,
    FtpinError,
    FtpinKeyError,
    FtpinWarning,
    LimitError,
    MatrixError,
    OutputExistsError,
    TaskError,
    UnknownFrameError,
    UnknownJointError,
    UnknownRobotError,
    UrdfError,
)
from ftpin.execution import ExecutionError
from ftpin.motion.errors import PlanningError, TrajectoryError
from ftpin.physics.errors import ActuatorLimitError, PhysicsError
from ftpin.robots import BUILTIN_ROBOTS, EXAMPLE_ROBOTS
from ftpin.tasks import Task

__version__ = "0.1.0"

__all__ = [
    "BUILTIN_ROBOTS",
    "EXAMPLE_ROBOTS",
    "ActuatorLimitError",
    "AnalysisRequest",
    "Arm",
    "CommandLineError",
    "ConfigurationError",
    "ConfigurationMap",
    "DHTable",
    "DesignError",
    "DynamicsUnavailableError",
    "ExecutionError",
    "FailureResult",
    "FailureSetError",
    "FtpinError",
    "FtpinKeyError",
    "FtpinWarning",
    "JointRangeError",
    "LimitError",
    "LineProjectionWarning",
    "MatrixError",
    "NoEqualDesignError",
    "NotAnalysedError",
    "OutputExistsError",
    "PhysicsError",
    "PlanarArmError",
    "PlanningError",
    "ProbabilityError",
    "Report",
    "ResolutionError",
    "SampleStatistics",
    "ScenarioNotAnalysedError",
    "ServerError",
    "SingularDesignWarning",
    "SingularReferenceWarning",
    "SketchError",
    "Task",
    "TaskError",
    "TrajectoryError",
    "UnknownFrameError",
    "UnknownJointError",
    "UnknownRobotError",
    "UrdfError",
    "VizWarning",
    "WorkspaceFileError",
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


# Errors of the units loaded on first use, exported here without loading them at import.
_LAZY_ERRORS = {
    "ServerError": "ftpin.viz.errors",
    "VizWarning": "ftpin.viz.errors",
    "LineProjectionWarning": "ftpin.design.errors",
    "NoEqualDesignError": "ftpin.design.errors",
    "SingularDesignWarning": "ftpin.design.errors",
    "JointRangeError": "ftpin.workspace.errors",
    "ResolutionError": "ftpin.workspace.errors",
    "ProbabilityError": "ftpin.workspace.errors",
    "WorkspaceFileError": "ftpin.workspace.errors",
    "PlanarArmError": "ftpin.workspace.errors",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY_ERRORS:
        value = getattr(importlib.import_module(_LAZY_ERRORS[name]), name)
        globals()[name] = value
        return value
    if name in _LAZY:
        module = importlib.import_module(_LAZY[name])
        globals()[name] = module
        return module
    raise AttributeError(f"module 'ftpin' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
