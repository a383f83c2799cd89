"""The exceptions of :mod:`ftpin.physics`: a bad gravity vector or integration setting, and
actuator limits that are missing or not positive."""

from __future__ import annotations

from collections.abc import Iterable

from ftpin.errors import FtpinError, short_list

__all__ = ["ActuatorLimitError", "PhysicsError"]


class PhysicsError(FtpinError, ValueError):
    """A physical argument is invalid: a gravity vector that is not 3 finite numbers [m/s²], a
    fall distance, horizon or step that is not a positive number."""


class ActuatorLimitError(PhysicsError):
    """Effort or velocity limits are missing, zero, negative or of the wrong length.

    Attributes:
        kind: ``"effort"`` or ``"velocity"``.
        joints: The joints at fault (empty when the length is wrong).
    """

    def __init__(self, message: str, *, kind: str, joints: Iterable[str] = ()) -> None:
        self.kind = kind
        self.joints = tuple(joints)
        super().__init__(message)

    @classmethod
    def for_joints(
        cls, kind: str, joints: Iterable[str], problem: str, fix: str, values: Iterable[float] = ()
    ) -> ActuatorLimitError:
        """The error naming ``joints`` (with their ``values`` when given) whose ``kind`` limits
        have ``problem``, and the ``fix``."""
        names = tuple(joints)
        shown = [f"{j} ({v:g})" for j, v in zip(names, values, strict=False)] or list(names)
        return cls(
            f"{kind} limits {problem} for joint(s) {short_list(shown)}; {fix}",
            kind=kind,
            joints=names,
        )
