"""The design unit's own errors and warnings (the root of its errors,
:class:`ftpin.errors.DesignError`, is shared with the DH tables and the table files below it)."""

from __future__ import annotations

from typing import Any

from ftpin.errors import DesignError, FtpinWarning

__all__ = ["LineProjectionWarning", "NoEqualDesignError", "SingularDesignWarning"]


class LineProjectionWarning(FtpinWarning):
    """Input columns were not exact joint lines and were replaced by the nearest lines."""


class SingularDesignWarning(FtpinWarning):
    """The design Jacobian is rank deficient (emitted anyway because it was asked)."""


class NoEqualDesignError(DesignError):
    """No equally fault-tolerant design exists for the request (or the case is open).

    Attributes:
        answer: Why: the :class:`~ftpin.design.existence.EqualFTExistence` of the (m, n, f)
            asked for, or the :class:`~ftpin.design.existence.EqualFTSummary` over every n
            when no n was given.
    """

    def __init__(self, message: str, answer: Any) -> None:
        super().__init__(message)
        self.answer = answer
