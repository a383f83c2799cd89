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
from ftpin.design.existence import (
    EqualFTExistence,
    equal_ft_existence,
    equal_ft_summary,
    existence_table,
)
from ftpin.design.family import FamilyResult, StructureGroup, structure_family
from ftpin.design.optimize import OptimizeResult, optimize_design, optimize_null_space
from ftpin.design.realization import Realization, line_residuals, realize_jacobian
from ftpin.design.realize import Design, design_arm, equal_ft_design, measure_urdf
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
    LineProjectionWarning,
    SingularDesignWarning,
    Synthesis,
    complete_jacobian,
    dh_from_jacobian,
    dh_from_lines,
    nearest_line,
    synthesize,
)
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
    "wrist_design",
    "wrist_dh",
    "wrist_jacobian",
    "wrist_manipulability",
    "wrist_svd",
]
