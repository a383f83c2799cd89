"""The errors of the workspace unit (one module per unit; all derive from ``FtpinError``).

Each names the input at fault and what would be valid.
"""

from __future__ import annotations

from ftpin.errors import FtpinError

__all__ = [
    "JointRangeError",
    "PlanarArmError",
    "ProbabilityError",
    "ResolutionError",
    "WorkspaceFileError",
]


class JointRangeError(FtpinError, ValueError):
    """Physical or artificial joint ranges that are malformed, empty, reversed or outside
    the physical ones.

    Attributes:
        joint: The joint at fault (empty when the whole specification is).
    """

    def __init__(self, message: str, joint: str = "") -> None:
        super().__init__(message)
        self.joint = joint


class ResolutionError(FtpinError, ValueError):
    """A grid resolution that is not a positive number, or coarser than the arm's reach."""


class PlanarArmError(FtpinError, ValueError):
    """The exact planar method was asked for an arm it does not cover."""


class ProbabilityError(FtpinError, ValueError):
    """A failure probability is not a number in [0, 1], or names a joint the arm lacks."""


class WorkspaceFileError(FtpinError, ValueError):
    """A workspace ``.npz`` file that is unreadable, malformed, or for another arm.

    Attributes:
        path: The file (as shown in the message).
        key: The array at fault (empty when the whole file is).
    """

    def __init__(self, message: str, path: str = "", key: str = "") -> None:
        super().__init__(message)
        self.path = path
        self.key = key
