"""From an abstract task Jacobian to an arm: designs, their DH tables and their URDF.

Fault tolerance depends only on null(J) (docs/theory.md §2); :mod:`ftpin.design.realization`
finds valid joint lines whose task rows have the null space of an abstract design.
:func:`design_arm` turns the spatial lines into a standard DH table (from the lines' common
normals, :func:`ftpin.design.synthesis.dh_from_lines`, any n >= 1), :func:`equal_ft_design`
builds the equally fault-tolerant designs end to end, and :func:`measure_urdf` re-measures an
emitted URDF in Pinocchio.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import check_int
from ftpin.design import constructions as _con
from ftpin.design.existence import (
    EqualFTExistence,
    check_mnf,
    equal_ft_existence,
    equal_ft_summary,
    planar_sign_vectors,
)
from ftpin.design.realization import check_design, realize_jacobian
from ftpin.design.synthesis import table_from_lines
from ftpin.dh import DHTable
from ftpin.errors import DesignError
from ftpin.indices import null_projector, relative_manipulabilities, worst_case, worst_case_bound
from ftpin.io.urdf.emit import write
from ftpin.io.urdf.links import LinkTubes
from ftpin.tasks import ROW_NAMES, Task

__all__ = [
    "DEFAULT_TASKS",
    "Design",
    "design_arm",
    "equal_ft_design",
    "matrix_design",
    "measure_urdf",
    "task_for",
]

FloatArray = NDArray[np.float64]

DEFAULT_TASKS: dict[int, str] = {
    1: "vx",
    2: "vx,vy",
    3: "position",
    4: "vx,vy,vz,wx",
    5: "vx,vy,vz,wx,wy",
    6: "spatial",
}
"""Task used for an m-dimensional design when none is given."""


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
        tubes: What the emitted links are made of (material, tube radius and wall, motors);
            their inertia follows from it (:class:`ftpin.io.urdf.links.LinkTubes`).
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
    tubes: LinkTubes = field(default_factory=LinkTubes)

    def write(
        self, path: str | os.PathLike[str], *, force: bool = False, tubes: LinkTubes | None = None
    ) -> tuple[Path, Path]:
        """Write the URDF and its SRDF (``<stem>.srdf``, group_state ``nominal``, the task).

        :class:`ftpin.Arm` (and ``ftpin analyze``) load the nominal configuration and the
        design's task from the SRDF by default. The links' inertia comes from ``tubes``
        (default :attr:`tubes`), stated in the URDF's comment.

        Raises:
            DesignError: The design was not realised as an arm.
            OutputExistsError: A file exists and ``force`` is false.
        """
        if self.table is None:
            raise DesignError(
                f"the {self.name} design ({self.m} x {self.n}) was not realised as an arm, so "
                "there is no URDF to write: " + (self.notes[-1] if self.notes else self.reason)
            )
        made_of = self.tubes if tubes is None else tubes
        urdf, srdf = write(self.table, path, force=force, task=self.task, **made_of.emit_options())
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
            "links": None if self.table is None else self.tubes.to_dict(self.table),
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
            lines.append(self.tubes.describe(self.table))
        else:
            lines.append("not realised as an arm (no DH table / URDF)")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.text()


def _value(J: FloatArray, f: int) -> float:
    return float(worst_case(J, f).value)


def matrix_design(
    name: str,
    task: Task,
    J: FloatArray,
    f: int,
    *,
    exists: EqualFTExistence | None = None,
    reason: str = "",
    notes: tuple[str, ...] = (),
    tubes: LinkTubes | None = None,
) -> Design:
    """The design of the checked m x n task Jacobian ``J`` not (yet) realised as an arm:
    ``value`` its worst-case relative manipulability over f failures, ``bound`` the
    equal-design bound sqrt(C(r, f) / C(n, f)) (docs/theory.md §4), no table.
    """
    m, n = J.shape
    return Design(
        name=name,
        m=m,
        n=n,
        f=f,
        task=task,
        task_jacobian=J,
        jacobian=None,
        value=_value(J, f),
        bound=worst_case_bound(n, m, f),
        table=None,
        q_nominal=None,
        exists=exists,
        reason=reason,
        realized=False,
        notes=notes,
        tubes=LinkTubes() if tubes is None else tubes,
    )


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
    T = Task.parse(task)
    J0 = check_design(J, T)
    _, _, f = check_mnf(J0.shape[0], J0.shape[1], f)
    real = realize_jacobian(
        J0, T, joint_types=joint_types, moments=moments, seed=seed, restarts=restarts
    )
    unrealised = matrix_design(
        name,
        T,
        J0,
        f,
        exists=exists,
        reason=reason,
        notes=(f"realisation: {real.message}",),
        tubes=tubes,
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
        value=_value(real.task_jacobian, f),
        table=table,
        q_nominal=q_nom,
        realized=True,
    )


def task_for(m: int, task: str | Task | None, kind: str | None) -> Task:
    """The task of an m-dimensional design: ``task``, or the one ``kind`` names, or
    :data:`DEFAULT_TASKS` [m] when both are None.

    Raises:
        DesignError: Both given, an unknown kind, or a task that does not have m rows.
    """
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
    tubes: LinkTubes | None = None,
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
        tubes: What the emitted links are made of (default
            :class:`~ftpin.io.urdf.links.LinkTubes`: aluminium tubes sized to the arm).

    A mixed revolute/prismatic arm's relative manipulabilities depend on the length unit
    (prismatic rates [m/s] against revolute rates [rad/s]); the design holds in metres.

    Raises:
        DesignError: Bad m, n or f, an unknown kind, or no equal design exists (the message
            carries the reason and points to ``ftpin design optimize``).
        ftpin.limits.LimitError: n or restarts over their bounds in :mod:`ftpin.limits`.
    """
    if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 1 <= m <= 6:
        raise DesignError(f"task dimension m must be an integer 1..6; got {m!r}")
    m = int(m)
    T = task_for(m, task, kind)
    check_int(restarts, "restarts", 1, limit="MAX_RESTARTS", unit="starts")
    ex, N = _equal_null_space(m, n, f)
    n, f = ex.n, ex.f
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


def _equal_null_space(m: int, n: int | None, f: int) -> tuple[EqualFTExistence, FloatArray]:
    """The existence answer for (m, n, f) (n: the smallest that exists when None) and the
    (n, r) null space of its construction.

    Raises:
        DesignError: No equal design exists (the message points to ``ftpin design optimize``).
        ftpin.limits.LimitError: n over :data:`ftpin.limits.MAX_DESIGN_JOINTS`.
    """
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
    n = check_int(n, "number of joints n", 1, limit="MAX_DESIGN_JOINTS", unit="joints")
    ex = equal_ft_existence(m, n, f)
    if not ex.exists:
        raise DesignError(
            f"no equally fault-tolerant {m} x {n} design for f = {f}: {ex.reason} "
            "Use 'ftpin design optimize' for the best worst case."
        )
    if ex.construction == "harmonic":
        return ex, _con.harmonic_null_space(n, n - m)
    return ex, _con.etf_null_space(m, n)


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
    arm = Arm.from_urdf(Path(path))
    return relative_manipulabilities(arm.jacobian(arm.q_ref, task=Task.parse(task)), f)
