"""The exceptions of the motion layer (:mod:`ftpin.motion`, :mod:`ftpin.pink`)."""

from __future__ import annotations

from ftpin.errors import FtpinError

__all__ = ["PlanningError", "TrajectoryError"]


class TrajectoryError(FtpinError, ValueError):
    """A joint trajectory or a tool path is malformed: unknown or missing joints in the
    header, time not increasing, NaN, a start outside the joint limits, too many samples.

    Attributes:
        source: The file, or ``"the trajectory"`` / ``"the tool path"`` for arrays.
        row: The 0-based sample at fault, or ``None``.
        joint: The joint (or column) at fault, or ``""``.
    """

    def __init__(
        self,
        message: str,
        *,
        source: str = "the trajectory",
        row: int | None = None,
        joint: str = "",
    ) -> None:
        # messages of the shared parsers name the file already
        super().__init__(message if message.startswith(source) else f"{source}: {message}")
        self.source = source
        self.row = row
        self.joint = joint


class PlanningError(FtpinError, RuntimeError):
    """The planner cannot track the tool path within the joint limits from the given start.

    Attributes:
        sample: The 0-based path sample it could not reach.
        reason: What stopped it (a joint limit, a singularity, no convergence).
    """

    def __init__(self, message: str, *, sample: int, reason: str) -> None:
        super().__init__(message)
        self.sample = sample
        self.reason = reason
