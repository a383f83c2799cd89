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

MAX_SWING_TIME = 60.0  # [s] simulated time of a free-swinging animation
MAX_FRAME_RATE = 240.0  # [1/s] animation frame rate
MAX_ANIMATION_FRAMES = 7200  # frames of one animation part (swing time x frame rate)
MAX_SWING_STEPS = 1_000_000  # RK4 steps of one free swing (frames x substeps)
MAX_SELF_MOTION_STEPS = 10_000  # integration steps (= frames) of a self-motion, each way
MAX_MESH_BYTES = 50_000_000  # [B] one mesh file a view reads and embeds (Panda's largest: 1.7 MB)

# --- workspace: grid cells, lock angles, samples ---------------------------------------------

# --- execution: workers, chunks -------------------------------------------------------------
