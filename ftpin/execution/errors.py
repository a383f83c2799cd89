"""The one error of the execution layer."""

from __future__ import annotations

from ftpin.errors import FtpinError

__all__ = ["ExecutionError"]


class ExecutionError(FtpinError, RuntimeError):
    """The execution place is unusable: bad arguments, no Dask, an unreachable scheduler, a
    cluster without workers (or that lost its last one), a worker that cannot import ftpin,
    a chunk whose workers died too often.

    Attributes:
        address: The scheduler address concerned, or ``None``.
        worker: The worker concerned, or ``None``.
    """

    def __init__(self, message: str, *, address: str | None = None, worker: str | None = None):
        super().__init__(message)
        self.address = address
        self.worker = worker
