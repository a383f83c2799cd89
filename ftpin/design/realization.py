"""The realisation of an abstract task Jacobian: valid joint lines with the same null space.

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

from dataclasses import dataclass
from math import sqrt
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import check_int, float_array
from ftpin.design.synthesis import perpendicular
from ftpin.errors import DesignError
from ftpin.indices import SINGULAR_RTOL
from ftpin.tasks import Task

__all__ = [
    "COND_LIMIT",
    "LINE_RESIDUAL_TOL",
    "Realization",
    "check_design",
    "line_residuals",
    "realization_tradeoff",
    "realize",
    "realize_jacobian",
]

FloatArray = NDArray[np.float64]

LINE_RESIDUAL_TOL: float = 1e-10
"""Largest accepted |(|z|^2 - 1)| or |m . z| of a realised joint line [1 or m]."""

COND_LIMIT: float = 1e8
"""Largest accepted condition number of the left factor A."""


def line_residuals(J: ArrayLike, joint_types: str | None = None) -> FloatArray:
    """Per-column violation of the joint-line conditions of a 6 x n spatial Jacobian.

    Revolute: ``max(| |z|^2 - 1 |, |m . z|)``; prismatic: ``max(|z_ang|, | |v|^2 - 1 |)``.

    Raises:
        DesignError: Not a finite 6 x n matrix, or ``joint_types`` not n letters R/P.
    """
    A = float_array(J, "spatial Jacobian")
    if A.ndim != 2 or A.shape[0] != 6:
        raise DesignError(f"a spatial Jacobian has 6 rows; got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise DesignError("the spatial Jacobian has non-finite entries (NaN or inf)")
    n = A.shape[1]
    types = "R" * n if joint_types is None else joint_types
    if not isinstance(types, str) or len(types) != n or set(types.upper()) - {"R", "P"}:
        raise DesignError(f"joint_types must be {n} letters R or P; got {joint_types!r}")
    types = types.upper()
    out = np.empty(n)
    for j, t in enumerate(types):
        v, w = A[:3, j], A[3:, j]
        if t == "P":
            out[j] = max(float(np.max(np.abs(w))), abs(float(v @ v) - 1))
        else:
            out[j] = max(abs(float(w @ w) - 1), abs(float(v @ w)))
    return out


@dataclass(frozen=True)
class Realization:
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

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "found": self.found,
            "jacobian": self.jacobian.tolist(),
            "task": list(self.task.rows),
            "left_factor": self.left_factor.tolist(),
            "joint_types": self.joint_types,
            "residual": self.residual,
            "condition": self.condition,
            "method": self.method,
            "attempts": self.attempts,
            "message": self.message,
        }


def check_design(J0: ArrayLike, task: Task) -> FloatArray:
    """The design J0 as a float (m, n) array for ``task``, refused when it cannot be realised.

    Raises:
        DesignError: J0 is not 2-D, its rows do not match the task, n <= m, it has
            non-finite entries, or it is singular (rank < m, tolerance
            :data:`ftpin.indices.SINGULAR_RTOL` x sigma_max).
    """
    A = float_array(J0, "the design Jacobian")
    if A.ndim != 2:
        raise DesignError(f"the design Jacobian must be a 2-D m x n matrix; got shape {A.shape}")
    m, n = A.shape
    if m != task.m:
        raise DesignError(
            f"the design has {m} rows but task {task.name!r} has {task.m} ({', '.join(task.rows)})"
        )
    if n <= m:
        raise DesignError(f"the design needs more joints than task rows; got {m} x {n}")
    if not np.all(np.isfinite(A)):
        raise DesignError("the design Jacobian has non-finite entries")
    s = np.linalg.svd(A, compute_uv=False)
    if s[-1] <= SINGULAR_RTOL * s[0]:
        raise DesignError(
            f"the design Jacobian is singular (rank < m, tolerance {SINGULAR_RTOL:g} x "
            "sigma_max): nothing to realise"
        )
    return A


def _joint_types(joint_types: str | None, n: int) -> str:
    types = "R" * n if joint_types is None else str(joint_types).strip().upper()
    if len(types) != n or any(t not in "RP" for t in types):
        raise DesignError(f"joint_types must be {n} letters R or P; got {joint_types!r}")
    return types


def _residual_vector(
    x: FloatArray,
    J0: FloatArray,
    task_idx: list[int],
    free_idx: list[int],
    types: str,
    reg: float,
    x0: FloatArray,
) -> FloatArray:
    m, n = J0.shape
    A = x[: m * m].reshape(m, m)
    F = x[m * m :].reshape(len(free_idx), n)
    L = np.empty((6, n))
    L[task_idx] = A @ J0
    L[free_idx] = F
    v, w = L[:3], L[3:]
    res = []
    isP = np.array([t == "P" for t in types])
    isR = ~isP
    if isR.any():
        res.append((w[:, isR] ** 2).sum(axis=0) - 1.0)
        res.append((v[:, isR] * w[:, isR]).sum(axis=0))
    if isP.any():
        res.append(w[:, isP].ravel())
        res.append((v[:, isP] ** 2).sum(axis=0) - 1.0)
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
    return Realization(
        found=ok,
        jacobian=L,
        task=T,
        left_factor=A,
        joint_types=types,
        residual=res,
        condition=cond,
        method=method,
        attempts=attempts,
        message=msg,
    )


def _closed_form(A0: FloatArray, T: Task, types: str, moments: str) -> Realization | None:
    """Position tasks and equal-norm orientation tasks of revolute joints, in closed form."""
    n = A0.shape[1]
    task_idx = list(T.indices)
    sorted_idx = sorted(task_idx)
    if sorted_idx == [0, 1, 2] and "P" not in types:
        rms = sqrt(float(np.mean((A0**2).sum(axis=0))))
        A = np.eye(3) / rms
        L = np.zeros((6, n))
        L[task_idx] = A @ A0
        for j in range(n):
            L[3:, j] = perpendicular(L[:3, j])
        note = "position task: moments = A J0 (rms 1 m), axes perpendicular unit vectors"
        return _judged(L, A, T, types, "closed-form", 1, note)
    norms = np.linalg.norm(A0, axis=0)
    if sorted_idx == [3, 4, 5] and "P" not in types and np.ptp(norms) <= 1e-12 * norms.max():
        A = np.eye(3) / norms.mean()
        L = np.zeros((6, n))
        L[task_idx] = A @ A0
        if moments == "unit":
            for j in range(n):
                L[:3, j] = perpendicular(L[3:, j])
        note = (
            f"orientation task with equal column norms: axes = "
            f"J0 / |J0_i|, moments {'unit, perpendicular' if moments == 'unit' else '0'}"
        )
        return _judged(L, A, T, types, "closed-form", 1, note)
    return None


def _least_squares(A0: FloatArray, T: Task, types: str, seed: int, restarts: int) -> Realization:
    """Nonlinear least squares on A and the free rows from ``restarts`` seeded starts."""
    from scipy.optimize import least_squares  # scipy loads slowly; only this search needs it

    m, n = A0.shape
    task_idx = list(T.indices)
    free_idx = [i for i in range(6) if i not in task_idx]
    rng = np.random.default_rng(seed)
    best: tuple[float, FloatArray, FloatArray] | None = None
    attempts = 0
    rms = sqrt(float(np.mean((A0**2).sum(axis=0))))
    tols = {"method": "trf", "xtol": 1e-15, "ftol": 1e-15, "gtol": 1e-15, "max_nfev": 2000}
    for _ in range(restarts):
        attempts += 1
        Q, _r = np.linalg.qr(rng.standard_normal((m, m)))
        A_init = Q / rms * rng.uniform(0.5, 1.0)
        F_init = rng.standard_normal((len(free_idx), n)) * 0.5
        x0 = np.concatenate([A_init.ravel(), F_init.ravel()])
        args = (A0, task_idx, free_idx, types)
        sol = least_squares(_residual_vector, x0, args=(*args, 1e-3, x0), **tols)
        sol = least_squares(_residual_vector, sol.x, args=(*args, 0.0, sol.x), **tols)
        A = sol.x[: m * m].reshape(m, m)
        L = np.empty((6, n))
        L[task_idx] = A @ A0
        L[free_idx] = sol.x[m * m :].reshape(len(free_idx), n)
        res = float(np.max(line_residuals(L, types)))
        score = res if float(np.linalg.cond(A)) <= COND_LIMIT else np.inf
        if best is None or score < best[0]:
            best = (score, L, A)
        if score <= LINE_RESIDUAL_TOL:
            break
    if best is None:  # pragma: no cover - restarts >= 1 is checked by the caller
        raise DesignError("the realisation search needs at least one start")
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
    T = Task.parse(task)
    A0 = check_design(J0, T)
    types = _joint_types(joint_types, A0.shape[1])
    if moments not in ("unit", "zero"):
        raise DesignError(f"unknown moments {moments!r}; valid: unit, zero")
    restarts = check_int(restarts, "restarts", 1, limit="MAX_RESTARTS", unit="starts")
    seed = check_int(seed, "seed", 0)
    closed = _closed_form(A0, T, types, moments)
    if closed is not None:
        return closed
    return _least_squares(A0, T, types, seed, restarts)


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

    T = Task.parse(task)
    A0 = check_design(J0, T)
    m, n = A0.shape
    types = _joint_types(joint_types, n)
    restarts = check_int(restarts, "restarts", 1, limit="MAX_RESTARTS", unit="starts")
    task_idx = list(T.indices)
    free_idx = [i for i in range(6) if i not in task_idx]
    k = m * m

    def fun(x: FloatArray, w: float) -> FloatArray:
        base = _residual_vector(x, A0, task_idx, free_idx, types, 0.0, x)
        s = np.linalg.svd(x[:k].reshape(m, m), compute_uv=False)
        return np.concatenate([base, w * np.log(s / np.exp(np.mean(np.log(s))))])

    rng = np.random.default_rng(check_int(seed, "seed", 0))
    rms = sqrt(float(np.mean((A0**2).sum(axis=0))))
    best: dict[float, tuple[float, float]] = {}
    for _ in range(restarts):
        Q, _r = np.linalg.qr(rng.standard_normal((m, m)))
        x = np.concatenate([(Q / rms).ravel(), 0.5 * rng.standard_normal(len(free_idx) * n)])
        for w in weights:
            x = least_squares(
                fun, x, args=(w,), method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=3000
            ).x
            L = np.empty((6, n))
            L[task_idx] = x[:k].reshape(m, m) @ A0
            L[free_idx] = x[k:].reshape(len(free_idx), n)
            res = float(np.max(line_residuals(L, types)))
            cond = float(np.linalg.cond(x[:k].reshape(m, m)))
            if w not in best or res < best[w][0]:
                best[w] = (res, cond)
    return tuple((w, *best[w]) for w in weights)


realize = realize_jacobian
"""Alias of :func:`realize_jacobian` (prefer that name: a package-level ``realize`` would
shadow the module ``ftpin.design.realize``)."""
