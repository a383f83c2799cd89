"""From a Jacobian to a manipulator: the completion of 3 x n designs and standard DH synthesis.

The columns of a spatial Jacobian are joint lines (:mod:`ftpin.design.lines`,
docs/theory.md §5). A 3 x n positional or orientational design fixes one block and is
completed column by column (dissertation (5.10)/(5.11)). Consecutive axis lines then give the
standard DH table (common normals, with the parallel and intersecting special cases), and
the table's base transform places frame 0 so that the table's Jacobian at the nominal
configuration *is* the given one, in the frame it was written in.

Tolerances:

* :data:`LINE_TOL` -- the largest Euclidean distance (in the 6-vector of a column) from an
  input column to the nearest valid joint line that is accepted; such columns are replaced by
  that nearest line (and :class:`LineProjectionWarning` says so). The dissertation's Jacobians are
  rounded to 4 decimals, which puts their columns up to about 2e-4 off; 1e-3 accepts them
  and refuses anything that is not a line.
* :data:`EXACT_TOL` -- distances below this are round-off, projected silently.
* :data:`GEOMETRY_TOL` -- axes closer than this to parallel (|sin| [-]) or to intersecting
  (distance [m]) are treated as parallel or intersecting.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import check_int, float_array, positive_float
from ftpin.design.errors import LineProjectionWarning, SingularDesignWarning
from ftpin.design.lines import design_matrix, joint_lines, perpendicular
from ftpin.dh import DHTable, check_convention, check_joint_types
from ftpin.errors import DesignError
from ftpin.indices import SINGULAR_RTOL
from ftpin.tasks import task_rows

__all__ = [
    "EXACT_TOL",
    "GEOMETRY_TOL",
    "KINDS",
    "LINE_TOL",
    "Synthesis",
    "complete_design",
    "complete_jacobian",
    "dh_from_jacobian",
    "dh_from_lines",
    "synthesize",
    "table_from_lines",
]

FloatArray = NDArray[np.float64]

LINE_TOL: float = 1e-3
"""Largest accepted distance of an input column from the nearest joint line."""

EXACT_TOL: float = 1e-10
"""Distances below this are round-off and projected without a warning."""

GEOMETRY_TOL: float = 1e-9
"""Parallel / intersecting decisions between consecutive axes."""

KINDS: dict[str, tuple[int, ...]] = {
    kind: task_rows(kind) for kind in ("spatial", "position", "orientation")
}
"""Design kinds and the rows of the spatial Jacobian the design fixes (:mod:`ftpin.tasks`)."""


@dataclass(frozen=True, eq=False)
class Synthesis:
    """Result of :func:`synthesize`.

    Attributes:
        table: The standard DH table (its base places frame 0 in the design frame).
        q_nominal: (n,) nominal joint values [rad, m] at which the table has ``jacobian``.
        jacobian: (6, n) the spatial Jacobian the table realises (completed, projected).
        kind: ``"spatial"``, ``"position"`` or ``"orientation"``.
        task_rows: The rows of ``jacobian`` that are the design (``KINDS[kind]``).
        joint_types: ``R``/``P`` per joint.
        projection: (n,) distance of each input column from the line that replaced it.
        rank: Rank of the design rows (tolerance ``SINGULAR_RTOL`` relative to sigma_max).
        singular: True when rank < number of design rows.
    """

    table: DHTable
    q_nominal: FloatArray
    jacobian: FloatArray
    kind: str
    task_rows: tuple[int, ...]
    joint_types: str
    projection: FloatArray
    rank: int
    singular: bool

    @property
    def max_projection(self) -> float:
        """Largest column projection distance."""
        return float(np.max(self.projection)) if self.projection.size else 0.0


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v)


# ---------------------------------------------------------------------- completion
def complete_jacobian(
    J: ArrayLike,
    kind: str,
    *,
    complement: ArrayLike | str | None = None,
    joint_types: str | None = None,
) -> FloatArray:
    """Complete a 3 x n positional or orientational design to a 6 x n spatial Jacobian.

    Any completion with valid lines keeps the design's fault tolerance (its rows are kept).

    * ``kind="orientation"`` (design = axes z_i): the moments m_i complete it. Default
      ``complement=None`` or ``"wrist"``: m_i = 0, every axis through the tool point (a
      spherical wrist, as dissertation Tables 7.1/7.2); ``"unit"``: unit moments
      ``m_i = z_i x e_k / |z_i x e_k|``, e_k the coordinate axis least aligned with z_i (axes
      at 1 m from the tool point).
    * ``kind="position"`` (design = moments m_i = linear velocities): the axes complete it.
      Default: ``z_i = m_i x e_k / |m_i x e_k|`` (unit, perpendicular to m_i), e_k least
      aligned with m_i. Prismatic joints (``joint_types``) take z_i = m_i, angular part 0.
    * ``complement`` as a (3, n) array gives the other block explicitly; it is checked
      (columns must make valid lines) by the caller's projection.

    Args:
        J: (3, n) design rows.
        kind: ``"position"`` or ``"orientation"`` (``"spatial"`` returns J unchanged).
        complement: ``None``, ``"wrist"``, ``"unit"`` or a (3, n) array.
        joint_types: Optional R/P letters (only positional designs can have P joints).

    Returns:
        (6, n) spatial Jacobian (rows vx vy vz wx wy wz).

    Raises:
        DesignError: Not a finite matrix of the kind's rows, ``joint_types`` not n letters
            R/P, or a bad complement.
    """
    return _completed(J, kind, complement, joint_types)[2]


def _completed(
    J: ArrayLike,
    kind: str,
    complement: ArrayLike | str | None,
    joint_types: str | None,
    hint: str = "",
) -> tuple[str, str | None, FloatArray]:
    """(kind, the checked joint types or None, the 6 x n completion) of a design (see
    :func:`complete_jacobian`); ``hint`` joins the message of a matrix with the wrong rows."""
    k = str(kind).strip().lower()
    if k not in KINDS:
        raise DesignError(f"unknown design kind {kind!r}; valid: {', '.join(KINDS)}")
    A = design_matrix(J, f"a {k} design Jacobian", len(KINDS[k]), hint)
    joints = "the design Jacobian's number of columns (joints)"  # bounded as a URDF's joints
    n = check_int(A.shape[1], joints, 1, limit="MAX_URDF_JOINTS")
    given = None if joint_types is None else check_joint_types(str(joint_types), n)
    types = given or "R" * n
    return k, given, complete_design(A, k, *_completion(k, complement, types, n), types)


def _completion(
    k: str, complement: ArrayLike | str | None, types: str, n: int
) -> tuple[str, FloatArray | None]:
    """The checked completion of a ``k`` design of n joints: (mode, explicit (3, n) block)."""
    if k == "spatial":
        if complement is not None:
            raise DesignError(
                "a spatial (6 x n) design is complete: a complement completes a 3 x n "
                "position or orientation design (kind='position' or 'orientation')"
            )
        return "spatial", None
    if k == "orientation" and "P" in types:
        raise DesignError(
            "an orientational design has only revolute joints (a prismatic "
            "joint does not rotate the tool); drop joint_types or use 'R'"
        )
    if not isinstance(complement, str):
        mode = "wrist" if k == "orientation" else "unit"
        if complement is None:
            return mode, None
        C = design_matrix(complement, "complement", 3)
        if C.shape[1] != n:
            raise DesignError(
                f"complement has shape {C.shape}; a 3 x {n} design needs a (3, {n}) complement"
            )
        return mode, C
    mode = complement.strip().lower()
    valid = ("wrist", "unit") if k == "orientation" else ("unit",)
    if mode not in valid:
        raise DesignError(
            f"unknown complement {complement!r} for a {k} design; valid: "
            f"{', '.join(valid)} or a 3 x n array"
        )
    return mode, None


def complete_design(
    A: FloatArray, k: str, mode: str, C: FloatArray | None, types: str
) -> FloatArray:
    """The 6 x n completion of a checked ``k`` design A (see :func:`complete_jacobian`).

    Args:
        A: (3, n) or (6, n) finite design rows, n >= 1.
        k: ``"spatial"``, ``"position"`` or ``"orientation"``.
        mode: ``"unit"`` (perpendicular unit vectors) or ``"wrist"`` (zero moments).
        C: An explicit (3, n) other block, or None.
        types: R/P per column.
    """
    if k == "spatial":
        return A.copy()
    out = np.zeros((6, A.shape[1]))
    design, other = (slice(3, 6), slice(0, 3)) if k == "orientation" else (slice(0, 3), slice(3, 6))
    out[design] = A
    for j, t in enumerate(types):
        if C is not None:
            out[other, j] = 0.0 if t == "P" else C[:, j]
        elif t == "R" and mode == "unit" and (k == "position" or np.linalg.norm(A[:, j]) > 0):
            out[other, j] = perpendicular(A[:, j])
    return out


# ---------------------------------------------------------------------- DH from lines
def _foot_points(
    p1: FloatArray, z1: FloatArray, p2: FloatArray, z2: FloatArray
) -> tuple[FloatArray, FloatArray] | None:
    """Feet of the common normal of two non-parallel lines, or None when parallel."""
    c = np.cross(z1, z2)
    s2 = float(c @ c)
    if s2 <= GEOMETRY_TOL**2:
        return None
    r = p2 - p1
    t1 = float(np.cross(r, z2) @ c) / s2
    t2 = float(np.cross(r, z1) @ c) / s2
    return p1 + t1 * z1, p2 + t2 * z2


def _anchors(axes: FloatArray, moments: FloatArray, types: str) -> FloatArray:
    """A point on every joint line; prismatic lines are free and are placed through a
    point of the previous line (the first, through the next revolute line's point)."""
    n = axes.shape[1]
    pts = np.zeros((3, n))
    for j, t in enumerate(types):
        if t == "R":
            pts[:, j] = np.cross(axes[:, j], moments[:, j])  # foot of the tool point
    for j, t in enumerate(types):
        if t == "P":  # joint 1: the first revolute line's point (all zero when there is none)
            pts[:, j] = pts[:, j - 1 if j > 0 else types.find("R")]
    return pts


def table_from_lines(
    lines: FloatArray, types: str, *, origin: str = "tool", name: str = "ftpin_arm"
) -> DHTable:
    """Standard DH table of exact joint lines (6 x n, tool point at the origin), any n >= 1.

    Args:
        lines: (6, n) exact joint lines (revolute (m; z), prismatic (z; 0)), rows vx..wz.
        types: R/P letters, one per column.
        origin: As :func:`dh_from_lines`.
        name: Robot name of the table.

    Revolute lines pass through the foot of the tool point z x m, prismatic ones through a
    neighbour's point (:func:`_anchors`); the table follows as in :func:`dh_from_lines`.
    """
    return _line_table(lines, types, _origin(origin), name)


def _line_table(lines: FloatArray, types: str, origin: str, name: str) -> DHTable:
    axes = np.where(np.array([t == "R" for t in types])[None, :], lines[3:], lines[:3])
    return _dh_table(axes, _anchors(axes, lines[:3], types), types, np.zeros(3), origin, name)


def dh_from_lines(
    axes: ArrayLike,
    points: ArrayLike,
    joint_types: str,
    *,
    tool_point: ArrayLike = (0.0, 0.0, 0.0),
    origin: str = "tool",
    name: str = "ftpin_arm",
) -> DHTable:
    """Standard DH table of the joint lines (z_i through p_i) with the tool at tool_point.

    Frames (standard DH): z_{i-1} = axis i; O_i (i < n) is the foot on axis i+1 of the
    common normal of axes i and i+1 and x_i points from axis i to axis i+1 along it
    (a_i >= 0). Special cases: intersecting axes, ``x_i = z_{i-1} x z_i / |.|``; parallel axes,
    the normal through O_{i-1} (d_i = 0); coincident axes, x_i = x_{i-1}. The last frame's
    origin is the tool point with x_n from axis n to it (a_n its distance from axis n),
    alpha_n = 0. Frame 0 sits on axis 1 at the foot of normal 1 with x_0 = x_1
    (theta_1 = d_1 = 0 at the nominal configuration, as in the dissertation's tables). Then
    theta_i = atan2((x_{i-1} x x_i) . z_{i-1}, x_{i-1} . x_i),
    d_i = (O_i - O_{i-1}) . z_{i-1}, a_i = (O_i - O_{i-1}) . x_i,
    alpha_i = atan2((z_{i-1} x z_i) . x_i, z_{i-1} . z_i).

    Args:
        axes: (3, n) unit joint directions (world).
        points: (3, n) a point of each joint line [m].
        joint_types: R/P letters.
        tool_point: (3,) tool point [m] in the same frame.
        origin: ``"tool"`` keeps the frame as given (the table's base is frame 0's pose in
            it); ``"base"`` shifts the world so frame 0's origin is the world origin (the
            same orientation, so the same LOCAL_WORLD_ALIGNED Jacobian).
        name: Robot name.

    Returns:
        A standard :class:`DHTable`; its ``theta``/``d`` are the nominal joint values.
    """
    Z = design_matrix(axes, "axes", 3)
    P = design_matrix(points, "points", 3)
    tp = float_array(tool_point, "tool_point")
    if Z.shape[1] == 0 or P.shape != Z.shape:
        raise DesignError(
            f"axes and points must both have shape (3, n), n >= 1; got {Z.shape}, {P.shape}"
        )
    if tp.shape != (3,) or not np.all(np.isfinite(tp)):
        raise DesignError(f"tool_point must be a finite 3-vector; got {tp!r:.80}")
    zero = np.flatnonzero(np.linalg.norm(Z, axis=0) == 0.0)
    if zero.size:
        raise DesignError(f"joint {zero[0] + 1} has a zero axis; every axis needs a direction")
    types = check_joint_types(joint_types, Z.shape[1])
    return _dh_table(Z, P, types, tp, _origin(origin), name)


def _origin(origin: str) -> str:
    if origin not in ("tool", "base"):
        raise DesignError(f"unknown origin {origin!r}; valid: tool, base")
    return origin


def _dh_table(
    Z: FloatArray, P: FloatArray, joint_types: str, tp: FloatArray, origin: str, name: str
) -> DHTable:
    """:func:`dh_from_lines` of checked lines (3 x n nonzero axes Z through points P)."""
    n = Z.shape[1]
    z = [_unit(Z[:, i]) for i in range(n)]
    z.append(z[-1])  # z_n = z_{n-1} (alpha_n = 0)
    origins, xs, foot_on_prev = np.zeros((3, n + 1, 3))  # O_i, x_i, the foot of normal i on axis i
    # normals i = 1..n-1 between axis i (z[i-1], P[:, i-1]) and axis i+1 (z[i], P[:, i])
    for i in range(1, n):
        p1, z1, p2, z2 = P[:, i - 1], z[i - 1], P[:, i], z[i]
        feet = _foot_points(p1, z1, p2, z2)
        if feet is not None:
            f1, f2 = feet
            r = f2 - f1
            if np.linalg.norm(r) > GEOMETRY_TOL:
                x = _unit(r - (r @ z1) * z1 - (r @ z2) * z2)
            else:
                x = _unit(np.cross(z1, z2))
                f2 = f1 = 0.5 * (f1 + f2)
        else:
            # parallel: the normal through the previous origin (a point of axis i)
            f1 = p1 + (((origins[i - 1] if i > 1 else p1) - p1) @ z1) * z1
            f2 = p2 + ((f1 - p2) @ z2) * z2
            r = f2 - f1
            r = r - (r @ z1) * z1
            if np.linalg.norm(r) > GEOMETRY_TOL:
                x = _unit(r)
            else:  # coincident lines
                x = xs[i - 1] if i > 1 else perpendicular(z1)
                f2 = f1
        origins[i], xs[i], foot_on_prev[i] = f2, x, f1
    # tool frame
    pl, zl = P[:, n - 1], z[n - 1]
    foot = pl + ((tp - pl) @ zl) * zl
    r = tp - foot
    if np.linalg.norm(r) > GEOMETRY_TOL:
        xs[n] = _unit(r - (r @ zl) * zl)
    else:
        xs[n] = xs[n - 1] if n > 1 else perpendicular(zl)
    origins[n], foot_on_prev[n] = tp, foot
    # frame 0 on axis 1 at the foot of normal 1, x_0 = x_1
    xs[0], origins[0] = xs[1], foot_on_prev[1]
    alpha, a, theta, d = [], [], [], []
    for i in range(1, n + 1):
        zp, xp, op = z[i - 1], xs[i - 1], origins[i - 1]
        zi, xi, oi = z[i], xs[i], origins[i]
        theta.append(math.atan2(float(np.cross(xp, xi) @ zp), float(xp @ xi)))
        d.append(float((oi - op) @ zp))
        a.append(max(float((oi - op) @ xi), 0.0))
        alpha.append(math.atan2(float(np.cross(zp, zi) @ xi), float(zp @ zi)))
    base, tool = np.eye(4), np.eye(4)
    base[:3, :3] = np.column_stack([xs[0], np.cross(z[0], xs[0]), z[0]])
    base[:3, 3] = 0.0 if origin == "base" else origins[0]
    # tool orientation: keep the design frame's axes for the tool frame (frame n transposed)
    tool[:3, :3] = np.array([xs[n], np.cross(z[n], xs[n]), z[n]])
    return DHTable.standard(
        alpha=alpha, a=a, theta=theta, d=d, joint_types=joint_types, base=base, tool=tool, name=name
    )


# ---------------------------------------------------------------------- entry points
def synthesize(
    J: ArrayLike,
    *,
    kind: str = "spatial",
    complement: ArrayLike | str | None = None,
    joint_types: str | None = None,
    tol: float = LINE_TOL,
    allow_singular: bool = False,
    origin: str = "tool",
    name: str = "ftpin_arm",
    convention: str = "standard",
) -> Synthesis:
    """Standard DH table realising a design Jacobian at its nominal configuration.

    Columns of the completed 6 x n Jacobian are read as joint lines (docs/theory.md §5): revolute
    (m; z) with ``|z| = 1`` and m . z = 0, prismatic (z; 0). Columns off a line by at most
    ``tol`` (Euclidean, see :func:`ftpin.design.lines.nearest_line`) are replaced by the
    nearest line, with a :class:`LineProjectionWarning` when the distance exceeds
    :data:`EXACT_TOL`. The DH table follows from the lines (:func:`dh_from_lines`).

    Args:
        J: (6, n) spatial or (3, n) positional / orientational design Jacobian.
        kind: ``"spatial"``, ``"position"`` or ``"orientation"``.
        complement: Completion of a 3 x n design (see :func:`complete_jacobian`).
        joint_types: R/P letters; default detected per column (spatial) or all R.
        tol: Largest accepted distance of a column from a joint line.
        allow_singular: Emit a rank-deficient design (with :class:`SingularDesignWarning`)
            instead of refusing it.
        origin: ``"tool"`` (world = design frame, tool point at the origin) or ``"base"``.
        name: Robot name.
        convention: ``"standard"`` (default, the synthesis) or ``"modified"`` (the same arm
            rewritten with :meth:`DHTable.to_convention`).

    Raises:
        DesignError: Wrong shape, non-finite values, n < task rows, a column that is not a
            line within tol, a singular design (unless allowed), unknown kind/joint type or
            convention.
    """
    origin = _origin(origin)
    convention = check_convention(convention)
    hint = "; for a 3 x n design pass kind='position' or kind='orientation'"
    k, given, full = _completed(J, kind, complement, joint_types, hint)
    rows, (m, n) = KINDS[k], (len(KINDS[k]), full.shape[1])
    if n < m:
        raise DesignError(
            f"the design has {n} joints but the {k} task has {m} rows; a "
            f"manipulator needs at least as many joints as task rows"
        )
    tol = positive_float(tol, "tol", zero=True)
    types, lines, dist = joint_lines(full, given, tol, k)
    s = np.linalg.svd(lines[list(rows)], compute_uv=False)
    rank = int(np.sum(s > SINGULAR_RTOL * s[0])) if s.size and s[0] > 0 else 0
    singular = rank < m
    if singular and not allow_singular:
        raise DesignError(
            f"the {k} design Jacobian is singular (rank {rank} < {m}, tolerance "
            f"{SINGULAR_RTOL:g} x sigma_max), so the arm would be singular at its nominal "
            f"configuration; pass allow_singular=True (CLI: --allow-singular) to emit it anyway"
        )
    if singular:
        warnings.warn(
            f"the {k} design Jacobian is singular (rank {rank} < {m})",
            SingularDesignWarning,
            stacklevel=2,
        )
    if np.max(dist) > EXACT_TOL:
        worst = int(np.argmax(dist))
        warnings.warn(
            f"design Jacobian columns projected onto the nearest joint lines (largest "
            f"distance {dist[worst]:.2e}, column {worst + 1}; tolerance {tol:g})",
            LineProjectionWarning,
            stacklevel=2,
        )
    table = _line_table(lines, types, origin, name).to_convention(convention)
    q_nominal = table.q_nominal
    for arr in (q_nominal, lines, dist):
        arr.flags.writeable = False
    return Synthesis(table, q_nominal, lines, k, rows, types, dist, rank, singular)


def dh_from_jacobian(J: ArrayLike, **options: Any) -> tuple[DHTable, FloatArray]:
    """Standard DH table and nominal joint values of a design Jacobian.

    ``table.jacobian(q_nominal)`` equals the (completed, projected) design Jacobian; emitted
    with :func:`ftpin.io.urdf.emit.from_dh`, Pinocchio's ``LOCAL_WORLD_ALIGNED`` tool Jacobian
    at ``q_nominal`` equals it too. ``options`` and the checks are those of
    :func:`synthesize`; this returns ``(synthesis.table, synthesis.q_nominal)``.
    """
    s = synthesize(J, **options)
    return s.table, s.q_nominal.copy()
