"""The task-space grid: square (2-D) or cubic (3-D) cells of a stated resolution.

Task-space positions are the arm's positional task rows (``vx``, ``vy``, ``vz``: the tool
point's world coordinates x, y, z). A set in task space is represented on the grid by a
boolean per cell; its area (2-D) or volume (3-D) is the number of cells times the cell
measure h^d (docs/theory.md §7.3).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import limits as ftpin_limits
from ftpin.errors import FtpinError, TaskError
from ftpin.tasks import Task
from ftpin.workspace.errors import ResolutionError

__all__ = ["POSITION_ROWS", "TaskGrid", "check_resolution", "position_axes"]

BYTES_PER_CELL = 13
"""Bytes the dense per-cell arrays of a workspace computation take [B/cell] (hit grids,
index map, centres); used to say what a refused grid would cost."""

FloatArray = NDArray[np.float64]

POSITION_ROWS = ("vx", "vy", "vz")
"""The task rows a workspace can be computed for (the tool point's x, y, z)."""


def position_axes(task: str | Sequence[str] | Task) -> tuple[int, ...]:
    """World axes (0 = x, 1 = y, 2 = z) of a positional task.

    Raises:
        TaskError: The task has an orientation row (names it and the rows that are allowed).
    """
    t = Task.parse(task)
    bad = [r for r in t.rows if r not in POSITION_ROWS]
    if bad:
        raise TaskError(
            f"task {t.name!r} is not positional (row {bad[0]!r}); a workspace is a set of tool "
            f"positions: use the rows {', '.join(POSITION_ROWS)} (e.g. 'position' or 'vx,vy')"
        )
    if len(t.rows) < 2:
        raise TaskError(
            f"task {t.name!r} has one row; a workspace needs two (area) or three (volume) "
            f"of {', '.join(POSITION_ROWS)}"
        )
    return tuple(POSITION_ROWS.index(r) for r in t.rows)


@dataclass(frozen=True)
class TaskGrid:
    """A regular grid of cells in task space.

    Cell i along axis a covers [origin[a] + i h, origin[a] + (i + 1) h).

    Attributes:
        axes: World axes of the task coordinates (e.g. (0, 1) for ``vx,vy``).
        origin: Corner of cell (0, ..., 0) [m], one per task axis.
        resolution: Cell edge h [m].
        shape: Cells per axis.
    """

    axes: tuple[int, ...]
    origin: tuple[float, ...]
    resolution: float
    shape: tuple[int, ...]

    @classmethod
    def around(
        cls, axes: Sequence[int], centre: ArrayLike, radius: float, resolution: float
    ) -> TaskGrid:
        """The grid covering the ball of ``radius`` [m] about ``centre`` (world, (3,)).

        Raises:
            ResolutionError: ``resolution`` is not a positive finite number.
            FtpinError: ``axes`` are not distinct axes 0..2, ``centre`` is not 3 finite
                numbers, or ``radius`` is not a positive finite number.
            LimitError: The grid would have more than ``ftpin.limits.MAX_WORKSPACE_CELLS``.
        """
        h = check_resolution(resolution)
        ax = list(axes)
        if not ax or len(set(ax)) != len(ax) or any(a not in (0, 1, 2) for a in ax):
            raise FtpinError(f"grid axes must be distinct axes 0 (x), 1 (y), 2 (z); got {axes!r}")
        try:
            centre_w = np.asarray(centre, dtype=float)
        except (TypeError, ValueError):
            centre_w = np.full(0, math.nan)
        if centre_w.shape != (3,) or not np.all(np.isfinite(centre_w)):
            raise FtpinError(f"the grid centre must be 3 finite numbers [m]; got {centre!r}")
        real = isinstance(radius, (int, float, np.integer, np.floating))
        if not (real and 0 < radius < math.inf):
            raise FtpinError(
                f"the grid radius must be a positive finite length [m]; got {radius!r}"
            )
        c = centre_w[ax]
        span = 2 * (radius / h)  # finite unless h is tiny next to the radius
        if not math.isfinite(span):
            raise ftpin_limits.limit_error(
                f"a {h:g} m grid over the arm's reach (radius {radius:.3g} m) has over 1e308 "
                f"cells; the cell count",
                "over 1e308",
                "MAX_WORKSPACE_CELLS",
                hint="use a coarser --resolution",
            )
        twice = 2 * radius  # the original formula where it is finite (same cells as before)
        cells = math.ceil(twice / h if math.isfinite(twice) else span) + 2
        total = cells ** len(ax)
        if total > ftpin_limits.MAX_WORKSPACE_CELLS:
            big = total > 10**30  # printed as a power of ten (a float64 overflows past 1e308)
            shown = f"about 1e{len(str(total)) - 1}" if big else str(total)
            mem = (
                f"about 1e{len(str(total * BYTES_PER_CELL // 2**30)) - 1}"
                if big
                else (f"about {total * BYTES_PER_CELL / 2**30:.1f}")
            )
            raise ftpin_limits.limit_error(
                f"a {h:g} m grid over the arm's reach (radius {radius:.3g} m) has {shown} cells "
                f"({mem} GiB); the cell count",
                shown if big else total,
                "MAX_WORKSPACE_CELLS",
                hint="use a coarser --resolution",
            )
        origin = tuple(float(v) for v in c - 0.5 * cells * h)
        return cls(tuple(int(a) for a in axes), origin, h, (cells,) * len(axes))

    @property
    def dim(self) -> int:
        """2 (area) or 3 (volume)."""
        return len(self.axes)

    @property
    def size(self) -> int:
        """Number of cells."""
        return int(np.prod(self.shape))

    @property
    def cell_measure(self) -> float:
        """h^d: area [m^2] or volume [m^3] of one cell."""
        return float(self.resolution**self.dim)

    def index(self, points: FloatArray) -> NDArray[np.int64]:
        """Flat cell index of world points (N, 3); -1 for points outside the grid."""
        P = points[:, list(self.axes)]
        return self._flat(np.floor((P - np.array(self.origin)) / self.resolution).astype(np.int64))

    def _flat(self, ijk: NDArray[np.int64]) -> NDArray[np.int64]:
        """Flat ids of cell coordinates (N, d); -1 outside the grid."""
        inside = np.all((ijk >= 0) & (ijk < np.array(self.shape)), axis=1)
        flat = np.ravel_multi_index(tuple(np.where(inside, ijk.T, 0)), self.shape)
        return np.where(inside, flat, -1)

    def corner_cells(self, points: FloatArray) -> NDArray[np.int64]:
        """Flat ids (N, 2^d) of the cells around the cell corner nearest to each world point
        (N, 3); -1 for cells outside the grid.

        A point is in a set when every one of these cells meets the set (the *corner rule*,
        docs/theory.md §7.3): exact for a set bounded by a plane near the corner (the cell on
        the far side of the plane meets the set only if the corner is in it), where "the
        cell of the point meets the set" widens the set by up to a cell.
        """
        c = np.rint((points[:, list(self.axes)] - np.array(self.origin)) / self.resolution)
        corners = itertools.product((1, 0), repeat=self.dim)
        return np.stack([self._flat(c.astype(np.int64) - np.array(e)) for e in corners], axis=1)

    def subgrid(self, sub: int) -> TaskGrid:
        """The grid ``sub`` times finer whose cell corners include every cell centre of this
        one (shifted by half a fine cell for an odd ``sub``, with one more cell per axis), so
        that the corner rule of :meth:`corner_cells` tests the centres themselves."""
        h = self.resolution / sub
        if sub % 2 == 0:
            return TaskGrid(self.axes, self.origin, h, tuple(n * sub for n in self.shape))
        origin = tuple(o - 0.5 * h for o in self.origin)
        return TaskGrid(self.axes, origin, h, tuple(n * sub + 1 for n in self.shape))

    def centres(self, flat: ArrayLike | None = None) -> FloatArray:
        """Task coordinates (M, d) [m] of cell centres (all cells, or the given flat ids)."""
        ids = np.arange(self.size) if flat is None else np.asarray(flat, dtype=np.int64)
        ijk = np.stack(np.unravel_index(ids, self.shape), axis=1)
        return np.array(self.origin) + (ijk + 0.5) * self.resolution

    def coordinates(self, axis: int) -> FloatArray:
        """Cell-centre coordinates along task axis ``axis`` (0-based among :attr:`axes`)."""
        return np.asarray(
            self.origin[axis] + (np.arange(self.shape[axis]) + 0.5) * self.resolution, dtype=float
        )

    def extent(self, plane: tuple[int, int] = (0, 1)) -> tuple[float, float, float, float]:
        """(left, right, bottom, top) [m] of the cells on the task axes ``plane`` (an image's
        extent)."""
        (x, y), h = (self.coordinates(a) for a in plane), self.resolution
        return (x[0] - h / 2, x[-1] + h / 2, y[0] - h / 2, y[-1] + h / 2)

    def boundary(self, mask: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """Cells of ``mask`` (flat, (size,)) with a face neighbour outside it."""
        m = mask.reshape(self.shape)
        inner = m.copy()
        for a in range(self.dim):
            for shift in (1, -1):
                inner &= np.roll(m, shift, axis=a)
                edge: list[slice | int] = [slice(None)] * self.dim
                edge[a] = 0 if shift == 1 else -1
                inner[tuple(edge)] = False
        return (m & ~inner).reshape(-1)

    def to_dict(self) -> dict[str, object]:
        """JSON description."""
        return {
            "axes": [POSITION_ROWS[a] for a in self.axes],
            "origin": list(self.origin),
            "resolution": self.resolution,
            "shape": list(self.shape),
        }


def check_resolution(resolution: float) -> float:
    """``resolution`` as a positive finite float [m].

    Raises:
        ResolutionError: Not a number, not finite, or <= 0.
    """
    try:
        if isinstance(resolution, (bool, str, bytes)):
            raise TypeError("not a number")
        h = float(resolution)
    except (TypeError, ValueError):
        raise ResolutionError(
            f"resolution must be a number of metres; got {resolution!r}"
        ) from None
    if not math.isfinite(h) or h <= 0:
        raise ResolutionError(f"resolution must be a positive length [m]; got {resolution!r}")
    return h
