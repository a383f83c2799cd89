"""Task points: the points a set of safe lock angles must keep reachable.

:func:`task_points` reads them from a box ``x0:x1,y0:y1[,z0:z1]``, a joint trajectory (its tool
path), a tool path, or the FTW cells of a saved workspace; :func:`as_task_points` checks points
given as an array. Either way they become a :class:`ftpin.motion.ToolPath` on positional task
rows (its samples are the points), which the tracker can target.
"""

from __future__ import annotations

import math
import os
import zipfile

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.errors import FtpinError
from ftpin.io.files import shown_path
from ftpin.limits import MAX_LOCK_TESTS, limit_error
from ftpin.motion.path import ToolPath, read_path
from ftpin.motion.trajectory import read_trajectory
from ftpin.tasks import Task
from ftpin.workspace.grid import POSITION_ROWS
from ftpin.workspace.stored import load_workspace

__all__ = ["as_task_points", "task_points"]

FloatArray = NDArray[np.float64]


def task_points(
    arm: Arm,
    source: str | os.PathLike[str],
    *,
    task: str | Task | None = None,
    resolution: float | None = None,
) -> ToolPath:
    """The task points of ``source``:

    * a box ``"x0:x1,y0:y1[,z0:z1]"`` [m]: its grid points at ``resolution`` (default a tenth
      of its longest side), in the rows of its coordinates (``vx,vy`` or ``position``);
    * a joint trajectory (``.csv`` ``t,<joint names>``, ``.npy``, ``.npz`` with ``t``, ``q``):
      the tool path it traces, in ``task`` (default the arm's positional rows);
    * a tool path ``.csv`` ``t,x,y[,z]``: its points;
    * a workspace ``.npz`` (``ftpin workspace ROBOT --npz``): the centres of its FTW cells.

    Raises:
        FtpinError: A malformed box or resolution, an empty box or FTW; the readers' errors
            (:class:`TrajectoryError`, :class:`ftpin.workspace.WorkspaceFileError`).
        LimitError: A box of more than :data:`ftpin.limits.MAX_LOCK_TESTS` points.
    """
    text = os.fspath(source)
    if isinstance(text, str) and ":" in text and not os.path.exists(text):
        return _box(text, resolution)
    shown = shown_path(text)
    suffix = os.path.splitext(text)[1].lower()
    if suffix == ".npz" and _members(text) >= {"w.npy", "ftw.npy"}:
        ws = load_workspace(text)
        ws.check_arm(arm, shown)
        rows = Task.parse([POSITION_ROWS[a] for a in ws.grid.axes])
        if not np.any(ws.ftw):
            raise FtpinError(f"{shown}: the failure-tolerant workspace is empty; no task points")
        return as_task_points(arm, ws.world_points(ws.ftw), rows)
    if suffix == ".csv" and _csv_header(text)[1:2] in (["x"], ["y"], ["z"]):
        return as_task_points(arm, read_path(text), task)
    traj = read_trajectory(text, arm)
    return ToolPath.traced(arm, traj, task if task is not None else _positional(arm))


def _members(path: str) -> set[str]:
    try:
        with zipfile.ZipFile(path) as z:
            return set(z.namelist())
    except (OSError, zipfile.BadZipFile, ValueError):
        return set()  # the trajectory reader says what is wrong


def _csv_header(path: str) -> list[str]:
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.strip() and not line.lstrip().startswith("#"):
                    return [c.strip().lower() for c in line[:10_000].split(",")]
    except OSError:
        pass  # the reader says what is wrong
    return []


def _box(text: str, resolution: float | None) -> ToolPath:
    """Grid points of a box ``x0:x1,y0:y1[,z0:z1]`` [m] (module docstring of the reader)."""
    parts = [p.split(":") for p in text.split(",")]
    try:
        spans = [(float(a), float(b)) for a, b in parts]
    except ValueError:
        spans = []
    if len(spans) not in (2, 3) or not all(
        math.isfinite(a) and math.isfinite(b) and a <= b for a, b in spans
    ):
        raise FtpinError(
            f"box {text!r}: give x0:x1,y0:y1 or x0:x1,y0:y1,z0:z1 in metres, each lo <= hi"
        )
    h = (max(b - a for a, b in spans) / 10 or 1.0) if resolution is None else resolution
    if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
        raise FtpinError(f"the box resolution must be a positive length [m]; got {h!r}")
    counts = [math.floor((b - a) / h + 1e-9) + 1 for a, b in spans]
    if math.prod(counts) > MAX_LOCK_TESTS:
        raise limit_error(f"the points of box {text!r}", f"{math.prod(counts):,}", "MAX_LOCK_TESTS")
    axes = [a + h * np.arange(c) for (a, _), c in zip(spans, counts, strict=True)]
    grid = np.stack([m.ravel() for m in np.meshgrid(*axes, indexing="ij")], axis=1)
    P = np.zeros((grid.shape[0], 3))
    P[:, : len(spans)] = grid
    return _as_points_rows(P, Task.parse(["vx", "vy", "vz"][: len(spans)]))


def as_task_points(arm: Arm, points: ToolPath | ArrayLike, task: str | Task | None) -> ToolPath:
    """``points`` (a :class:`ToolPath`, or world positions ``(N, 3)`` [m]) as a tool path on
    positional rows (``task``, default the path's, else the arm's positional rows).

    Raises:
        FtpinError: Not finite positions (N, 3), no points, or an orientation row.
    """
    if isinstance(points, ToolPath):
        P, tk = points.positions, points.task if task is None else Task.parse(task)
    else:
        P = np.asarray(points, dtype=float)
        if P.ndim != 2 or P.shape[1] != 3 or not np.all(np.isfinite(P)):
            raise FtpinError(f"points must be finite world positions (N, 3) [m]; got {P.shape}")
        tk = Task.parse(task) if task is not None else _positional(arm)
    if not set(tk.rows) <= set(POSITION_ROWS):
        raise FtpinError(
            f"safe lock angles match task points in positional rows ({', '.join(POSITION_ROWS)}); "
            f"got {', '.join(tk.rows)}"
        )
    return _as_points_rows(P, tk)


def _positional(arm: Arm) -> Task:
    """The positional rows of the arm's task (``position`` when it has none)."""
    rows = [r for r in Task.parse(arm.default_task).rows if r in POSITION_ROWS]
    return Task.parse(rows or "position")


def _as_points_rows(P: FloatArray, task: Task) -> ToolPath:
    if P.shape[0] == 0:
        raise FtpinError("no task points")
    t = np.arange(P.shape[0], dtype=float)
    R = np.broadcast_to(np.eye(3), (P.shape[0], 3, 3)).copy()
    return ToolPath(t, np.array(P, dtype=float), R, task)
