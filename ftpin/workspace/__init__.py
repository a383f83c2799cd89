"""Global fault tolerance: the failure-tolerant workspace (FTW) of any arm.

docs/theory.md §7. The pre-failure workspace W = x(A) under artificial joint
limits A ⊆ Φ, the post-failure workspaces W_k(θ) with joint k locked at θ, their
intersection (the FTW) for one or two failures, optimal artificial limits, the probability
of task completion, and a ranking of arms by FTW size::

    import ftpin
    from ftpin.workspace import failure_tolerant_workspace

    arm = ftpin.Arm.from_example("planar3r")
    ftw = failure_tolerant_workspace(arm, {"joint1": (-1.0, 1.0)}, resolution=0.02)
    print(ftw.summary())
"""

from __future__ import annotations

from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.completion import (
    CompletionMap,
    completion_probability,
    failure_probabilities,
)
from ftpin.workspace.errors import (
    JointRangeError,
    PlanarArmError,
    ProbabilityError,
    ResolutionError,
    WorkspaceFileError,
)
from ftpin.workspace.ftw import (
    METHODS,
    FailureTolerantWorkspace,
    default_resolution,
    default_task,
    failure_tolerant_workspace,
)
from ftpin.workspace.grid import POSITION_ROWS, TaskGrid, position_axes
from ftpin.workspace.joint_limits import (
    JointLimits,
    artificial_limits,
    parse_limits,
    physical_limits,
)
from ftpin.workspace.optimum import OptimalLimits, optimal_limits
from ftpin.workspace.planar import Planar3R
from ftpin.workspace.rank import FamilyArm, RankedArm, family_arms, rank_by_workspace
from ftpin.workspace.stored import StoredWorkspace, load_workspace

__all__ = [
    "METHODS",
    "POSITION_ROWS",
    "CompletionMap",
    "FailureTolerantWorkspace",
    "FamilyArm",
    "JointLimits",
    "JointRangeError",
    "KinematicChain",
    "OptimalLimits",
    "Planar3R",
    "PlanarArmError",
    "ProbabilityError",
    "RankedArm",
    "ResolutionError",
    "StoredWorkspace",
    "TaskGrid",
    "WorkspaceFileError",
    "artificial_limits",
    "completion_probability",
    "default_resolution",
    "default_task",
    "failure_probabilities",
    "failure_tolerant_workspace",
    "family_arms",
    "load_workspace",
    "optimal_limits",
    "parse_limits",
    "physical_limits",
    "position_axes",
    "rank_by_workspace",
]
