"""The errors and warnings of the analysis unit (each derives from the root of ``ftpin.errors``)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from ftpin.errors import FtpinError, FtpinKeyError, FtpinWarning

__all__ = [
    "NotAnalysedError",
    "ScenarioNotAnalysedError",
    "SingularReferenceWarning",
    "SketchError",
]


class NotAnalysedError(FtpinKeyError):
    """A result was asked for that the analysis did not compute (e.g. ``worst_case[99]``).

    A ``KeyError`` too, so ``except KeyError`` keeps working.
    """


class ScenarioNotAnalysedError(NotAnalysedError):
    """:meth:`~ftpin.analysis.Report.failure` was asked for a scenario it does not hold.

    Attributes:
        locked, free: The scenario asked for.
    """

    def __init__(
        self,
        locked: Iterable[str],
        free: Iterable[str],
        failures: Iterable[Any],
        scenario: Any | None,
    ) -> None:
        self.locked = tuple(locked)
        self.free = tuple(free)
        sizes = sorted({len(fr.locked) + len(fr.free) for fr in failures})
        known = f"failure sets of size {', '.join(map(str, sizes))}" if sizes else "no failures"
        if scenario is not None:
            known += f" and the scenario locked={list(scenario.locked)} free={list(scenario.free)}"
        super().__init__(
            f"scenario locked={list(self.locked)} free={list(self.free)} was not analysed; "
            f"the report holds {known} (joint names must be the arm's; raise failures= or "
            "name the scenario with locked=/free= in the analysis)"
        )


class SingularReferenceWarning(FtpinWarning):
    """The arm's reference configuration (used because no configuration was given) is
    singular for the task: the relative indices there are undefined.

    Attributes:
        robot: The arm's name.
        task: The task's name.
        reference_source: Where the reference configuration came from.
    """

    def __init__(self, robot: str, task: str, reference_source: str) -> None:
        self.robot = robot
        self.task = task
        self.reference_source = reference_source
        super().__init__(
            f"the reference configuration of {robot!r} ({reference_source}) is singular "
            f"for task {task}; pass another configuration"
        )


class SketchError(FtpinError, ValueError):
    """A bad relative accuracy of a quantile sketch, or merging sketches of different ones."""
