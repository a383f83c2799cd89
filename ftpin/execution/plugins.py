"""What ftpin sets up in Dask worker processes: in a local cluster it starts, the handling of
Ctrl-C and of a closed scheduler; in a user's cluster, the allocator and event-loop settings
of those local workers (:class:`FastWorker`).

Imported only when :mod:`ftpin.execution` uses Dask (it imports Dask), never by a plain
``import ftpin``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import signal
import threading
from typing import Any

from distributed.comm.core import CommClosedError
from distributed.diagnostics.plugin import WorkerPlugin

__all__ = [
    "HEARTBEAT_FAILED",
    "MMAP_THRESHOLD",
    "QUIET",
    "TRIM_THRESHOLD",
    "ClosedSchedulerFilter",
    "FastWorker",
    "IgnoreInterrupts",
    "QuietClosedScheduler",
]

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


MMAP_THRESHOLD: int = 32 * 1024 * 1024
"""Allocations above this many bytes are mapped from the OS afresh (glibc's largest
dynamic mmap threshold on 64-bit systems) [B]."""

TRIM_THRESHOLD: int = 2 * MMAP_THRESHOLD
"""Free memory at the top of the heap kept for reuse, at most (twice the mmap threshold,
as glibc's dynamic rule sets it) [B]."""

_GLIBC_THRESHOLD = 128 * 1024  # glibc's initial mmap and trim thresholds [B]
_THRESHOLDS = (  # glibc's mallopt parameter (malloc.h), its variable, ftpin's value
    (-3, "MALLOC_MMAP_THRESHOLD_", MMAP_THRESHOLD),
    (-1, "MALLOC_TRIM_THRESHOLD_", TRIM_THRESHOLD),
)


def _mallopt(param: int, value: int) -> bool:
    """glibc's ``mallopt(param, value)``; ``False`` without glibc."""
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name or "libc.so.6")
        return bool(libc.mallopt(ctypes.c_int(param), ctypes.c_int(value)))
    except (OSError, AttributeError):
        return False


QUIET: dict[str, tuple[str, float]] = {
    "tick": ("distributed.admin.tick.interval", 1.0),
    "memory_monitor": ("distributed.worker.memory.monitor-interval", 1.0),
    "monitor": ("distributed.admin.system-monitor.interval", 5.0),
}
"""The event-loop callbacks ftpin's workers run less often than Dask's 20 ms, 100 ms and
500 ms: per callback of a worker, its Dask setting and its interval [s]. Idle, a worker then
takes about 4 ms of CPU per second instead of 34; one over its memory limit is still
stopped within a second."""

_PROFILER_OFF = 3_600_000.0  # [ms]: the profiler's sampling, so rare that it is off


class FastWorker(WorkerPlugin):  # type: ignore[misc]
    """A worker plugin that makes a worker of a user's cluster as fast per core as the
    workers of the local clusters ftpin starts, for as long as ftpin is connected.

    * **The allocator.** A nanny starts its worker with ``MALLOC_TRIM_THRESHOLD_=65536``
      (``distributed.nanny.pre-spawn-environ``). Setting any malloc threshold turns glibc's
      dynamic mmap threshold off, so every allocation over 128 kB -- each numpy temporary
      of a chunk -- is mapped from the OS and unmapped when freed, its pages faulted in
      afresh each time (the sampled workspace ran 1.8x the CPU per chunk, docs/scaling.md).
      The variable acts when the process starts, so a running worker can only be changed by
      ``mallopt``: the mmap threshold becomes :data:`MMAP_THRESHOLD` and the trim threshold
      :data:`TRIM_THRESHOLD`, the values glibc's dynamic rule reaches. A worker whose
      environment sets no threshold keeps its allocator.
    * **The event loop.** The statistical profiler (the dashboard's "Profile" page, which
      takes the chunk's lock every 10 ms) samples once an hour, and the callbacks of
      :data:`QUIET` run at their slower intervals.

    :meth:`teardown` (when ftpin's client leaves) puts everything back.
    """

    name = "ftpin-fast-worker"

    @staticmethod
    def _nanny_set() -> bool:
        return any(var in os.environ for _, var, _ in _THRESHOLDS)

    def setup(self, worker: Any) -> None:
        """Raise the two thresholds, stop the profiler, slow the callbacks down."""
        for param, _, value in _THRESHOLDS if self._nanny_set() else ():
            _mallopt(param, value)
        # intervals, not stop(): a worker that joins sets its plugins up before it starts
        # its callbacks
        pc = worker.periodic_callbacks
        quiet = {k: 1000 * seconds for k, (_, seconds) in QUIET.items()} | {
            "profile": _PROFILER_OFF
        }
        self.intervals = {k: pc[k].callback_time for k in quiet if k in pc}
        for k in self.intervals:
            pc[k].callback_time = quiet[k]

    def teardown(self, worker: Any) -> None:
        """The worker as it was: the thresholds of its environment (glibc's 128 kB where
        unset) and its intervals."""
        for param, var, _ in _THRESHOLDS if self._nanny_set() else ():
            value = os.environ.get(var, "")
            _mallopt(param, int(value) if value.isdigit() else _GLIBC_THRESHOLD)
        for k, ms in getattr(self, "intervals", {}).items():
            worker.periodic_callbacks[k].callback_time = ms
