"""Joint lines: the columns of a spatial Jacobian as Plücker lines (docs/theory.md §5).

A spatial Jacobian column (rows vx vy vz wx wy wz, tool point as origin, world axes) of a
revolute joint is the Plücker line of the joint axis, (m_i; z_i) with |z_i| = 1 and
m_i = p_i x z_i, so m_i . z_i = 0; a prismatic joint's column is (z_i; 0) with |z_i| = 1.
This module checks design matrices, measures how far columns are from such lines and finds
the nearest line; :mod:`ftpin.design.synthesis` turns lines into DH tables.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import float_array
from ftpin.dh import check_joint_types
from ftpin.errors import DesignError

__all__ = ["design_matrix", "joint_lines", "line_residuals", "nearest_line", "perpendicular"]

FloatArray = NDArray[np.float64]


def design_matrix(value: object, what: str, rows: int | None = None, hint: str = "") -> FloatArray:
    """``value`` as a finite 2-D float array (a copy), one column per joint.

    Args:
        value: The matrix.
        what: What it is, for the messages (e.g. ``"a spatial Jacobian"``).
        rows: The number of rows it must have, or None for any.
        hint: Added to the message of a 2-D matrix with the wrong number of rows.

    Raises:
        DesignError: Not numbers, not 2-D (or not ``rows`` rows), or a NaN / inf entry.
    """
    A = np.array(float_array(value, what))
    if A.ndim != 2 or (rows is not None and A.shape[0] != rows):
        shape = (
            "is 2-D (rows x joints)" if rows is None else f"has {rows} rows (one column per joint)"
        )
        raise DesignError(f"{what} {shape}; got shape {A.shape}{hint * (A.ndim == 2)}")
    if not np.all(np.isfinite(A)):
        i, j = np.argwhere(~np.isfinite(A))[0]
        raise DesignError(
            f"{what} has non-finite entries: entry ({i + 1}, {j + 1}) is {A[i, j]}; all "
            "entries must be finite"
        )
    return A


def line_residuals(J: ArrayLike, joint_types: str | None = None) -> FloatArray:
    """Per-column violation of the joint-line conditions of a 6 x n spatial Jacobian.

    Revolute: ``max(| |z|^2 - 1 |, |m . z|)``; prismatic: ``max(|z_ang|, | |v|^2 - 1 |)``.

    Raises:
        DesignError: Not a finite 6 x n matrix, or ``joint_types`` not n letters R/P.
    """
    A = design_matrix(J, "a spatial Jacobian", 6)
    n = A.shape[1]
    prismatic = np.array([t == "P" for t in check_joint_types(joint_types or "R" * n, n)])
    v, w = A[:3], A[3:]
    revolute = np.maximum(np.abs((w * w).sum(axis=0) - 1), np.abs((v * w).sum(axis=0)))
    sliding = np.maximum(np.abs(w).max(axis=0), np.abs((v * v).sum(axis=0) - 1))
    return np.where(prismatic, sliding, revolute)


def perpendicular(v: FloatArray) -> FloatArray:
    """A deterministic unit vector perpendicular to v: v x e_k, e_k least aligned with v
    (e_z when |v| < 1e-12, where every direction is perpendicular).

    Args:
        v: (3,) any vector.
    """
    if np.linalg.norm(v) < 1e-12:
        return np.array([0.0, 0.0, 1.0])
    e = np.zeros(3)
    e[int(np.argmin(np.abs(v)))] = 1.0
    c = np.cross(v, e)
    return c / np.linalg.norm(c)


def nearest_line(moment: ArrayLike, axis: ArrayLike) -> tuple[FloatArray, FloatArray, float]:
    """The Plücker line (m', z') nearest to (m, z): ``|z'| = 1``, ``m' . z' = 0``.

    Minimises ``|m' - m|^2 + |z' - z|^2``. For fixed z' the best m' is m - (m . z') z', leaving
    min over unit z' of z'^T (m m^T) z' - 2 z . z'; its stationary points are
    z' = (m m^T + mu I)^-1 z with mu >= 0 solving ``|z'| = 1`` (the secular equation, solved
    by bisection to machine precision).

    Args:
        moment: (3,) m [m].
        axis: (3,) z [-].

    Returns:
        (m', z', distance).

    Raises:
        DesignError: m or z not a finite 3-vector, or z = 0 (no direction to project to).
    """
    m, z = float_array(moment, "moment"), float_array(axis, "axis")
    if m.shape != (3,) or z.shape != (3,):
        raise DesignError(f"a line's moment and axis are 3-vectors; got {m.shape}, {z.shape}")
    if not (np.all(np.isfinite(m)) and np.all(np.isfinite(z))):
        raise DesignError("a line's moment and axis must be finite")
    if np.linalg.norm(z) == 0.0:
        raise DesignError("a zero axis has no nearest joint line")
    return _nearest(m, z)


def _nearest(m: FloatArray, z: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """:func:`nearest_line` of a checked finite (m, z), z != 0."""
    mm = float(m @ m)
    if mm == 0.0:
        zp = z / np.linalg.norm(z)
        return np.zeros(3), zp, float(np.linalg.norm(zp - z))
    mh = m / math.sqrt(mm)
    b_m = float(z @ mh)
    b_perp = z - b_m * mh
    bp = float(np.linalg.norm(b_perp))
    if bp < 1e-300:  # z parallel to m: z' must leave the m direction; the closest perpendicular
        zp = perpendicular(m)
    else:

        def norm2(mu: float) -> float:
            return (bp / mu) ** 2 + (b_m / (mm + mu)) ** 2 if mu > 0 else math.inf

        lo, hi = 0.0, max(1.0, bp + abs(b_m))
        while norm2(hi) > 1.0:
            hi *= 2.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            lo, hi = (mid, hi) if norm2(mid) > 1.0 else (lo, mid)
        zp = b_perp / hi + (b_m / (mm + hi)) * mh
        zp = zp / np.linalg.norm(zp)
    mp = m - (m @ zp) * zp
    return mp, zp, float(math.sqrt(np.sum((mp - m) ** 2) + np.sum((zp - z) ** 2)))


def joint_lines(
    J: FloatArray, types: str | None, tol: float, kind: str = "spatial"
) -> tuple[str, FloatArray, FloatArray]:
    """The joint lines that replace the columns of a checked, finite 6 x n matrix.

    ``kind="spatial"``: the nearest line (:func:`nearest_line`); joint types not given are
    read from the columns (an angular part: revolute; none and a unit linear part:
    prismatic). For a completed 3 x n design the design block is changed as little as the line
    condition needs and the completion absorbs the rest: ``"orientation"`` normalises the
    axis z and removes the axis component from the moment; ``"position"`` keeps the moment and
    makes the axis a unit vector perpendicular to it. Types not given are then all ``R``.

    Returns:
        (types, lines, distances): the R/P letters, (6, n) lines, (n,) column distances.

    Raises:
        DesignError: A column that is no joint line within ``tol`` (Euclidean distance).
    """
    n = J.shape[1]
    if not types:
        types = (
            "".join(_joint_type(J[:, j], tol, j) for j in range(n))
            if kind == "spatial"
            else "R" * n
        )
    out = np.empty_like(J)
    for j, t in enumerate(types):
        col = J[:, j]
        m, z = col[:3], col[3:]
        if np.linalg.norm(z if t == "R" else m) == 0.0:
            raise DesignError(f"Jacobian column {j + 1}: " + _ZERO_AXIS[t])
        if t == "P":
            mp, zp = m / np.linalg.norm(m), np.zeros(3)
        elif kind == "orientation":
            nz = float(np.linalg.norm(z))
            zp = z.copy() if abs(nz - 1.0) <= 4e-16 else z / nz  # the design, kept
            mp = m - (m @ zp) * zp
        elif kind == "position":
            mm = float(m @ m)
            zr = z - (z @ m) / mm * m if mm > 0 else z
            if np.linalg.norm(zr) <= 1e-12 * max(1.0, float(np.linalg.norm(z))):
                raise DesignError(
                    f"column {j + 1}: the completing axis is parallel to the design's "
                    f"linear velocity; a revolute axis must be perpendicular to it"
                )
            mp, zp = m.copy(), zr / np.linalg.norm(zr)
        else:
            mp, zp, _ = _nearest(m, z)
        out[:3, j], out[3:, j] = mp, zp
    dist = np.linalg.norm(out - J, axis=0)
    for j in np.flatnonzero(dist > tol)[:1]:
        t, col = types[j], J[:, j]
        what = "|z| = 1 and m . z = 0" if t == "R" else "unit direction and zero angular part"
        raise DesignError(
            f"Jacobian column {j + 1} ({'revolute' if t == 'R' else 'prismatic'}) is "
            f"{dist[j]:.3g} away from the nearest joint line ({what}); at most tol = {tol:g} "
            f"is accepted (|z| = {np.linalg.norm(col[3:] if t == 'R' else col[:3]):.6g}, "
            f"m . z = {float(col[:3] @ col[3:]):.3g})"
        )
    return types, out, dist


_ZERO_AXIS = {
    "R": "revolute joint with a zero axis (angular part 0); a revolute column needs |z| = 1",
    "P": "prismatic joint with a zero direction; a prismatic column is (z; 0) with |z| = 1",
}


def _joint_type(col: FloatArray, tol: float, j: int) -> str:
    nw, nv = float(np.linalg.norm(col[3:])), float(np.linalg.norm(col[:3]))
    if nw > 0.5:  # an angular part: revolute (its size is checked by the projection)
        return "R"
    if nw <= tol and nv > 0.5:
        return "P"
    raise DesignError(
        f"Jacobian column {j + 1} = {np.array2string(col, precision=4)} is not a joint line: "
        f"a revolute column is (m; z) with |z| = 1 and m . z = 0, a prismatic one (z; 0) with "
        f"|z| = 1 (|angular part| = {nw:.4g}, |linear part| = {nv:.4g})"
    )
