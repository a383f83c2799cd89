"""Designing fault-tolerant arms: DH tables, Jacobian -> DH synthesis, equally fault-tolerant
and worst-case-optimal designs, spherical wrists, structure families.

The emitter that turns a :class:`DHTable` into URDF is :mod:`ftpin.io.urdf` (``ftpin.urdf``).
"""

from ftpin.design.constructions import (
    clebsch_graph,
    etf_null_space,
    paley_conference_matrix,
    pentagon_null_space,
    seidel_matrix,
)
from ftpin.design.design import Design, measure_urdf, task_for
from ftpin.design.equal_ft import equal_ft_design
from ftpin.design.errors import LineProjectionWarning, NoEqualDesignError, SingularDesignWarning
from ftpin.design.existence import (
    EqualFTExistence,
    equal_ft_existence,
    equal_ft_summary,
    existence_table,
)
from ftpin.design.family import FamilyResult, StructureGroup, structure_family
from ftpin.design.lines import line_residuals, nearest_line
from ftpin.design.realization import Realization, design_arm, realize_jacobian
from ftpin.design.symmetry import (
    apply_symmetry,
    flip_columns,
    flip_joint,
    flip_joints,
    permute_columns,
    permute_joints,
    preserved_rows,
    structure_signature,
)
from ftpin.design.synthesis import (
    KINDS,
    LINE_TOL,
    Synthesis,
    complete_jacobian,
    dh_from_jacobian,
    dh_from_lines,
    synthesize,
)
from ftpin.design.worst_case import OptimizeResult, optimize_design, optimize_null_space
from ftpin.design.wrist import (
    WRIST_MAX_MANIPULABILITY,
    WristSVD,
    isotropic_wrist_angles,
    six_joint_wrist,
    wrist_design,
    wrist_dh,
    wrist_jacobian,
    wrist_manipulability,
    wrist_svd,
)
from ftpin.dh import DHTable

__all__ = [
    "KINDS",
    "LINE_TOL",
    "WRIST_MAX_MANIPULABILITY",
    "DHTable",
    "Design",
    "EqualFTExistence",
    "FamilyResult",
    "LineProjectionWarning",
    "NoEqualDesignError",
    "OptimizeResult",
    "Realization",
    "SingularDesignWarning",
    "StructureGroup",
    "Synthesis",
    "WristSVD",
    "apply_symmetry",
    "clebsch_graph",
    "complete_jacobian",
    "design_arm",
    "dh_from_jacobian",
    "dh_from_lines",
    "equal_ft_design",
    "equal_ft_existence",
    "equal_ft_summary",
    "etf_null_space",
    "existence_table",
    "flip_columns",
    "flip_joint",
    "flip_joints",
    "isotropic_wrist_angles",
    "line_residuals",
    "measure_urdf",
    "nearest_line",
    "optimize_design",
    "optimize_null_space",
    "paley_conference_matrix",
    "pentagon_null_space",
    "permute_columns",
    "permute_joints",
    "preserved_rows",
    "realize_jacobian",
    "seidel_matrix",
    "six_joint_wrist",
    "structure_family",
    "structure_signature",
    "synthesize",
    "task_for",
    "wrist_design",
    "wrist_dh",
    "wrist_jacobian",
    "wrist_manipulability",
    "wrist_svd",
]
