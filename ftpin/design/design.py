"""The designed arm: :class:`Design`, what every designer returns, its task and its URDF.

A design is an abstract m x n task Jacobian judged by its worst-case relative manipulability
(docs/theory.md §4), realised as an arm where possible
(:func:`ftpin.design.realization.design_arm`), written as URDF + SRDF and re-measured in
Pinocchio (:func:`measure_urdf`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.design.existence import EqualFTExistence
from ftpin.design.result import plain
from ftpin.dh import DHTable
from ftpin.errors import DesignError
from ftpin.indices import relative_manipulabilities, worst_case, worst_case_bound
from ftpin.io.urdf.emit import write
from ftpin.io.urdf.links import LinkTubes
from ftpin.tasks import ROW_NAMES, Task

__all__ = ["DEFAULT_TASKS", "Design", "matrix_design", "measure_urdf", "task_for"]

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
        value: Worst-case relative manipulability over all f-sets (from the design matrix).
        bound: sqrt(C(r, f)/C(n, f)) (4.37).
        jacobian: (6, n) spatial Jacobian of joint lines at the nominal configuration, or
            None when no realisation was found.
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
    value: float
    bound: float
    jacobian: FloatArray | None = None
    table: DHTable | None = None
    q_nominal: FloatArray | None = None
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
        made_of = (tubes or self.tubes).emit_options()
        urdf, srdf = write(self.table, path, force=force, task=self.task, **made_of)
        return urdf, cast(Path, srdf)  # write(srdf=True) always returns its path

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary with the keys of the design commands' ``--json`` output."""
        same = ("reason", "m", "n", "f", "task", "task_jacobian", "jacobian", "value", "bound")
        table = self.table
        return {
            "design": self.name,
            "exists": None if self.exists is None else self.exists.exists,
            **{k: plain(getattr(self, k)) for k in (*same, "q_nominal", "realized")},
            "dh": None if table is None else table.rows(),
            "notes": list(self.notes),
            "existence": plain(self.exists),
            "links": None if table is None else self.tubes.to_dict(table),
        }

    def __str__(self) -> str:
        """Readable summary: the design, its value, reasons and notes, the table and links."""
        lines = [
            f"{self.name} design: m = {self.m} ({', '.join(self.task.rows)}), n = {self.n}, "
            f"f = {self.f}",
            f"worst-case relative manipulability {self.value:.6f} (bound {self.bound:.6f})",
            *([self.reason] if self.reason else []),
            *self.notes,
        ]
        if self.table is None:
            return "\n".join([*lines, "not realised as an arm (no DH table / URDF)"])
        return "\n".join([*lines, str(self.table), self.tubes.describe(self.table)])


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
    value, bound = float(worst_case(J, f).value), worst_case_bound(n, m, f)
    tubes = LinkTubes() if tubes is None else tubes
    return Design(
        name, m, n, f, task, J, value, bound, exists=exists, reason=reason, notes=notes, tubes=tubes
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


def measure_urdf(path: str | os.PathLike[str], task: str | Task, f: int) -> FloatArray:
    """Relative manipulabilities of every f-set, measured on a URDF in Pinocchio.

    Loads the URDF with :class:`ftpin.arm.Arm` (its SRDF gives the nominal configuration)
    and evaluates the task Jacobian there (``LOCAL_WORLD_ALIGNED`` at the tool frame).

    Returns:
        (C(n, f),) in the order of :func:`ftpin.indices.failure_sets`.
    """
    arm = Arm.from_urdf(Path(path))
    return relative_manipulabilities(arm.jacobian(arm.q_ref, task=Task.parse(task)), f)
