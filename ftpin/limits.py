"""Bounds on every input, enforced before work starts.

Each limit is a module constant with its unit in the comment. A message that refuses an input
names the limit, what the input would cost, and how to raise it where raising makes sense
(see :func:`limit_error`). The README's "Limits" section lists them.
"""

from __future__ import annotations

from ftpin.errors import FtpinError

__all__ = [
    "MAX_DESIGN_FAILURE_SETS",
    "MAX_DESIGN_JOINTS",
    "MAX_DH_ROWS",
    "MAX_FAMILY_ENTRIES",
    "MAX_FAMILY_GROUPS",
    "MAX_FAMILY_JOINTS",
    "MAX_FAMILY_PERMUTATIONS",
    "MAX_FAMILY_SAMPLES",
    "MAX_POLISH_ITERATIONS",
    "MAX_RESTARTS",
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

# --- design: optimiser restarts, sizes, families ---------------------------------------------

MAX_DH_ROWS: int = 100
"""Rows (joints) of a DH table [rows]; its URDF must stay well inside what Pinocchio loads."""

MAX_DESIGN_JOINTS: int = 32
"""Joints n of a designed (optimised or equally fault-tolerant) m x n Jacobian [joints]."""

MAX_DESIGN_FAILURE_SETS: int = 20_000
"""Failure sets C(n, f) the worst-case optimiser evaluates at every step [sets]."""

MAX_RESTARTS: int = 1_000
"""Random starts of the optimiser and of the realisation search [starts]."""

MAX_POLISH_ITERATIONS: int = 10_000
"""SLSQP iterations of the optimiser's polish step [iterations]."""

MAX_FAMILY_JOINTS: int = MAX_DH_ROWS
"""Joints of a structure family's design [joints]."""

MAX_FAMILY_PERMUTATIONS: int = 362_880
"""Column permutations a structure family enumerates (9!; more are sampled) [permutations]."""

MAX_FAMILY_SAMPLES: int = 1_000_000
"""Column permutations a structure family samples when it does not enumerate [samples]."""

MAX_FAMILY_ENTRIES: int = 20_000_000
"""Sampled permutations times joints a structure family holds in memory (about 0.5 GB)
[entries]."""

MAX_FAMILY_GROUPS: int = 1_000_000
"""Structures a structure family returns (its ``limit``) [structures]."""

# --- viewer: swing time, animation frames, HTML size ------------------------------------------

# --- workspace: grid cells, lock angles, samples ---------------------------------------------

# --- execution: workers, chunks -------------------------------------------------------------
