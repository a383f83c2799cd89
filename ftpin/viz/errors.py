"""The errors and warnings of the viewer (each derives from the root of ``ftpin.errors``)."""

from __future__ import annotations

from ftpin.errors import FtpinError, FtpinWarning

__all__ = ["ServerError", "VizWarning"]


class ServerError(FtpinError, RuntimeError):
    """The live viewer's server could not be started or reached."""


class VizWarning(FtpinWarning):
    """Something of the arm could not be drawn (a refused or unreadable mesh)."""
