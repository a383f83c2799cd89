"""Bounds on every input, enforced before work starts.

Each limit is a module constant with its unit in the comment. A message that refuses an input
names the limit, what the input would cost, and how to raise it where raising makes sense
(see :func:`limit_error`). The README's "Limits" section lists them.
"""

from __future__ import annotations

from ftpin.errors import FtpinError

__all__ = [
    "MAX_BATCH_MB",
    "MAX_FAILURE_SETS",
    "MAX_MAP_GRID_POINTS",
    "MAX_SAMPLE_VALUES",
    "MAX_STATISTICS_MB",
    "LimitError",
    "limit_error",
]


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
MAX_SAMPLE_VALUES: int = 50_000_000
"""Joint values one ``Arm.sample`` call returns (count x n; 8 bytes each: 400 MB) [values]."""

MAX_FAILURE_SETS: int = 200_000
"""Failure sets of one analysis: sum over k = 1..f of C(n, k) (each set is analysed locked
and free-swinging at every configuration; a single-configuration report holds two result
objects per set) [sets]."""

MAX_BATCH_MB: int = 2_000
"""Memory a :class:`~ftpin.analysis.BatchReport` may keep, estimated before work starts from
its arrays per configuration (q, J, H and about seven numbers per failure set) [MB]; larger
batches stream with ``iter_analyze`` or ``sample_statistics``."""

MAX_STATISTICS_MB: int = 2_000
"""Memory the sample statistics keep: one float64 per configuration and summary index (for
exact quantiles) [MB]."""

MAX_MAP_GRID_POINTS: int = 4_000_000
"""Grid points of one configuration map (gx x gy) [configurations]."""

# --- design: optimiser restarts, sizes, families ---------------------------------------------

# --- viewer: swing time, animation frames, HTML size ------------------------------------------

# --- workspace: grid cells, lock angles, samples ---------------------------------------------

# --- execution: workers, chunks -------------------------------------------------------------
