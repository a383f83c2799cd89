"""The exceptions ftpin raises.

Every error ftpin raises on bad input derives from :class:`FtpinError`, so a caller can catch
one type. Subclasses carry the context a person needs to fix the input: the name at fault and
the names that would have been valid.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "CommandLineError",
    "ConfigurationError",
    "DesignError",
    "DynamicsUnavailableError",
    "FailureSetError",
    "FtpinError",
    "FtpinKeyError",
    "FtpinWarning",
    "LimitError",
    "MatrixError",
    "OutputExistsError",
    "TaskError",
    "UnknownFrameError",
    "UnknownJointError",
    "UnknownRobotError",
    "UrdfError",
    "short_list",
]


def short_list(names: Iterable[str], limit: int = 20) -> str:
    """The first ``limit`` names, comma-separated, then how many more there are.

    What the messages that name the valid choices show (``""`` for no names).
    """
    names = list(names)
    text = ", ".join(names[:limit])
    if len(names) > limit:
        text += f", ... ({len(names) - limit} more)"
    return text


def _listing(names: Iterable[str]) -> str:
    return short_list(names, 40) or "(none)"


class FtpinError(Exception):
    """Root of every error ftpin raises on bad input or an impossible request."""


class FtpinWarning(UserWarning):
    """Root of ftpin's warnings: a questionable but usable input (e.g. a configuration outside
    the joint limits, a rounded design projected onto valid joint lines)."""


class UrdfError(FtpinError, ValueError):
    """A URDF (or SRDF) document is unreadable or malformed.

    Attributes:
        source: The file path, or ``"<string>"`` for XML passed as a string.
        element: The offending element, e.g. ``"joint 'elbow'"``; empty when it is the document.
        line: The 1-based line of the element in the source, when known.
        reason: What is wrong and what would be valid.
    """

    def __init__(
        self, reason: str, *, source: str = "<string>", element: str = "", line: int | None = None
    ) -> None:
        self.source = source
        self.element = element
        self.line = line
        self.reason = reason
        where = source
        if line is not None:
            where += f":{line}"
        what = f"{element}: " if element else ""
        super().__init__(f"{where}: {what}{reason}")


class FtpinKeyError(FtpinError, KeyError):
    """A name or key that is not there; a ``KeyError`` too, so ``except KeyError`` keeps working.

    Its message prints as written (a plain ``KeyError`` would quote it).

    Attributes:
        name: The requested name (empty when the error is not about one name).
        available: The names that would have been valid.
    """

    def __init__(self, message: str = "", *, name: str = "", available: Iterable[str] = ()) -> None:
        self.name = name
        self.available = tuple(available)
        super().__init__(*((message,) if message else ()))

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class UnknownFrameError(FtpinKeyError):
    """A frame name does not exist in the model (:attr:`available`: the frames that exist)."""

    def __init__(self, name: str, available: Iterable[str]) -> None:
        names = tuple(available)
        super().__init__(
            f"unknown frame {name!r}; frames in this model: {_listing(names)}",
            name=name,
            available=names,
        )


class UnknownJointError(FtpinKeyError):
    """A joint name is not one of the arm's joints (:attr:`available`: the arm's joints)."""

    def __init__(
        self, name: str, available: Iterable[str], what: str = "arm joint", note: str = ""
    ) -> None:
        names = tuple(available)
        extra = f" ({note})" if note else ""
        super().__init__(
            f"unknown {what} {name!r}{extra}; the arm's joints are: {_listing(names)}",
            name=name,
            available=names,
        )


class UnknownRobotError(FtpinKeyError):
    """A robot name is not among the shipped example-robot-data arms (:attr:`available`: the
    known robot names)."""

    def __init__(self, name: str, available: Iterable[str]) -> None:
        names = tuple(available)
        super().__init__(
            f"unknown robot {name!r}: not a URDF file and not an example-robot-data arm; "
            f"known arms: {_listing(names)}",
            name=name,
            available=names,
        )


class MatrixError(FtpinError, ValueError):
    """A matrix argument (a Jacobian, an inertia) has the wrong shape or non-finite entries."""


class ConfigurationError(FtpinError, ValueError):
    """A joint configuration has the wrong shape or non-finite values."""


class TaskError(FtpinError, ValueError):
    """A task selection names rows that do not exist."""


class FailureSetError(FtpinError, ValueError):
    """A failure scenario is impossible (overlapping sets, f out of range, ...)."""


class DynamicsUnavailableError(FtpinError, ValueError):
    """Dynamic indices were asked for a model whose inertia is missing or not physical."""


class DesignError(FtpinError, ValueError):
    """A design request cannot be met (no such design, invalid Jacobian, ...)."""


class OutputExistsError(FtpinError, FileExistsError):
    """An output file exists and overwriting it was not asked for."""

    def __init__(self, path: str) -> None:
        self.path = path
        super().__init__(f"{path} exists; pass force=True (CLI: --force) to overwrite it")

    def __str__(self) -> str:
        return str(self.args[0])


class LimitError(FtpinError, ValueError):
    """An input exceeds one of the documented bounds in ftpin.limits.

    Attributes:
        limit: the name of the constant in ftpin.limits.
        value: what the input asked for.
        bound: the bound.
    """

    def __init__(self, message: str, *, limit: str, value: object, bound: object) -> None:
        super().__init__(message)
        self.limit = limit
        self.value = value
        self.bound = bound


class CommandLineError(FtpinError, ValueError):
    """A command line that does not parse: unknown option, missing argument or bad value.

    Attributes:
        prog: The (sub)command whose arguments are at fault, e.g. ``"ftpin analyze"``.
    """

    def __init__(self, message: str, *, prog: str) -> None:
        super().__init__(message)
        self.prog = prog
