"""Task selection: which rows of the spatial Jacobian a task uses.

Rows of the spatial Jacobian are ``vx vy vz wx wy wz``: linear velocity of the tool point,
then angular velocity, both in world axes (Pinocchio ``LOCAL_WORLD_ALIGNED``, docs/theory.md §1).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ftpin.errors import TaskError

__all__ = ["ROW_NAMES", "TASKS", "Task", "task_rows"]

ROW_NAMES: tuple[str, ...] = ("vx", "vy", "vz", "wx", "wy", "wz")
"""Names of the six rows of the spatial Jacobian, in order."""

TASKS: dict[str, tuple[str, ...]] = {
    "spatial": ROW_NAMES,
    "position": ("vx", "vy", "vz"),
    "orientation": ("wx", "wy", "wz"),
    "planar": ("vx", "vy", "wz"),
}
"""Named tasks and the rows they select."""


@dataclass(frozen=True)
class Task:
    """A selection of spatial Jacobian rows.

    Attributes:
        name: A named task (``spatial``, ``position``, ``orientation``, ``planar``) or the
            comma list of rows, e.g. ``"vx,vy"``.
        rows: The selected row names, in the order given.
    """

    name: str
    rows: tuple[str, ...]

    @property
    def indices(self) -> tuple[int, ...]:
        """Row indices into the 6-row spatial Jacobian."""
        return tuple(ROW_NAMES.index(r) for r in self.rows)

    @property
    def m(self) -> int:
        """Task dimension (number of rows)."""
        return len(self.rows)

    @classmethod
    def parse(cls, task: str | Sequence[str] | Task) -> Task:
        """Build a task from a name, a comma list of rows, or a sequence of row names.

        Raises:
            TaskError: When a row name does not exist, a row is repeated, or ``task`` is not
                a string, a sequence of strings or a :class:`Task` (e.g. ``123``, ``None``).
        """
        if isinstance(task, Task):
            return task
        if not isinstance(task, str) and not (
            isinstance(task, Sequence) and all(isinstance(r, str) for r in task)
        ):
            raise TaskError(
                "a task is a name, a comma list of rows or a sequence of row names "
                f"({', '.join(TASKS)}; rows {', '.join(ROW_NAMES)}); got {task!r} "
                f"of type {type(task).__name__}"
            )
        if isinstance(task, str):
            key = task.strip().lower()
            if key in TASKS:
                return cls(key, TASKS[key])
            rows = [r.strip().lower() for r in key.split(",") if r.strip()]
        else:
            rows = [str(r).strip().lower() for r in task]
        name = ",".join(rows)
        if tuple(rows) in TASKS.values():  # "vx,vy,vz" is the task "position"
            name = next(k for k, v in TASKS.items() if v == tuple(rows))
        if not rows:
            raise TaskError(
                f"empty task {task!r}; use one of {', '.join(TASKS)} or rows "
                f"from {', '.join(ROW_NAMES)}"
            )
        bad = [r for r in rows if r not in ROW_NAMES]
        if bad:
            raise TaskError(
                f"unknown task row {bad[0]!r} in task {task!r}; valid tasks: {', '.join(TASKS)}; "
                f"valid rows: {', '.join(ROW_NAMES)} (comma-separated, e.g. 'vx,vy,wz')"
            )
        if len(set(rows)) != len(rows):
            raise TaskError(
                f"task {task!r} repeats a row; each of {', '.join(ROW_NAMES)} at most once"
            )
        return cls(name, tuple(rows))


def task_rows(task: str | Sequence[str] | Task) -> tuple[int, ...]:
    """Row indices of a task into the spatial Jacobian (see :meth:`Task.parse`)."""
    return Task.parse(task).indices
