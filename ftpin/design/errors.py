"""The design unit's warnings (its errors are :class:`ftpin.errors.DesignError`, shared with
the DH tables and the table files below it)."""

from __future__ import annotations

from ftpin.errors import FtpinWarning

__all__ = ["LineProjectionWarning", "SingularDesignWarning"]


class LineProjectionWarning(FtpinWarning):
    """Input columns were not exact joint lines and were replaced by the nearest lines."""


class SingularDesignWarning(FtpinWarning):
    """The design Jacobian is rank deficient (emitted anyway because it was asked)."""
