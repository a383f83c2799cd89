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

MAX_CONFIGURATIONS: int = 100_000_000
"""Configurations of one statistics run (``ftpin analyze --samples N``) [configurations]: about
10 minutes on one core for the Panda at f = 2 (1e6 take 6.3 s); run larger studies as several
runs with different seeds."""

MAX_FAILURE_SETS: int = 100_000
"""Locked-joint failure sets evaluated per configuration, sum over k = 1..f of C(n, k) [sets]:
30 joints allow f <= 4 (31 930 sets); f = 15 on 30 joints would be 1.55e8."""

MAX_SEED: int = 2**64 - 1
"""Largest random seed [1]; a seed is an integer 0..2**64 - 1 (numpy's generators take
non-negative integers only)."""

# --- design: optimiser restarts, sizes, families ---------------------------------------------

MAX_RESTARTS: int = 1_000
"""Random starts of the optimiser and of the realisation search [starts]."""

MAX_DESIGN_JOINTS: int = 32
"""Joints n of a designed (optimised or equally fault-tolerant) m x n Jacobian [joints]."""

MAX_FAMILY_LIMIT: int = 1_000_000
"""Structures ``ftpin design family --limit`` prints [structures]."""

# --- viewer: swing time, animation frames, HTML size ------------------------------------------

MAX_SWING_TIME = 60.0  # [s] simulated time of a free-swinging animation

# --- workspace: grid cells, lock angles, samples ---------------------------------------------

# --- execution: workers, chunks -------------------------------------------------------------
