"""Column symmetries of a design Jacobian and what they do to the DH table (dissertation sec. 5.4).

Relative manipulabilities depend only on the null space of J, and negating or permuting
columns maps null(J) to the null space of the new matrix by the same sign change or
permutation (docs/theory.md §5). So:

* **Negating column j** (reversing joint j's axis) gives the *same* manipulator: in the
  standard convention alpha_{j-1} and alpha_j shift by 180 deg, theta_j and d_j change sign
  (dissertation: Table 5.6 -> Table 5.8 for column 4 of (5.15)), and the joint's offset and limits
  change sign. For the first joint there is no alpha_0: the base turns 180 deg about x_0.
  In the modified convention alpha_{j-1} (row j) and alpha_j (row j+1, or the tool for the
  last joint) shift by 180 deg.
* **Permuting columns** gives a different manipulator with the same fault tolerance (every
  rho_S maps to rho of the permuted set). Standard DH row k depends on axes k-1, k, k+1 (and
  the tool for the last row), so a row whose new neighbours are its old neighbours, in order,
  is unchanged (dissertation: "a run j, j+1, ..., k kept in order keeps the link parameters of
  j+1 .. k-1"; Tables 5.6 -> 5.7). :func:`preserved_rows` lists them.

All joint indices are 0-based.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import check_int, permutation_and_signs
from ftpin.design.lines import design_matrix
from ftpin.design.synthesis import dh_from_jacobian, table_from_lines
from ftpin.dh import DHTable, rot_x
from ftpin.errors import DesignError
from ftpin.indices import is_singular

__all__ = [
    "apply_symmetry",
    "flip_columns",
    "flip_joint",
    "flip_joints",
    "permute_columns",
    "permute_joints",
    "preserved_rows",
    "structure_signature",
]

FloatArray = NDArray[np.float64]


def _wrap(angle: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    w = math.remainder(angle, 2.0 * math.pi)
    return math.pi if w == -math.pi else w


def _order(order: Sequence[int], n: int) -> list[int]:
    return permutation_and_signs(order, None, n, what="order")[0].tolist()


def _joint(j: int, n: int) -> int:
    return check_int(j, "joint index (0-based)", 0, maximum=n - 1)


def flip_columns(J: ArrayLike, columns: Iterable[int]) -> FloatArray:
    """J with the given (0-based) columns negated."""
    A = design_matrix(J, "the Jacobian")
    for j in columns:
        A[:, _joint(j, A.shape[1])] *= -1.0
    return A


def permute_columns(J: ArrayLike, order: Sequence[int]) -> FloatArray:
    """J with columns reordered: new column k is old column ``order[k]``."""
    A = design_matrix(J, "the Jacobian")
    return A[:, _order(order, A.shape[1])]


def _table(table: object) -> DHTable:
    """``table``, checked to be a :class:`DHTable`."""
    if not isinstance(table, DHTable):
        raise DesignError(
            f"expected a DHTable (the arm's DH table); got {table!r:.80} of type "
            f"{type(table).__name__}"
        )
    return table


def flip_joint(table: DHTable, joint: int) -> DHTable:
    """The same manipulator with joint ``joint``'s axis reversed (its Jacobian column negated).

    Standard: alpha_{j-1} += pi (j = 0: base <- base Rx(pi)), alpha_j += pi,
    theta_j -> -theta_j, d_j -> -d_j. Modified: alpha of rows j and j+1 += pi (last joint:
    tool <- Rx(pi) tool), theta_j, d_j negated. In both, offset_j -> -offset_j and the limits
    become (-upper_j, -lower_j), so q_j -> -q_j. ``jacobian(q)`` of the result equals the
    original's with column j negated, at q with q_j negated.
    """
    n = _table(table).n
    j = _joint(joint, n)
    al = list(table.alpha)
    base, tool = table.base_matrix, table.tool_matrix
    first = j - 1 if table.convention == "standard" else j  # the twists about joint j's axis
    for i in (first, first + 1):
        if i < 0:
            base = base @ rot_x(math.pi)
        elif i == n:
            tool = rot_x(math.pi) @ tool
        else:
            al[i] = _wrap(al[i] + math.pi)
    negated = {k: list(getattr(table, k)) for k in ("theta", "d", "offset")}
    for column in negated.values():
        column[j] = -column[j]
    lower, upper = list(table.lower), list(table.upper)
    lower[j], upper[j] = -table.upper[j], -table.lower[j]
    return table.replace(alpha=al, lower=lower, upper=upper, base=base, tool=tool, **negated)


def flip_joints(table: DHTable, joints: Iterable[int]) -> DHTable:
    """:func:`flip_joint` for several joints."""
    for j in joints:
        table = flip_joint(table, j)
    return table


def permute_joints(table: DHTable, order: Sequence[int], **synthesis: Any) -> DHTable:
    """The manipulator whose nominal Jacobian has the table's columns in ``order``.

    New column k is the old column ``order[k]`` of ``table.jacobian()`` at the nominal
    configuration; the DH table is synthesised again (standard convention) from those joint
    lines: with :func:`ftpin.design.synthesis.dh_from_jacobian` when the 6 x n Jacobian has
    full rank (``synthesis`` keywords are passed on), else -- arms with fewer than six joints,
    or singular at the nominal configuration (a planar arm) -- straight from the lines
    with :func:`ftpin.design.synthesis.dh_from_lines` (revolute line through z x v, the
    tool point at the origin; ``name``, ``origin`` and ``convention`` are honoured). Same
    fault tolerance (rho_S of the new arm = rho of the permuted set of the old one).
    """
    order_ = _order(order, _table(table).n)
    J = table.jacobian()[:, order_]
    types = "".join(table.joint_types[k] for k in order_)
    synthesis.setdefault("name", table.name)
    if not is_singular(J):  # rank 6 (a 6 x n Jacobian with n < 6 is singular)
        new, _ = dh_from_jacobian(J, joint_types=types, **synthesis)
    else:  # rank < 6: exact lines, no design rows to check
        new = table_from_lines(
            J, types, origin=str(synthesis.get("origin", "tool")), name=str(synthesis["name"])
        )
        new = new.to_convention(str(synthesis.get("convention", "standard")))
    if table.mass is not None:
        new = new.replace(mass=tuple(table.mass[k] for k in order_))
    return new


def preserved_rows(order: Sequence[int]) -> tuple[tuple[int, int], ...]:
    """Standard DH rows a column permutation leaves unchanged (dissertation sec. 5.4).

    Row k (0-based) of the synthesised table depends on axes k-1, k, k+1 (the base for
    k = 0, where theta_1 = d_1 = 0 by construction, and the tool point for the last row). It
    is unchanged when new column k is old column o and its neighbours are o-1 and o+1 in
    order (or the base / tool at both ends). Exact for consecutive axes that are not parallel;
    the parallel special case places a normal through the previous origin, which carries
    the dependence further back.

    Returns:
        Pairs (new row, old row), 0-based.
    """
    n = len(order)
    order_ = _order(order, n)
    out = []
    for k, o in enumerate(order_):
        left = (k == 0 and o == 0) or (k > 0 and o > 0 and order_[k - 1] == o - 1)
        right = (k == n - 1 and o == n - 1) or (k < n - 1 and o < n - 1 and order_[k + 1] == o + 1)
        if left and right:
            out.append((k, o))
    return tuple(out)


def apply_symmetry(
    table: DHTable, order: Sequence[int] | None = None, flips: Iterable[int] = (), **synthesis: Any
) -> DHTable:
    """The arm whose nominal Jacobian is ``table``'s with columns reordered, then negated.

    New column k is old column ``order[k]`` (default: the same order), then the new columns
    in ``flips`` are negated (:func:`flip_joint`, the same structure). Same fault tolerance
    as ``table`` for the correspondingly permuted failure sets.
    """
    out = table if order is None else permute_joints(table, order, **synthesis)
    return flip_joints(out, flips)


def structure_signature(
    table: DHTable, *, decimals: int = 9
) -> tuple[str, str, tuple[tuple[float, ...], ...]]:
    """A key of the table that is unchanged by :func:`flip_joint` on any joint.

    ``(convention, joint_types, rows)`` with, per row, a_i, alpha_i mod pi (a flip of joint i
    or i+1 shifts alpha_i by pi) and (theta_i, d_i) up to a common sign (a flip of joint i
    negates both), rounded to ``decimals`` (0..12). Base and tool are not part of it. Tables with
    equal signatures describe the same links up to reversed joint axes; use it to group the
    members of a column-symmetry family (e.g. the dissertation's Tables 5.6 and 5.8).
    """
    _table(table)
    decimals = check_int(decimals, "decimals", 0, maximum=12)  # as the structure family's
    eps = 10.0**-decimals
    rows = []
    for i in range(table.n):
        al = math.remainder(table.alpha[i], math.pi)
        if math.isclose(abs(al), math.pi / 2, abs_tol=eps):
            al = math.pi / 2
        th, d = _wrap(table.theta[i]), table.d[i]
        th_is_own_negative = abs(th) <= eps or abs(abs(th) - math.pi) <= eps
        if not th_is_own_negative:
            sign = 1.0 if th > 0 else -1.0
        else:
            sign = -1.0 if d < -eps else 1.0
            th = 0.0 if abs(th) <= eps else math.pi
        key = (table.a[i], al, sign * th, sign * d)
        rows.append(tuple(round(float(x), decimals) + 0.0 for x in key))
    return table.convention, table.joint_types, tuple(rows)
