"""What ftpin sets up in the worker processes of a local Dask cluster it starts.

Imported only when :mod:`ftpin.execution` starts a local cluster (it imports Dask), never by
a plain ``import ftpin``.
"""

from __future__ import annotations

import logging
import signal
import threading
from typing import Any

from distributed.comm.core import CommClosedError
from distributed.diagnostics.plugin import WorkerPlugin

__all__ = ["HEARTBEAT_FAILED", "ClosedSchedulerFilter", "IgnoreInterrupts", "QuietClosedScheduler"]

HEARTBEAT_FAILED = "Failed to communicate with scheduler during heartbeat"
"""The start of the error Dask's worker logs when a heartbeat finds the scheduler gone."""


class IgnoreInterrupts(WorkerPlugin):  # type: ignore[misc]
    """A worker plugin that ignores SIGINT in the worker process.

    A terminal's Ctrl-C reaches its whole foreground process group, the local cluster's
    workers too; only the ftpin process should act on it (cancel the futures, close the
    cluster). The workers started with the cluster inherit an ignored SIGINT; a plugin is
    also set up in every worker that joins later, such as one the nanny restarts after a
    lost worker, which would otherwise print a KeyboardInterrupt traceback.
    """

    name = "ftpin-ignore-interrupts"

    def setup(self, worker: Any) -> None:
        """Ignore SIGINT (signal handlers can be set from the main thread only, where a
        worker process runs its event loop)."""
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


class ClosedSchedulerFilter(logging.Filter):
    """Drops the worker's "failed heartbeat" error when the scheduler closed the connection.

    A local cluster's scheduler runs in the ftpin process. When ftpin closes the cluster (at
    the end of a run, or after Ctrl-C), a worker whose heartbeat was already on its way
    finds the connection closed and logs an error with a traceback, a known race in Dask
    (dask/distributed issues 7105 and 7891), although nothing went wrong. Only that record is
    dropped: the heartbeat error for any other cause (a timeout, say) is kept, as is
    everything else the worker logs.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        """False for the heartbeat error caused by a closed connection, else True."""
        if not record.getMessage().startswith(HEARTBEAT_FAILED) or not record.exc_info:
            return True
        return not isinstance(record.exc_info[1], CommClosedError)


class QuietClosedScheduler(WorkerPlugin):  # type: ignore[misc]
    """A worker plugin that adds :class:`ClosedSchedulerFilter` to the worker's logger.

    ftpin sets it up only in the workers of a local cluster it starts, whose scheduler lives
    and ends with the ftpin process; a worker of a user's own cluster logs as Dask does.
    """

    name = "ftpin-quiet-closed-scheduler"

    def setup(self, worker: Any) -> None:
        """Add the filter to ``distributed.worker`` (once, however often it is set up).

        It stays until the worker process ends: the race happens while the worker closes,
        after the plugins' teardown.
        """
        log = logging.getLogger("distributed.worker")
        if not any(isinstance(f, ClosedSchedulerFilter) for f in log.filters):
            log.addFilter(ClosedSchedulerFilter())
