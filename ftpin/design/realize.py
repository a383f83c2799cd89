"""From an abstract task Jacobian to an arm: valid joint lines with the same null space.

Fault tolerance depends only on null(J) (SPEC §2), so an abstract m x n design J0 may be
replaced by A J0 for any invertible m x m A. To be a manipulator, the task rows must be
rows of a spatial Jacobian whose columns are joint lines (SPEC §5): a revolute column
(m_i; z_i) has |z_i| = 1 and m_i . z_i = 0; a prismatic one is (z_i; 0) with |z_i| = 1.
:func:`realize_jacobian` solves for the left factor A and the 6 - m free rows:

* position task: any A works (the axes are completed perpendicular to the moments); A is
  scaled so the moments have rms norm 1 [m];
* orientation task: the columns must be unit axes; for designs with equal column norms
  (every equally fault-tolerant one) A = I / norm, in closed form; the moments (free rows) are
  unit vectors perpendicular to the axes (``moments="unit"``, axes 1 m from the tool point,
  like the seed's (5.11)) or zero (``moments="zero"``, a spherical wrist);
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

:func:`design_arm` turns the spatial lines into a standard DH table
(from the lines' common normals, :func:`ftpin.design.synthesis.dh_from_lines`), any n >= 1),
:func:`equal_ft_design` builds the equally
fault-tolerant designs end to end, and :func:`measure_urdf` re-measures an emitted URDF in
Pinocchio.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from math import sqrt
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.design import constructions as _con
from ftpin.design.dh import DHTable, _float_array
from ftpin.design.existence import (
    EqualFTExistence,
    _check_int,
    _check_mnf,
    equal_ft_existence,
    equal_ft_summary,
)
from ftpin.design.synthesis import _perpendicular, _table_from_lines
from ftpin.errors import DesignError
from ftpin.indices import (
    SINGULAR_RTOL,
    null_projector,
    relative_manipulabilities,
    worst_case,
    worst_case_bound,
)
from ftpin.tasks import ROW_NAMES, Task

__all__ = [
    "DEFAULT_TASKS",
    "LINE_RESIDUAL_TOL",
    "Design",
    "Realization",
    "design_arm",
    "equal_ft_design",
    "line_residuals",
    "measure_urdf",
    "realization_tradeoff",
    "realize",
    "realize_jacobian",
]

FloatArray = NDArray[np.float64]

LINE_RESIDUAL_TOL: float = 1e-10
"""Largest accepted |(|z|^2 - 1)| or |m . z| of a realised joint line [1 or m]."""

COND_LIMIT: float = 1e8
"""Largest accepted condition number of the left factor A."""

DEFAULT_TASKS: dict[int, str] = {
    1: "vx",
    2: "vx,vy",
    3: "position",
    4: "vx,vy,vz,wx",
    5: "vx,vy,vz,wx,wy",
    6: "spatial",
}
"""Task used for an m-dimensional design when none is given."""


def line_residuals(J: ArrayLike, joint_types: str | None = None) -> FloatArray:
    """Per-column violation of the joint-line conditions of a 6 x n spatial Jacobian.

    Revolute: max(| |z|^2 - 1 |, |m . z|); prismatic: max(|z_ang|, | |v|^2 - 1 |).
    """
    A = _float_array(J, "spatial Jacobian")
    if A.ndim != 2 or A.shape[0] != 6:
        raise DesignError(f"a spatial Jacobian has 6 rows; got shape {A.shape}")
    n = A.shape[1]
    types = "R" * n if joint_types is None else joint_types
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


def _check_design(J0: ArrayLike, task: Task) -> FloatArray:
    A = _float_array(J0, "the design Jacobian")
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
        restarts: Number of random starts (least-squares cases).

    Returns:
        The realisation; ``found`` is False (with the best residual) when none was found.

    Raises:
        DesignError: Bad shapes, a singular J0, unknown moments or joint types, restarts < 1
            or a seed that is not an integer >= 0.
    """
    T = Task.parse(task)
    A0 = _check_design(J0, T)
    m, n = A0.shape
    types = "R" * n if joint_types is None else str(joint_types).strip().upper()
    if len(types) != n or any(t not in "RP" for t in types):
        raise DesignError(f"joint_types must be {n} letters R or P; got {joint_types!r}")
    if moments not in ("unit", "zero"):
        raise DesignError(f"unknown moments {moments!r}; valid: unit, zero")
    if isinstance(restarts, bool) or not isinstance(restarts, (int, np.integer)) or restarts < 1:
        raise DesignError(f"restarts must be an integer >= 1; got {restarts!r}")
    seed = _check_int(seed, "seed", 0)
    task_idx = list(T.indices)
    free_idx = [i for i in range(6) if i not in task_idx]

    def done(L: FloatArray, A: FloatArray, method: str, attempts: int, note: str) -> Realization:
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

    sorted_idx = sorted(task_idx)
    if sorted_idx == [0, 1, 2] and "P" not in types:
        rms = sqrt(float(np.mean((A0**2).sum(axis=0))))
        A = np.eye(3) / rms
        L = np.zeros((6, n))
        L[task_idx] = A @ A0
        for j in range(n):
            L[3:, j] = _perpendicular(L[:3, j])
        return done(
            L,
            A,
            "closed-form",
            1,
            "position task: moments = A J0 (rms 1 m), axes perpendicular unit vectors",
        )
    norms = np.linalg.norm(A0, axis=0)
    if sorted_idx == [3, 4, 5] and "P" not in types and np.ptp(norms) <= 1e-12 * norms.max():
        A = np.eye(3) / norms.mean()
        L = np.zeros((6, n))
        L[task_idx] = A @ A0
        if moments == "unit":
            for j in range(n):
                L[:3, j] = _perpendicular(L[3:, j])
        return done(
            L,
            A,
            "closed-form",
            1,
            f"orientation task with equal column norms: axes = "
            f"J0 / |J0_i|, moments {'unit, perpendicular' if moments == 'unit' else '0'}",
        )

    from scipy.optimize import least_squares

    rng = np.random.default_rng(seed)
    best: tuple[float, FloatArray, FloatArray] | None = None
    attempts = 0
    rms = sqrt(float(np.mean((A0**2).sum(axis=0))))
    for _ in range(restarts):
        attempts += 1
        Q, _r = np.linalg.qr(rng.standard_normal((m, m)))
        A_init = Q / rms * rng.uniform(0.5, 1.0)
        F_init = rng.standard_normal((len(free_idx), n)) * 0.5
        x0 = np.concatenate([A_init.ravel(), F_init.ravel()])
        args = (A0, task_idx, free_idx, types)
        sol = least_squares(
            _residual_vector,
            x0,
            args=(*args, 1e-3, x0),
            method="trf",
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
            max_nfev=2000,
        )
        sol = least_squares(
            _residual_vector,
            sol.x,
            args=(*args, 0.0, sol.x),
            method="trf",
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
            max_nfev=2000,
        )
        A = sol.x[: m * m].reshape(m, m)
        F = sol.x[m * m :].reshape(len(free_idx), n)
        L = np.empty((6, n))
        L[task_idx] = A @ A0
        L[free_idx] = F
        res = float(np.max(line_residuals(L, types)))
        cond = float(np.linalg.cond(A))
        score = res if cond <= COND_LIMIT else np.inf
        if best is None or score < best[0]:
            best = (score, L, A)
        if score <= LINE_RESIDUAL_TOL:
            break
    assert best is not None  # restarts >= 1
    return done(
        best[1],
        best[2],
        "least-squares",
        attempts,
        f"least squares on A ({m} x {m}) and {len(free_idx)} free row(s), seed {seed}",
    )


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
    from scipy.optimize import least_squares

    T = Task.parse(task)
    A0 = _check_design(J0, T)
    m, n = A0.shape
    types = "R" * n if joint_types is None else str(joint_types).strip().upper()
    if len(types) != n or any(t not in "RP" for t in types):
        raise DesignError(f"joint_types must be {n} letters R or P; got {joint_types!r}")
    task_idx = list(T.indices)
    free_idx = [i for i in range(6) if i not in task_idx]
    k = m * m

    def fun(x: FloatArray, w: float) -> FloatArray:
        base = _residual_vector(x, A0, task_idx, free_idx, types, 0.0, x)
        s = np.linalg.svd(x[:k].reshape(m, m), compute_uv=False)
        return np.concatenate([base, w * np.log(s / np.exp(np.mean(np.log(s))))])

    rng = np.random.default_rng(_check_int(seed, "seed", 0))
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


# --------------------------------------------------------------------------- designs
@dataclass(frozen=True)
class Design:
    """A designed arm: the design Jacobian, its fault tolerance, and its DH table.

    Attributes:
        name: Short description (``"equal-ft"``, ``"wrist"``, ``"optimize"``, ...).
        m: Task dimension.
        n: Joints.
        f: Failures the design is judged for.
        task: The task (rows of the spatial Jacobian).
        task_jacobian: (m, n) design rows.
        jacobian: (6, n) spatial Jacobian of joint lines at the nominal configuration, or
            None when no realisation was found.
        value: Worst-case relative manipulability over all f-sets (from the design matrix).
        bound: sqrt(C(r, f)/C(n, f)) (4.37).
        table: The standard DH table, or None when not realised.
        q_nominal: (n,) nominal joint values [rad, m], or None.
        exists: For equal-ft designs: the existence answer (else None).
        reason: Why the design is what it is (existence reasoning, optimiser result, ...).
        realized: Whether the design was turned into an arm.
        notes: Further remarks (realisation search, projections, ...).
    """

    name: str
    m: int
    n: int
    f: int
    task: Task
    task_jacobian: FloatArray
    jacobian: FloatArray | None
    value: float
    bound: float
    table: DHTable | None
    q_nominal: FloatArray | None
    exists: EqualFTExistence | None = None
    reason: str = ""
    realized: bool = False
    notes: tuple[str, ...] = field(default=())

    def write(self, path: str | os.PathLike[str], *, force: bool = False) -> tuple[Path, Path]:
        """Write the URDF and its SRDF (``<stem>.srdf``, group_state ``nominal``, the task).

        :class:`ftpin.Arm` (and ``ftpin analyze``) load the nominal configuration and the
        design's task from the SRDF by default.

        Raises:
            DesignError: The design was not realised as an arm.
            OutputExistsError: A file exists and ``force`` is false.
        """
        if self.table is None:
            raise DesignError(
                f"the {self.name} design ({self.m} x {self.n}) was not realised as an arm, so "
                "there is no URDF to write: " + (self.notes[-1] if self.notes else self.reason)
            )
        from ftpin.io.urdf.emit import write

        urdf, srdf = write(self.table, path, force=force, task=self.task)
        if srdf is None:  # pragma: no cover - write(srdf=True) always returns one
            raise DesignError("the SRDF was not written")
        return urdf, srdf

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary with the keys of the design commands' ``--json`` output."""
        return {
            "design": self.name,
            "exists": None if self.exists is None else self.exists.exists,
            "reason": self.reason,
            "m": self.m,
            "n": self.n,
            "f": self.f,
            "task": list(self.task.rows),
            "task_jacobian": self.task_jacobian.tolist(),
            "jacobian": None if self.jacobian is None else self.jacobian.tolist(),
            "value": self.value,
            "bound": self.bound,
            "q_nominal": None if self.q_nominal is None else self.q_nominal.tolist(),
            "realized": self.realized,
            "dh": None if self.table is None else self.table.rows(),
            "notes": list(self.notes),
            "existence": None if self.exists is None else self.exists.to_dict(),
        }

    def text(self) -> str:
        """Readable summary."""
        lines = [
            f"{self.name} design: m = {self.m} ({', '.join(self.task.rows)}), n = {self.n}, "
            f"f = {self.f}",
            f"worst-case relative manipulability {self.value:.6f} (bound {self.bound:.6f})",
        ]
        if self.reason:
            lines.append(self.reason)
        lines += list(self.notes)
        if self.table is not None:
            lines.append(str(self.table))
        else:
            lines.append("not realised as an arm (no DH table / URDF)")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.text()


def _value(J: FloatArray, f: int) -> float:
    return float(worst_case(J, f).value)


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
) -> Design:
    """Realise an abstract m x n design as an arm (lines -> standard DH) and package it.

    The task rows of the realised spatial Jacobian have the null space of J (checked to
    1e-9); when no realisation is found the Design has ``table=None`` and says why.

    Raises:
        DesignError: A bad or singular J, or f outside 1..n - m (f > n - m leaves fewer
            joints than task dimensions).
    """
    T = Task.parse(task)
    J0 = _check_design(J, T)
    m, n, f = _check_mnf(J0.shape[0], J0.shape[1], f)
    value = _value(J0, f)
    bound = worst_case_bound(n, m, f)
    real = realize_jacobian(
        J0, T, joint_types=joint_types, moments=moments, seed=seed, restarts=restarts
    )
    notes = [f"realisation: {real.message}"]
    if not real.found:
        return Design(
            name=name,
            m=m,
            n=n,
            f=f,
            task=T,
            task_jacobian=J0,
            jacobian=None,
            value=value,
            bound=bound,
            table=None,
            q_nominal=None,
            exists=exists,
            reason=reason,
            realized=False,
            notes=tuple(notes),
        )
    P0 = null_projector(J0)
    P1 = null_projector(real.task_jacobian)
    if float(np.max(np.abs(P0 - P1))) > 1e-9:  # pragma: no cover - guarded by construction
        raise DesignError("internal: the realised task rows lost the design's null space")
    table = _table_from_lines(real.jacobian, real.joint_types, name=robot_name)
    q_nom = table.q_nominal
    if float(np.max(np.abs(table.jacobian(q_nom) - real.jacobian))) > 1e-9:  # pragma: no cover
        raise DesignError("internal: the DH table does not reproduce the realised lines")
    return Design(
        name=name,
        m=m,
        n=n,
        f=f,
        task=T,
        task_jacobian=real.task_jacobian,
        jacobian=real.jacobian,
        value=_value(real.task_jacobian, f),
        bound=bound,
        table=table,
        q_nominal=q_nom,
        exists=exists,
        reason=reason,
        realized=True,
        notes=tuple(notes),
    )


def _task_for(m: int, task: str | Task | None, kind: str | None) -> Task:
    if task is not None and kind is not None:
        raise DesignError("give either a task or a kind, not both")
    if kind is not None:
        k = str(kind).strip().lower()
        valid = ("position", "orientation", "spatial", "planar")
        if k not in valid:
            raise DesignError(
                f"unknown kind {kind!r}; valid kinds: {', '.join(valid)} (or give "
                f"a task as rows from {', '.join(ROW_NAMES)})"
            )
        T = Task.parse(k)
    elif task is not None:
        T = Task.parse(task)
    else:
        if m not in DEFAULT_TASKS:
            raise DesignError(f"task dimension m = {m} must be 1..6 for an arm")
        T = Task.parse(DEFAULT_TASKS[m])
    if T.m != m:
        raise DesignError(f"task {T.name!r} has {T.m} rows ({', '.join(T.rows)}) but m = {m}")
    return T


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
) -> Design:
    """The equally fault-tolerant design for (m, n, f), realised as an arm where possible.

    Args:
        m: Task dimension, 1..6.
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

    A mixed revolute/prismatic arm's relative manipulabilities depend on the length unit
    (prismatic rates [m/s] against revolute rates [rad/s]); the design holds in metres.

    Raises:
        DesignError: Bad m, n or f, an unknown kind, or no equal design exists (the message
            carries the reason and points to ``ftpin design optimize``).
    """
    if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 1 <= m <= 6:
        raise DesignError(f"task dimension m must be an integer 1..6; got {m!r}")
    T = _task_for(int(m), task, kind)
    if n is None:
        summary = equal_ft_summary(m, f)
        if summary.n_exists is None:
            n = m + f
        elif summary.n_exists:
            n = summary.n_exists[0]
        else:
            raise DesignError(
                f"no {m} x n Jacobian is equally fault tolerant to {f} failures, for any n: "
                f"{summary.reason} Use 'ftpin design optimize' for the best worst case."
            )
    ex = equal_ft_existence(m, n, f)
    if not ex.exists:
        raise DesignError(
            f"no equally fault-tolerant {m} x {n} design for f = {f}: {ex.reason} "
            "Use 'ftpin design optimize' for the best worst case."
        )
    r = n - m
    if ex.construction == "harmonic":
        N = _con.harmonic_null_space(n, r)
    else:
        N = _con.etf_null_space(m, n)
    J0 = _con.task_jacobian_from_null_space(N)
    if not realise:
        return Design(
            name="equal-ft",
            m=m,
            n=n,
            f=f,
            task=T,
            task_jacobian=J0,
            jacobian=None,
            value=_value(J0, f),
            bound=worst_case_bound(n, m, f),
            table=None,
            q_nominal=None,
            exists=ex,
            reason=ex.reason,
        )
    pre: list[str] = []
    if T.name == "planar" and n <= 20:
        from ftpin.design.existence import planar_sign_vectors

        if not planar_sign_vectors(N):
            pre.append(
                "task planar (vx, vy, wz): the arm is spatial -- no planar nR arm (all axes "
                "along z, so the wz row is +-1) has this null space (no sign vector s with "
                "N^T s = 0; seed after (5.9))"
            )
    jt = str(joint_types).strip()
    explicit = None if jt.lower() in ("auto", "revolute") else jt.upper()
    name = f"ftpin_equal_ft_{m}x{n}"
    d = design_arm(
        J0,
        T,
        f,
        name="equal-ft",
        reason=ex.reason,
        exists=ex,
        moments=moments,
        joint_types=explicit,
        seed=seed,
        restarts=restarts,
        robot_name=name,
    )
    if d.realized or jt.lower() != "auto":
        return dataclasses.replace(d, notes=(*d.notes, *pre))
    notes = [*pre, f"all-revolute {d.notes[-1]}"]
    U = _con.orthonormal_complement(N)
    for quad in _dependent_quadruples(U, limit=3):
        order = list(quad) + [i for i in range(n) if i not in quad]
        types = "P" * 4 + "R" * (n - 4)
        Jp = J0[:, order]
        dm = design_arm(
            Jp,
            T,
            f,
            name="equal-ft",
            reason=ex.reason,
            exists=ex,
            moments=moments,
            joint_types=types,
            seed=seed,
            restarts=restarts,
            robot_name=name,
        )
        note = (
            f"mixed: prismatic joints along frame vectors {[q + 1 for q in quad]} (linearly "
            f"dependent, spanning 3 dimensions), moved to the base (columns reordered "
            f"{[k + 1 for k in order]}), {types}: {dm.notes[-1]}"
        )
        notes.append(note)
        if dm.realized:
            return dataclasses.replace(
                dm,
                notes=(
                    *notes,
                    "relative manipulabilities of this mixed arm hold with prismatic rates in m/s",
                ),
            )
    return dataclasses.replace(d, notes=tuple(notes))


def _dependent_quadruples(U: FloatArray, limit: int) -> list[tuple[int, ...]]:
    """Up to ``limit`` sets of 4 rows of U (n x 6) spanning only 3 dimensions."""
    from itertools import combinations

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


def measure_urdf(path: str | os.PathLike[str], task: str | Task, f: int) -> FloatArray:
    """Relative manipulabilities of every f-set, measured on a URDF in Pinocchio.

    Loads the URDF with :class:`ftpin.arm.Arm` (its SRDF gives the nominal configuration)
    and evaluates the task Jacobian there (``LOCAL_WORLD_ALIGNED`` at the tool frame).

    Returns:
        (C(n, f),) in the order of :func:`ftpin.indices.failure_sets`.
    """
    from ftpin.arm import Arm

    arm = Arm.from_urdf(Path(path))
    return relative_manipulabilities(arm.jacobian(arm.q_ref, task=Task.parse(task)), f)
