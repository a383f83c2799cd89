"""What ftpin sets up in the worker processes of a local Dask cluster it starts.

Imported only when :mod:`ftpin.execution` starts a local cluster (it imports Dask), never by
a plain ``import ftpin``.
"""

from __future__ import annotations

import signal
import threading
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

__all__ = ["IgnoreInterrupts"]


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
