"""Where the chunks run, and the lifetime of what runs them: this process, a local Dask
cluster ftpin starts, or a user's cluster (a scheduler address or a client).

:func:`resolve_execution` checks the arguments and returns an :class:`Execution`; its
:meth:`~Execution.map` and :meth:`~Execution.run` hand the chunks to
:func:`ftpin.execution.jobs.run_jobs`. Connecting waits at most :data:`CONNECT_TIMEOUT` for
the scheduler and :data:`~ftpin.execution.jobs.WORKER_WAIT` for a first worker, then checks
that every worker imports ftpin. On a user's cluster ftpin installs
:class:`ftpin.execution.plugins.FastWorker` in the workers for as long as it is connected.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import inspect
import logging
import os
import re
import signal
import socket
import threading
import weakref
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

import ftpin.execution.jobs as jobs
from ftpin.execution.errors import ExecutionError
from ftpin.execution.jobs import Job, R, S, T, run_jobs
from ftpin.limits import MAX_WORKERS_PER_CORE, LimitError
from ftpin.progress import ProgressMeter

__all__ = ["CONNECT_TIMEOUT", "Execution", "max_workers", "resolve_execution"]

CONNECT_TIMEOUT: float = 5.0
"""Seconds to wait for a Dask scheduler before reporting it unreachable [s]."""

_INSTALL_HINT = "install Dask with `pip install 'ftpin[distributed]'` (or 'dask[distributed]')"
_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ws|wss)://)?(?:\[[0-9A-Fa-f:.]+\]|[^\s/:\[\]]+):\d{1,5}$")


def max_workers() -> int:
    """The largest ``workers`` accepted: the machine's cores x
    :data:`ftpin.limits.MAX_WORKERS_PER_CORE`."""
    return (os.cpu_count() or 1) * MAX_WORKERS_PER_CORE


def _check_workers(workers: object) -> int:
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)):
        raise ExecutionError(f"workers must be a positive integer; got {workers!r}")
    if workers < 1:
        raise ExecutionError(
            f"workers must be at least 1 (or left out to run in this process); got {workers}"
        )
    bound = max_workers()
    if workers > bound:
        raise LimitError(
            f"workers is {int(workers)}, over the limit of {bound} for this machine "
            f"({os.cpu_count() or 1} cores x ftpin.limits.MAX_WORKERS_PER_CORE = "
            f"{MAX_WORKERS_PER_CORE}); for more, start a Dask cluster and pass its scheduler",
            limit="MAX_WORKERS_PER_CORE",
            value=int(workers),
            bound=bound,
        )
    return int(workers)


def _check_address(scheduler: object) -> str:
    if not isinstance(scheduler, str) or not _ADDRESS.match(scheduler.strip()):
        raise ExecutionError(
            f"scheduler address must look like tcp://HOST:PORT (e.g. tcp://127.0.0.1:8786); "
            f"got {scheduler!r}",
            address=str(scheduler),
        )
    return scheduler.strip()


# --------------------------------------------------------------------------- Dask glue
def _distributed() -> Any:
    try:
        return importlib.import_module("distributed")
    except ImportError as exc:
        raise ExecutionError(
            f"running on Dask workers needs Dask ({exc}); {_INSTALL_HINT}"
        ) from None


def _probe_function() -> Callable[[], str]:
    """A function that imports ftpin on a worker and returns its version. It is built as a
    closure so that it is pickled by value: a worker without ftpin can still run it and
    report its ImportError."""

    def probe() -> str:
        import importlib as _il

        return str(getattr(_il.import_module("ftpin"), "__version__", "?"))

    return probe


def _close_quietly(
    client: Any, cluster: Any, undo: list[Callable[[], None]], after: list[Callable[[], None]]
) -> None:
    """Undo what was set up in the workers, close what this process opened, then restore
    what was changed here (best effort: this runs at shutdown too)."""
    close = [getattr(thing, "close", None) for thing in (client, cluster)]
    for step in [*undo, *close, *after]:
        try:
            if step is not None:
                step()
        except Exception:  # pragma: no cover
            pass


class Execution:
    """Where :meth:`map` and :meth:`run` run chunk functions; make one with
    :func:`resolve_execution`.

    A context manager: leaving it closes a local cluster it started (or a client it
    opened) and takes back what it installed in a user's workers; a caller's client is left
    open. Without a ``with``, that happens when the object is garbage-collected or at exit.
    Made with ``lazy=True``, it starts its cluster (or connects) only when first used.

    Attributes:
        kind: ``"in-process"``, ``"local-cluster"``, ``"scheduler"`` or ``"client"``.
        client: The :class:`distributed.Client`, or ``None`` in-process (reading it starts a
            lazy cluster).
        address: The scheduler address, or ``None`` in-process.
        started: Whether the cluster or connection exists (always, unless lazy and unused).
    """

    def __init__(
        self,
        kind: str,
        client: Any = None,
        cluster: Any = None,
        *,
        owns: bool = False,
        start: Callable[[], tuple[Any, Any]] | None = None,
    ) -> None:
        self.kind = kind
        self._client: Any = None
        self._cluster: Any = None
        self._address: str | None = None
        self._owns = owns
        self._start = start  # deferred: () -> (client, cluster), then the workers are checked
        self._undo: list[Callable[[], None]] = []  # before closing: in the workers
        self._after: list[Callable[[], None]] = []  # after closing: in this process
        self._finalizer: Any = None
        if client is not None:
            self._adopt(client, cluster)

    def _adopt(self, client: Any, cluster: Any) -> None:
        self._client, self._cluster = client, cluster
        self._address = str(client.scheduler.address)
        closes = (client, cluster) if self._owns else (None, None)
        args = (*closes, self._undo, self._after)
        self._finalizer = weakref.finalize(self, _close_quietly, *args)

    @property
    def client(self) -> Any:
        """The Dask client (``None`` in-process); a lazy execution starts here."""
        if self._start is not None:
            client, cluster = self._start()  # on an error: not started, the next use retries
            self._start = None
            self._adopt(client, cluster)
            try:
                _check_workers_ready(self)
                if self.kind in ("scheduler", "client"):
                    _install_fast_worker(self)
                if self.kind == "scheduler":
                    _quiet_client_logs(self)
            except BaseException:
                self.close()
                raise
        return self._client

    @property
    def started(self) -> bool:
        """Whether the cluster or connection exists (``False`` only while lazy and unused)."""
        return self._start is None

    @property
    def address(self) -> str | None:
        """The scheduler address, or ``None`` in-process."""
        self.client  # noqa: B018 - a lazy execution starts here
        return self._address

    # ------------------------------------------------------------------ lifetime
    def __enter__(self) -> Execution:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the cluster or client this object started (a caller's client stays open)
        and remove what it installed in the workers; a lazy execution never used has
        nothing to close."""
        self._start = None
        if self._finalizer is not None:
            self._finalizer()

    def borrowed(self) -> Execution:
        """The same place, without ownership: closing the result closes nothing (for a
        caller that passes its :class:`Execution` on as ``client``)."""
        return Execution(self.kind, self.client, self._cluster, owns=False)

    def __repr__(self) -> str:
        if not self.started:
            return f"Execution({self.kind}, not started)"
        where = f" at {self.address}" if self.address else ""
        return f"Execution({self.kind}{where}, workers={self.n_workers})"

    @property
    def n_workers(self) -> int:
        """Workers connected now (1 in-process)."""
        if self.client is None:
            return 1
        return len(self.client.nthreads())

    # ------------------------------------------------------------------ running
    def default_window(self) -> int:
        """Results of one job held at most (outstanding on the workers or waiting for an
        earlier one): 2 x workers + 1 on Dask, so that every worker has its next task queued
        while a result travels; 1 in-process."""
        return 1 if self.client is None else 2 * max(self.n_workers, 1) + 1

    def run(
        self, *jobs: Job[Any, Any, Any], progress: ProgressMeter | None = None
    ) -> list[list[Any] | None]:
        """Run ``jobs`` here or on the workers (:func:`ftpin.execution.jobs.run_jobs`).

        Args:
            jobs: What to run; on Dask their chunks share the workers.
            progress: Counts every job's work (:func:`ftpin.progress.progress_meter`).

        Returns:
            Per job, its results in task order, or ``None`` for a job with ``reduce``.

        Raises:
            KeyboardInterrupt: Ctrl-C; the outstanding futures are cancelled first.
            ExecutionError: The cluster lost its last worker and none joined in time, or a
                chunk lost its workers too often.
            LimitError: More than :data:`ftpin.limits.MAX_TASKS` tasks of a job on Dask.
            Exception: Whatever a ``func`` or a job's callbacks raised, with its type.
        """
        meter = progress if progress is not None else ProgressMeter(None)
        return run_jobs(self.client, jobs, meter, self.default_window())

    def map(
        self,
        func: Callable[[S, T], R],
        tasks: Sequence[T],
        *,
        shared: S | None = None,
        weight: Callable[[T], float] | None = None,
        progress: ProgressMeter | None = None,
    ) -> list[R]:
        """``[func(shared, t) for t in tasks]``, here or on the workers, in task order.

        The results of a one-round :class:`~ftpin.execution.jobs.Job` (see there for the
        arguments; a job with ``reduce`` takes each result as it arrives instead).
        """
        out = self.run(Job(func, [list(tasks)], shared, weight=weight), progress=progress)[0]
        return out or []


# --------------------------------------------------------------------------- resolving
def resolve_execution(
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    *,
    lazy: bool = False,
) -> Execution:
    """Where to run: in-process, a local cluster, an existing scheduler or a client.

    Args:
        client: A :class:`distributed.Client` (or an :class:`Execution`) to use; it is not
            closed when the returned :class:`Execution` closes.
        workers: Start a :class:`distributed.LocalCluster` of this many worker processes
            (one thread each) on 127.0.0.1 (dashboard on a free 127.0.0.1 port); 1 ..
            cores x :data:`ftpin.limits.MAX_WORKERS_PER_CORE`.
        scheduler: Connect to the Dask scheduler at this address (``tcp://HOST:PORT``).
        lazy: Check the arguments now, but start the cluster (or connect, or probe the
            workers) only when the result is first used (for a caller that may not need it).

    With none of them, the chunks run in this process and Dask is not imported.

    Raises:
        ExecutionError: More than one of the three, ``workers`` below 1, a bad address, an
            unreachable scheduler (after :data:`CONNECT_TIMEOUT` seconds), a scheduler
            without workers, a worker that cannot import ftpin (with the worker's error), or
            no Dask installed. With ``lazy``, the errors that need the cluster come at the
            first use.
        LimitError: ``workers`` over the machine's cores x 4.
    """
    given = [
        name
        for name, v in (("client", client), ("workers", workers), ("scheduler", scheduler))
        if v is not None
    ]
    if len(given) > 1:
        raise ExecutionError(
            f"give at most one of client, workers (--workers) and scheduler (--scheduler); "
            f"got {' and '.join(given)}"
        )
    if client is not None:
        if isinstance(client, Execution):
            return client.borrowed()
        dd = _distributed()
        if not isinstance(client, dd.Client):
            raise ExecutionError(
                f"client must be a dask.distributed.Client; got {type(client).__name__}"
            )
        ex = Execution("client", start=lambda: (client, None))
    elif workers is not None:
        n = _check_workers(workers)
        dd = _distributed()
        ex = Execution("local-cluster", owns=True, start=lambda: _start_local_cluster(dd, n))
    elif scheduler is not None:
        address = _check_address(scheduler)
        dd = _distributed()
        ex = Execution("scheduler", owns=True, start=lambda: _connect(dd, address))
    else:
        return Execution("in-process")
    if not lazy:
        ex.client  # noqa: B018 - starts (or connects) and probes the workers now
    return ex


def _start_local_cluster(dd: Any, n: int) -> tuple[Any, Any]:
    try:
        cluster = _local_cluster(dd, n)
    except Exception as exc:  # e.g. a worker process that fails to start
        cause = exc.__cause__ or exc
        raise ExecutionError(
            f"could not start a local Dask cluster of {n} worker processes: "
            f"{type(cause).__name__}: {cause} (a script that starts one needs an "
            f"`if __name__ == '__main__':` guard)"
        ) from None
    client = dd.Client(cluster, set_as_default=False)
    from ftpin.execution.plugins import IgnoreInterrupts, QuietClosedScheduler  # imports Dask

    try:
        for plugin in (IgnoreInterrupts(), QuietClosedScheduler()):
            client.register_plugin(plugin, name=plugin.name)
    except Exception as exc:
        _close_quietly(client, cluster, [], [])
        raise ExecutionError(
            f"could not set up the local Dask workers: {type(exc).__name__}: {exc}"
        ) from None
    return client, cluster


def _connect(dd: Any, address: str) -> tuple[Any, Any]:
    """A client of the scheduler at ``address``. A plain TCP connection to its port first, so
    that a refused connection is reported at once, not after Dask's retries."""
    host, _, port = address.split("://", 1)[-1].rpartition(":")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT):
            pass
        return dd.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False), None
    except (OSError, TimeoutError) as exc:
        raise ExecutionError(
            f"cannot reach the Dask scheduler at {address} within {CONNECT_TIMEOUT:g} s "
            f"({type(exc).__name__}: {exc or 'timed out'}); check the address and that a "
            f"scheduler runs there (`dask scheduler`)",
            address=address,
        ) from None


def _local_cluster(dd: Any, n: int) -> Any:
    """A LocalCluster of ``n`` single-threaded worker processes on 127.0.0.1.

    Dask's nanny sets ``MALLOC_TRIM_THRESHOLD_=65536`` in the workers (and in this process's
    ``os.environ``): glibc then maps and unmaps every large numpy temporary, which made the
    batched analysis about 1.5x slower per chunk here. It is left out (one BLAS thread per
    worker is kept), and this process's environment is restored after the start. The
    workers' statistical profiler (the dashboard's "Profile" page) is off: it interrupts the
    chunk every 10 ms, which cost about 5 % of a 1-worker run here. The event loops' periodic
    checks run less often (the tick monitor every 1 s instead of 20 ms, the memory monitor
    every 1 s instead of 100 ms, the system monitor every 5 s instead of 0.5 s): idle, a
    worker then takes 5 ms of CPU per second instead of 25, and the scheduler 7 instead of
    50. A worker over its memory limit is still stopped, within a second. The active memory
    manager is off: its ``ReduceReplicas`` policy (on by default, every 2 s) drops the
    broadcast copy of a job's shared object from every worker but one whenever no task waits
    for it there, e.g. between the scatter and the tasks' arrival, and the next task on that
    worker fetches and unpickles it again (the incompatibility ``Client.scatter`` documents
    for ``broadcast=True``).

    Ctrl-C: a terminal sends SIGINT to its whole foreground process group, the workers too.
    Only this process should act on it (cancel the futures, close the cluster); a worker
    interrupted mid-task prints a traceback. So SIGINT is ignored while the cluster starts:
    the worker processes inherit that and never see a terminal's Ctrl-C. The price: a Ctrl-C
    pressed during those one or two seconds is lost (press it again once the run has
    started). A worker that Dask restarts later (after a lost worker) ignores it too: the
    :class:`ftpin.execution.plugins.IgnoreInterrupts` plugin is set up in every worker that
    joins. :class:`ftpin.execution.plugins.QuietClosedScheduler` keeps Dask's harmless
    "failed heartbeat" traceback, which a worker may print while the cluster closes, off the
    user's terminal.
    """
    import dask

    key = "distributed.nanny.pre-spawn-environ"
    names = [*dask.config.get(key), "PYTHONHASHSEED"]
    saved = {k: os.environ.get(k) for k in names}
    try:
        from ftpin.execution.plugins import QUIET  # imports Dask

        quiet: dict[str, Any] = {
            f"{key}.MALLOC_TRIM_THRESHOLD_": None,
            # the statistical profiler takes the GIL from the chunk every 10 ms
            "distributed.worker.profile.enabled": False,
            # ReduceReplicas would drop the broadcast copies of the shared objects
            "distributed.scheduler.active-memory-manager.start": False,
            # the event-loop callbacks, in the workers and in the scheduler (this process)
            **{setting: f"{seconds:g}s" for setting, seconds in QUIET.values()},
        }
        with dask.config.set(quiet), _sigint_ignored():
            return dd.LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address="127.0.0.1:0",  # the dashboard, on loopback only
                silence_logs=logging.ERROR,
            )
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Ignore SIGINT in this process while local workers start; see :func:`_local_cluster`.

    The worker processes spawned meanwhile inherit the ignored signal (Python leaves a SIGINT
    that is ignored at start-up ignored), so a terminal's Ctrl-C never interrupts them. Off the
    main thread signal handlers cannot change, and nothing is done.
    """
    main = threading.current_thread() is threading.main_thread()
    saved = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        yield
    finally:
        if saved is not None:
            signal.signal(signal.SIGINT, saved)


def _check_workers_ready(ex: Execution) -> None:
    """Wait up to :data:`~ftpin.execution.jobs.WORKER_WAIT` for a first worker (tasks would
    wait forever without one), then check that every worker imports ftpin; else say which
    worker failed and how."""
    client, address = ex.client, ex.address
    try:
        client.wait_for_workers(1, timeout=jobs.WORKER_WAIT)
    except TimeoutError:
        raise ExecutionError(
            f"the Dask cluster at {address} has no workers (none joined within "
            f"{jobs.WORKER_WAIT:g} s, ftpin.execution.WORKER_WAIT); start some "
            f"(`dask worker {address}`)",
            address=address,
        ) from None
    replies = client.run(_probe_function(), on_error="return")
    for worker, reply in sorted(replies.items()):
        if isinstance(reply, BaseException):
            raise ExecutionError(
                f"Dask worker {worker} cannot import ftpin: {type(reply).__name__}: {reply}; "
                f"install ftpin (the same version) in the workers' environment",
                address=address,
                worker=str(worker),
            )


def _install_fast_worker(ex: Execution) -> None:
    """Set :class:`ftpin.execution.plugins.FastWorker` up in every worker of a user's
    cluster (also those that join later); closing ``ex`` takes it away again."""
    from ftpin.execution.plugins import FastWorker  # imports Dask

    client = ex.client
    plugin = FastWorker()
    client.register_plugin(plugin, name=plugin.name)

    def remove() -> None:
        if client.status == "running":
            out = client.unregister_worker_plugin(plugin.name)
            if inspect.iscoroutine(out):  # collected on the client's own event loop: skip
                out.close()

    ex._undo.append(remove)


def _quiet_client_logs(ex: Execution) -> None:
    """Keep Dask's client-side logs (e.g. "Couldn't gather keys, rescheduling" when a worker
    is lost, or the reconnection tracebacks of a scheduler that died) off the terminal
    while ftpin's own connection is open and while it closes: ftpin says what happened in
    one line of its own (an :class:`ExecutionError` or a warning)."""
    for name in ("distributed", "distributed.client"):  # Dask's config sets both levels
        log = logging.getLogger(name)
        ex._after.append(functools.partial(log.setLevel, log.level))
        log.setLevel(logging.CRITICAL)
