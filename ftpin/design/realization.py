"""The realisation of an abstract task Jacobian: joint lines with its null space, and the arm.

Fault tolerance depends only on null(J) (docs/theory.md §2), so an abstract m x n design J0 may be
replaced by A J0 for any invertible m x m A. To be a manipulator, the task rows must be
rows of a spatial Jacobian whose columns are joint lines (docs/theory.md §5): a revolute column
(m_i; z_i) has |z_i| = 1 and m_i . z_i = 0; a prismatic one is (z_i; 0) with |z_i| = 1.
:func:`realize_jacobian` solves for the left factor A and the 6 - m free rows:

* position task: any A works (the axes are completed perpendicular to the moments); A is
  scaled so the moments have rms norm 1 [m];
* orientation task: the columns must be unit axes; for designs with equal column norms
  (every equally fault-tolerant one) A = I / norm, in closed form; the moments (free rows) are
  unit vectors perpendicular to the axes (``moments="unit"``, axes 1 m from the tool point,
  like the dissertation's (5.11)) or zero (``moments="zero"``, a spherical wrist);
* otherwise (e.g. the 5 x 10 task (vx, vy, vz, wx, wy), or the full spatial m = 6):
  nonlinear least squares (``scipy.optimize.least_squares``) on A and the free rows from
  seeded random starts, kept only when every line residual is below :data:`LINE_RESIDUAL_TOL`
  and A is well conditioned. The search is deterministic given ``seed``; when it finds
  nothing it says so (``found=False``) with the best residual reached.

:func:`design_arm` turns the realised lines into a standard DH table
(:func:`ftpin.design.synthesis.table_from_lines`) and packages it as a
:class:`~ftpin.design.design.Design`.

Counting (m = 6, all revolute): A has 36 entries, rigid motions and a length scale leave
lines valid (7 dimensions), and each column adds 2 equations, so a generic 6 x n null space
is realisable only for 2n <= 29 (n <= 14). The Clebsch design (6, 16) needs 32 > 29: the
all-revolute search reaches exact lines only with a singular A (degenerate), and with A's
conditioning penalised the best line residual times cond(A) stays near 1
(:func:`realization_tradeoff`) -- no revolute realisation was found. With prismatic joints
along four frame vectors that are linearly dependent (they span a 3-dimensional space, as
the prismatic directions must, having no angular part), 12 revolute + 4 prismatic joints
realise it exactly with a well-conditioned A (:func:`equal_ft_design`, ``joint_types="auto"``).
(Searched: 1, 2 or 3 prismatic joints leave line residuals of 0.1-0.6; 4 along linearly
independent frame vectors are impossible, since prismatic directions have no angular part;
at most 4 of the 16 equiangular lines fit in a 3-dimensional subspace, 60 such quadruples.)
A mixed arm's relative manipulabilities hold with prismatic rates in [m/s] (they depend on
the length unit).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from math import sqrt

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import check_int
from ftpin.design.design import Design, matrix_design
from ftpin.design.existence import EqualFTExistence, check_mnf
from ftpin.design.lines import design_matrix, line_residuals
from ftpin.design.result import Result
from ftpin.design.synthesis import complete_design, table_from_lines
from ftpin.dh import check_joint_types
from ftpin.errors import DesignError
from ftpin.indices import SINGULAR_RTOL, is_singular, null_projector, worst_case
from ftpin.io.urdf.links import LinkTubes
from ftpin.tasks import Task

__all__ = [
    "COND_LIMIT",
    "LINE_RESIDUAL_TOL",
    "Realization",
    "check_design",
    "design_arm",
    "realization_tradeoff",
    "realize_jacobian",
]

FloatArray = NDArray[np.float64]

LINE_RESIDUAL_TOL: float = 1e-10
"""Largest accepted |(|z|^2 - 1)| or |m . z| of a realised joint line [1 or m]."""

COND_LIMIT: float = 1e8
"""Largest accepted condition number of the left factor A."""


@dataclass(frozen=True)
class Realization(Result):
    """A spatial Jacobian of joint lines whose task rows have a given null space.

    Attributes:
        found: Whether a realisation within :data:`LINE_RESIDUAL_TOL` was found.
        jacobian: (6, n) spatial lines (the best attempt when not found).
        task: The task whose rows are the design.
        left_factor: (m, m) A with jacobian[task rows] = A @ J0.
        joint_types: R/P per joint.
        residual: Largest line residual (see :func:`line_residuals`).
        condition: Condition number of A.
        method: ``"closed-form"`` or ``"least-squares"``.
        attempts: Number of starts tried.
        message: What was done / found, for a person.
    """

    found: bool
    jacobian: FloatArray
    task: Task
    left_factor: FloatArray
    joint_types: str
    residual: float
    condition: float
    method: str
    attempts: int
    message: str

    @property
    def task_jacobian(self) -> FloatArray:
        """(m, n) the task rows of :attr:`jacobian`."""
        return self.jacobian[list(self.task.indices)]


def check_design(J0: ArrayLike, task: str | Task) -> tuple[FloatArray, Task]:
    """The design J0 as a float (m, n) array and the task it is for, refused when it cannot be
    realised.

    Raises:
        DesignError: J0 is not 2-D, its rows do not match the task, n <= m, it has
            non-finite entries, or it is singular (rank < m, tolerance
            :data:`ftpin.indices.SINGULAR_RTOL` x sigma_max).
    """
    T = Task.parse(task)
    A = design_matrix(J0, "the design Jacobian")
    m, n = A.shape
    if m != T.m:
        raise DesignError(
            f"the design has {m} rows but task {T.name!r} has {T.m} ({', '.join(T.rows)})"
        )
    if n <= m:
        raise DesignError(f"the design needs more joints than task rows; got {m} x {n}")
    if is_singular(A):
        raise DesignError(
            f"the design Jacobian is singular (rank < m, tolerance {SINGULAR_RTOL:g} x "
            "sigma_max): nothing to realise"
        )
    return A, T


def _split(T: Task) -> tuple[list[int], list[int]]:
    """The task rows of the spatial Jacobian and the free rows (the others)."""
    return list(T.indices), [i for i in range(6) if i not in T.indices]


def _lines(
    x: FloatArray, J0: FloatArray, task_idx: list[int], free_idx: list[int]
) -> tuple[FloatArray, FloatArray]:
    """(L, A) of the unknowns x = (A, free rows): L[task rows] = A J0, L[free rows] = F."""
    m, n = J0.shape
    A = x[: m * m].reshape(m, m)
    L = np.empty((6, n))
    L[task_idx] = A @ J0
    L[free_idx] = x[m * m :].reshape(len(free_idx), n)
    return L, A


def _residual_vector(
    x: FloatArray,
    J0: FloatArray,
    task_idx: list[int],
    free_idx: list[int],
    types: str,
    reg: float,
    x0: FloatArray,
) -> FloatArray:
    L, _ = _lines(x, J0, task_idx, free_idx)
    v, w = L[:3], L[3:]
    isP = np.array([t == "P" for t in types])
    isR = ~isP
    res = []
    if isR.any():
        res += [(w[:, isR] ** 2).sum(axis=0) - 1.0, (v[:, isR] * w[:, isR]).sum(axis=0)]
    if isP.any():
        res += [w[:, isP].ravel(), (v[:, isP] ** 2).sum(axis=0) - 1.0]
    if reg > 0:
        res.append(reg * (x - x0))
    return np.concatenate(res)


def _judged(
    L: FloatArray, A: FloatArray, T: Task, types: str, method: str, attempts: int, note: str
) -> Realization:
    """The :class:`Realization` of lines L with left factor A, accepted or refused with why."""
    res = float(np.max(line_residuals(L, types)))
    cond = float(np.linalg.cond(A))
    ok = res <= LINE_RESIDUAL_TOL and cond <= COND_LIMIT
    if ok:
        msg = note
    elif res <= LINE_RESIDUAL_TOL:
        msg = (
            f"no realisation found: the only exact solutions reached are degenerate (left "
            f"factor A singular, condition {cond:.3g} > {COND_LIMIT:g}: the task rows lose "
            f"rank), after {attempts} start(s); " + note
        )
    else:
        msg = (
            f"no realisation found: best line residual {res:.3g} (tolerance "
            f"{LINE_RESIDUAL_TOL:g}), condition of A {cond:.3g}, after {attempts} "
            "start(s); " + note
        )
    return Realization(ok, L, T, A, types, res, cond, method, attempts, msg)  # field order


def _closed_form(A0: FloatArray, T: Task, types: str, moments: str) -> Realization | None:
    """Position tasks and equal-norm orientation tasks of revolute joints, in closed form."""
    task_idx, rows, n = list(T.indices), sorted(T.indices), A0.shape[1]
    norms = np.linalg.norm(A0, axis=0)
    if "P" in types or rows not in ([0, 1, 2], [3, 4, 5]):
        return None
    if rows == [0, 1, 2]:
        A = np.eye(3) / sqrt(float(np.mean((A0**2).sum(axis=0))))
        note = "position task: moments = A J0 (rms 1 m), axes perpendicular unit vectors"
    elif np.ptp(norms) <= 1e-12 * norms.max():
        A = np.eye(3) / norms.mean()
        note = (
            f"orientation task with equal column norms: axes = "
            f"J0 / |J0_i|, moments {'unit, perpendicular' if moments == 'unit' else '0'}"
        )
    else:
        return None
    L = np.zeros((6, n))
    L[task_idx] = A @ A0
    kind = "position" if rows == [0, 1, 2] else "orientation"
    mode = "unit" if kind == "position" or moments == "unit" else "wrist"
    L = complete_design(L[rows], kind, mode, None, types)  # the free block perpendicular, or 0
    return _judged(L, A, T, types, "closed-form", 1, note)


_TOLS = {"method": "trf", "xtol": 1e-15, "ftol": 1e-15, "gtol": 1e-15}
"""scipy ``least_squares`` options of the realisation searches."""


def _least_squares(A0: FloatArray, T: Task, types: str, seed: int, restarts: int) -> Realization:
    """Nonlinear least squares on A and the free rows from ``restarts`` seeded starts."""
    from scipy.optimize import least_squares  # scipy loads slowly; only this search needs it

    m, n = A0.shape
    task_idx, free_idx = _split(T)
    rng = np.random.default_rng(seed)
    best: tuple[float, FloatArray, FloatArray] = (np.inf, np.empty(0), np.empty(0))
    rms = sqrt(float(np.mean((A0**2).sum(axis=0))))
    args = (A0, task_idx, free_idx, types)
    attempts = 0
    while attempts < restarts:
        attempts += 1
        Q, _r = np.linalg.qr(rng.standard_normal((m, m)))
        A_init = Q / rms * rng.uniform(0.5, 1.0)
        F_init = rng.standard_normal((len(free_idx), n)) * 0.5
        x0 = np.concatenate([A_init.ravel(), F_init.ravel()])
        sol = least_squares(_residual_vector, x0, args=(*args, 1e-3, x0), max_nfev=2000, **_TOLS)
        x = least_squares(
            _residual_vector, sol.x, args=(*args, 0.0, sol.x), max_nfev=2000, **_TOLS
        ).x
        L, A = _lines(x, A0, task_idx, free_idx)
        res = float(np.max(line_residuals(L, types)))
        score = res if float(np.linalg.cond(A)) <= COND_LIMIT else np.inf
        if not best[1].size or score < best[0]:
            best = (score, L, A)
        if score <= LINE_RESIDUAL_TOL:
            break
    note = f"least squares on A ({m} x {m}) and {len(free_idx)} free row(s), seed {seed}"
    return _judged(best[1], best[2], T, types, "least-squares", attempts, note)


def realize_jacobian(
    J0: ArrayLike,
    task: str | Task = "spatial",
    *,
    joint_types: str | None = None,
    moments: str = "unit",
    seed: int = 0,
    restarts: int = 20,
) -> Realization:
    """Joint lines whose task rows are A @ J0 (same null space as J0).

    Args:
        J0: (m, n) abstract task Jacobian (or any matrix with the wanted null space).
        task: Task naming the m rows (e.g. ``"position"``, ``"vx,vy,vz,wx,wy"``).
        joint_types: R/P letters (default all revolute).
        moments: For orientation tasks, ``"unit"`` (axes 1 m from the tool point) or
            ``"zero"`` (spherical wrist).
        seed: Seed of the random starts (least-squares cases).
        restarts: Number of random starts (least-squares cases), at most
            :data:`ftpin.limits.MAX_RESTARTS`.

    Returns:
        The realisation; ``found`` is False (with the best residual) when none was found.

    Raises:
        DesignError: Bad shapes, a singular J0, unknown moments or joint types, restarts < 1
            or a seed that is not an integer >= 0.
        ftpin.limits.LimitError: restarts over :data:`ftpin.limits.MAX_RESTARTS`.
    """
    A0, T = check_design(J0, task)
    return _realize(A0, T, *_search(A0.shape[1], joint_types, moments, seed, restarts))


def _search(
    n: int, joint_types: str | None, moments: str, seed: int, restarts: int
) -> tuple[str, str, int, int]:
    """The checked search options of a design of n joints: (types, moments, seed, restarts)."""
    types = check_joint_types(joint_types or "R" * n, n)
    if moments not in ("unit", "zero"):
        raise DesignError(f"unknown moments {moments!r}; valid: unit, zero")
    restarts = check_int(restarts, "restarts", 1, limit="MAX_RESTARTS", unit="starts")
    return types, moments, check_int(seed, "seed", 0), restarts


def _realize(
    A0: FloatArray, T: Task, types: str, moments: str, seed: int, restarts: int
) -> Realization:
    """:func:`realize_jacobian` of checked arguments."""
    return _closed_form(A0, T, types, moments) or _least_squares(A0, T, types, seed, restarts)


def realization_tradeoff(
    J0: ArrayLike,
    task: str | Task = "spatial",
    *,
    joint_types: str | None = None,
    weights: tuple[float, ...] = (1e-1, 1e-2, 1e-3, 1e-4),
    seed: int = 0,
    restarts: int = 3,
) -> tuple[tuple[float, float, float], ...]:
    """How close valid joint lines can come while the left factor stays well conditioned.

    Minimises the line residuals of :func:`realize_jacobian` plus ``weight * log(sigma_k(A) /
    geometric mean)`` (a penalty on the spread of A's singular values), continuing from
    large to small weights, from ``restarts`` seeded starts. For a realisable design the
    residual falls to round-off at a moderate condition number; for the Clebsch design
    (6, 16) it does not: the best residual times cond(A) stays near 1 (residual 4.7e-4 at
    cond 2.2e3, 5.4e-5 at cond 1.9e4), i.e. exact lines are reached only as A becomes
    singular.

    Returns:
        One (weight, best line residual, condition number of A) per weight, best over the
        starts (smallest residual).
    """
    from scipy.optimize import least_squares  # scipy loads slowly; only this search needs it

    A0, T = check_design(J0, task)
    m, n = A0.shape
    types, _, seed, restarts = _search(n, joint_types, "unit", seed, restarts)
    task_idx, free_idx = _split(T)

    def fun(x: FloatArray, w: float) -> FloatArray:
        base = _residual_vector(x, A0, task_idx, free_idx, types, 0.0, x)
        s = np.linalg.svd(x[: m * m].reshape(m, m), compute_uv=False)
        return np.concatenate([base, w * np.log(s / np.exp(np.mean(np.log(s))))])

    rng = np.random.default_rng(seed)
    rms = sqrt(float(np.mean((A0**2).sum(axis=0))))
    best: dict[float, tuple[float, float]] = {}
    for _ in range(restarts):
        Q, _r = np.linalg.qr(rng.standard_normal((m, m)))
        x = np.concatenate([(Q / rms).ravel(), 0.5 * rng.standard_normal(len(free_idx) * n)])
        for w in weights:
            x = least_squares(fun, x, args=(w,), max_nfev=3000, **_TOLS).x
            L, A = _lines(x, A0, task_idx, free_idx)
            res, cond = float(np.max(line_residuals(L, types))), float(np.linalg.cond(A))
            if w not in best or res < best[w][0]:
                best[w] = (res, cond)
    return tuple((w, *best[w]) for w in weights)


def design_arm(
    J: ArrayLike,
    task: str | Task,
    f: int,
    *,
    name: str,
    reason: str = "",
    exists: EqualFTExistence | None = None,
    joint_types: str | None = None,
    moments: str = "unit",
    seed: int = 0,
    restarts: int = 20,
    robot_name: str = "ftpin_arm",
    tubes: LinkTubes | None = None,
) -> Design:
    """Realise an abstract m x n design as an arm (lines -> standard DH) and package it.

    The task rows of the realised spatial Jacobian have the null space of J (checked to
    1e-9); when no realisation is found the Design has ``table=None`` and says why.
    ``tubes`` (default :class:`~ftpin.io.urdf.links.LinkTubes`) is what the emitted links
    are made of.

    Raises:
        DesignError: A bad or singular J, or f outside 1..n - m (f > n - m leaves fewer
            joints than task dimensions).
    """
    J0, T = check_design(J, task)
    _, _, f = check_mnf(J0.shape[0], J0.shape[1], f)
    real = _realize(J0, T, *_search(J0.shape[1], joint_types, moments, seed, restarts))
    note = (f"realisation: {real.message}",)
    unrealised = matrix_design(
        name, T, J0, f, exists=exists, reason=reason, notes=note, tubes=tubes
    )
    if not real.found:
        return unrealised
    P0 = null_projector(J0)
    P1 = null_projector(real.task_jacobian)
    if float(np.max(np.abs(P0 - P1))) > 1e-9:  # pragma: no cover - guarded by construction
        raise DesignError("internal: the realised task rows lost the design's null space")
    table = table_from_lines(real.jacobian, real.joint_types, name=robot_name)
    q_nom = table.q_nominal
    if float(np.max(np.abs(table.jacobian(q_nom) - real.jacobian))) > 1e-9:  # pragma: no cover
        raise DesignError("internal: the DH table does not reproduce the realised lines")
    return dataclasses.replace(
        unrealised,
        task_jacobian=real.task_jacobian,
        jacobian=real.jacobian,
        value=float(worst_case(real.task_jacobian, f).value),
        table=table,
        q_nominal=q_nom,
        realized=True,
    )
