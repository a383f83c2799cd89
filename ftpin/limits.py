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

# --- execution: workers, chunks -------------------------------------------------------------
MAX_WORKERS_PER_CORE = 4  # [workers per core] of the machine, for a local cluster (--workers)
MAX_TASKS = 100_000  # [chunks] per map on Dask (the scheduler spends about 1 ms on each)
