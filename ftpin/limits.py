"""Bounds on every input, enforced before work starts.

Each limit is a module constant with its unit in the comment. A message that refuses an input
names the limit, what the input would cost, and how to raise it where raising makes sense
(see :func:`limit_error`). The README's "Limits" section lists them.
"""

from __future__ import annotations

from ftpin.errors import FtpinError

__all__ = ["LimitError", "limit_error"]


class LimitError(FtpinError, ValueError):
    """An input exceeds one of the documented bounds in :mod:`ftpin.limits`.

    Attributes:
        limit: the name of the constant in :mod:`ftpin.limits`.
        value: what the input asked for.
        bound: the bound.
    """

    def __init__(self, message: str, *, limit: str, value: object, bound: object) -> None:
        super().__init__(message)
        self.limit = limit
        self.value = value
        self.bound = bound


def limit_error(
    what: str, value: object, limit: str, *, unit: str = "", hint: str = ""
) -> LimitError:
    """A :class:`LimitError` saying ``what`` is ``value`` and over ``ftpin.limits.<limit>``."""
    bound = globals()[limit]
    u = f" {unit}" if unit else ""
    text = f"{what} is {value}{u}, over the limit of {bound}{u} (ftpin.limits.{limit})"
    if hint:
        text += f"; {hint}"
    return LimitError(text, limit=limit, value=value, bound=bound)


# --- files and parsers (io) ------------------------------------------------------------------

# --- arms and URDF size (io, arm) ------------------------------------------------------------

# --- analysis: configurations, failure sets, samples -----------------------------------------

# --- design: optimiser restarts, sizes, families ---------------------------------------------

# --- viewer: swing time, animation frames, HTML size ------------------------------------------

# --- workspace: grid cells, lock angles, samples ---------------------------------------------

MAX_WORKSPACE_CELLS = 40_000_000
"""Cells of a task-space grid (``ftpin.workspace``): the grid over the arm's reach at the
requested resolution [cells]. A 3-D grid of 2.5 cm cells over a 1.5 m reach has ~1.8e6."""

WORKSPACE_BYTES_PER_CELL = 13
"""Bytes the dense per-cell arrays of a workspace computation take [B/cell] (hit grids,
index map, centres); used to say what a refused grid would cost."""

MAX_WORKSPACE_BYTES = 2 * 2**30
"""Memory of the per-cell lock-angle tables of the general workspace method [B]: cells of
W times lock-angle bins of every failure set (one byte each)."""

MAX_LOCK_BINS = 720
"""Lock-angle bins per joint (the resolution of the angle at which a joint locks) [bins]."""

MAX_WORKSPACE_SAMPLES = 2_000_000_000
"""Joint-space samples of one workspace computation [samples]."""

# --- execution: workers, chunks -------------------------------------------------------------
