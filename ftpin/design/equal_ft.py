"""Equally fault-tolerant arms: the design of :func:`equal_ft_existence`'s constructions,
realised as an arm (revolute, or revolute with prismatic joints where that fails).

The existence answer and its construction (:mod:`ftpin.design.existence`,
:mod:`ftpin.design.constructions`) give an abstract m x n Jacobian equally fault tolerant
to f failures (docs/theory.md §4); :func:`ftpin.design.realization.design_arm` realises it.
"""

from __future__ import annotations

import dataclasses
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.checks import check_int
from ftpin.design import constructions as _con
from ftpin.design.design import Design, matrix_design, task_for
from ftpin.design.errors import NoEqualDesignError
from ftpin.design.existence import (
    EqualFTExistence,
    equal_ft_existence,
    equal_ft_summary,
    planar_sign_vectors,
)
from ftpin.design.realization import design_arm
from ftpin.io.urdf.links import LinkTubes
from ftpin.tasks import Task

__all__ = ["equal_ft_design"]

FloatArray = NDArray[np.float64]


def equal_ft_design(
    m: int,
    n: int | None = None,
    f: int = 2,
    *,
    task: str | Task | None = None,
    kind: str | None = None,
    moments: str = "unit",
    joint_types: str = "auto",
    seed: int = 0,
    restarts: int = 10,
    realise: bool = True,
    tubes: LinkTubes | None = None,
) -> Design:
    """The equally fault-tolerant design for (m, n, f), realised as an arm where possible.

    Args:
        m: Task dimension, 1..6 (for any m >= 1 a missing design raises its reason).
        n: Joints; default the smallest n for which an equal design exists.
        f: Failures (1 or 2; only m = 1 is equally fault tolerant to 3 or more).
        task: Task rows (default :data:`DEFAULT_TASKS`); or ``kind`` (``position``,
            ``orientation``, ``spatial``, ``planar``).
        moments: Orientation designs: ``"unit"`` or ``"zero"`` (see :func:`realize_jacobian`).
        joint_types: ``"auto"`` (default): all revolute, and if no revolute realisation is
            found, revolute plus prismatic joints along a linearly dependent quadruple of the
            frame vectors (four columns spanning 3 dimensions), moved to the base; or
            ``"revolute"``; or explicit R/P letters (one per joint).
        seed: Seed of the realisation search.
        restarts: Starts of the realisation search (per joint-type pattern).
        realise: Also build the arm (DH table); False gives the matrix design only.
        tubes: What the emitted links are made of (default
            :class:`~ftpin.io.urdf.links.LinkTubes`: aluminium tubes sized to the arm).

    A mixed revolute/prismatic arm's relative manipulabilities depend on the length unit
    (prismatic rates [m/s] against revolute rates [rad/s]); the design holds in metres.

    Raises:
        NoEqualDesignError: No equal design exists (the message carries the reason and points
            to ``ftpin design optimize``; ``answer`` holds the existence answer).
        DesignError: Bad m, n or f, or an unknown kind.
        ftpin.limits.LimitError: n or restarts over their bounds in :mod:`ftpin.limits`.
    """
    m = check_int(m, "task dimension m", 1)
    given = None if task is None and kind is None else task_for(m, task, kind)
    check_int(restarts, "restarts", 1, limit="MAX_RESTARTS", unit="starts")
    ex = _existing(m, n, f)  # why there is none, for any m
    T = given or task_for(check_int(m, "task dimension m", 1, maximum=6), None, None)
    n, f = ex.n, ex.f
    N = _con.equal_ft_null_space(m, n, f)
    J0 = _con.task_jacobian_from_null_space(N)
    if not realise:
        return matrix_design("equal-ft", T, J0, f, exists=ex, reason=ex.reason)
    pre: list[str] = []
    if T.name == "planar" and n <= 20 and not planar_sign_vectors(N):
        pre.append(
            "task planar (vx, vy, wz): the arm is spatial -- no planar nR arm (all axes "
            "along z, so the wz row is +-1) has this null space (no sign vector s with "
            "N^T s = 0; dissertation after (5.9))"
        )
    jt = str(joint_types).strip()
    explicit = None if jt.lower() in ("auto", "revolute") else jt.upper()
    common: dict[str, Any] = {
        "name": "equal-ft",
        "reason": ex.reason,
        "exists": ex,
        "moments": moments,
        "seed": seed,
        "restarts": restarts,
        "robot_name": f"ftpin_equal_ft_{m}x{n}",
        "tubes": tubes,
    }
    d = design_arm(J0, T, f, joint_types=explicit, **common)
    if d.realized or jt.lower() != "auto":
        return dataclasses.replace(d, notes=(*d.notes, *pre))
    return _mixed_design(d, J0, N, T, f, [*pre, f"all-revolute {d.notes[-1]}"], common)


def _existing(m: int, n: int | None, f: int) -> EqualFTExistence:
    """The existence answer for (m, n, f) (n: the smallest that exists when None).

    Raises:
        NoEqualDesignError: No equal design exists (the message points to
            ``ftpin design optimize``; ``answer`` holds the existence answer).
        ftpin.limits.LimitError: n over :data:`ftpin.limits.MAX_DESIGN_JOINTS`.
    """
    hint = "Use 'ftpin design optimize' for the best worst case."
    if n is None:
        summary = equal_ft_summary(m, f)
        if summary.n_exists == ():
            raise NoEqualDesignError(
                f"no {m} x n Jacobian is equally fault tolerant to {f} failures, for any n: "
                f"{summary.reason} {hint}",
                summary,
            )
        n = m + f if summary.n_exists is None else summary.n_exists[0]
    n = check_int(n, "number of joints n", 1, limit="MAX_DESIGN_JOINTS", unit="joints")
    ex = equal_ft_existence(m, n, f)
    if not ex.exists:
        raise NoEqualDesignError(
            f"no equally fault-tolerant {m} x {n} design for f = {f}: {ex.reason} {hint}", ex
        )
    return ex


def _mixed_design(
    d: Design,
    J0: FloatArray,
    N: FloatArray,
    T: Task,
    f: int,
    notes: list[str],
    common: dict[str, Any],
) -> Design:
    """The all-revolute design ``d`` was not realised: try 12 R + 4 P style arms with the
    prismatic joints along a linearly dependent quadruple of frame vectors, at the base."""
    n = J0.shape[1]
    U = _con.orthonormal_complement(N)
    for quad in _dependent_quadruples(U, limit=3):
        order = list(quad) + [i for i in range(n) if i not in quad]
        types = "P" * 4 + "R" * (n - 4)
        dm = design_arm(J0[:, order], T, f, joint_types=types, **common)
        notes.append(
            f"mixed: prismatic joints along frame vectors {[q + 1 for q in quad]} (linearly "
            f"dependent, spanning 3 dimensions), moved to the base (columns reordered "
            f"{[k + 1 for k in order]}), {types}: {dm.notes[-1]}"
        )
        if dm.realized:
            units = "relative manipulabilities of this mixed arm hold with prismatic rates in m/s"
            return dataclasses.replace(dm, notes=(*notes, units))
    return dataclasses.replace(d, notes=tuple(notes))


def _dependent_quadruples(U: FloatArray, limit: int) -> list[tuple[int, ...]]:
    """Up to ``limit`` sets of 4 rows of U (n x 6) spanning only 3 dimensions."""
    if U.shape[1] != 6 or U.shape[0] > 20:
        return []
    out: list[tuple[int, ...]] = []
    for quad in combinations(range(U.shape[0]), 4):
        s = np.linalg.svd(U[list(quad)], compute_uv=False)
        if s[3] <= 1e-9 * s[0]:
            out.append(quad)
            if len(out) >= limit:
                break
    return out
