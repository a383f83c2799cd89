"""Where the chunks of a heavy computation run: in this process, or on Dask workers.

Every heavy sweep of ftpin (sample statistics, configuration maps, workspaces, optimiser
starts) is cut into small chunk descriptions and evaluated by a module-level function
``func(shared, task)``; :meth:`Execution.map` runs those calls and returns their results in
task order. The caller reduces them in that order, so a result never depends on where (or in
which order) the chunks ran: the same seed gives the same numbers, bit for bit, in-process,
on one worker and on two.

* :func:`resolve_execution` picks the place: in-process (the default, no Dask imported),
  a :class:`distributed.LocalCluster` of ``workers`` processes on 127.0.0.1, an existing
  scheduler at ``scheduler`` (``tcp://HOST:PORT``), or the caller's ``client``.
* ``shared`` (e.g. the :class:`ftpin.Arm`) is shipped once per worker
  (``Client.scatter(..., broadcast=True)``) and each task refers to it, so a worker
  deserialises it once, not once per task; chunk results should be small reductions (counts,
  sums, per-configuration summary values), never raw Jacobians.
* Random streams come from the caller's seed, never from the worker: :func:`spawn_seeds`
  gives one :class:`numpy.random.SeedSequence` child per chunk.
* A lost worker loses nothing: Dask reruns its tasks elsewhere, and a task's result depends
  only on ``(shared, task)``. Ctrl-C cancels the outstanding futures and re-raises
  :class:`KeyboardInterrupt`, so the caller writes nothing partial.
"""

from __future__ import annotations

import importlib
import logging
import os
import re
import signal
import socket
import threading
import weakref
from collections.abc import Callable, Iterable, Iterator, Sequence, Sized
from itertools import chain, islice, repeat
from typing import Any, TypeVar

import numpy as np

from ftpin.errors import FtpinError
from ftpin.limits import MAX_TASKS, MAX_WORKERS_PER_CORE, LimitError, limit_error
from ftpin.progress import progress_bar

__all__ = [
    "CONNECT_TIMEOUT",
    "Execution",
    "ExecutionError",
    "best_starts",
    "draw_seed",
    "max_workers",
    "resolve_execution",
    "spawn_seeds",
]

S = TypeVar("S")
T = TypeVar("T")
R = TypeVar("R")

CONNECT_TIMEOUT: float = 5.0
"""Seconds to wait for a Dask scheduler before reporting it unreachable [s]."""

_INSTALL_HINT = "install Dask with `pip install 'ftpin[distributed]'` (or 'dask[distributed]')"
_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ws|wss)://)?(?:\[[0-9A-Fa-f:.]+\]|[^\s/:\[\]]+):\d{1,5}$")


class ExecutionError(FtpinError, RuntimeError):
    """The execution place is unusable: bad arguments, no Dask, an unreachable scheduler,
    a worker that cannot import ftpin, a worker lost too often.

    Attributes:
        address: The scheduler address concerned, or ``None``.
        worker: The worker concerned, or ``None``.
    """

    def __init__(self, message: str, *, address: str | None = None, worker: str | None = None):
        super().__init__(message)
        self.address = address
        self.worker = worker


# --------------------------------------------------------------------------- seeds
def draw_seed(seed: int | None) -> int:
    """``seed`` checked, or fresh entropy when it is ``None`` (returned, so it can be reported
    and the run repeated).

    Raises:
        ExecutionError: ``seed`` is not a non-negative integer or ``None``.
    """
    if seed is None:
        return int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ExecutionError(f"seed must be a non-negative integer or None; got {seed!r}")
    return int(seed)


def spawn_seeds(seed: int | None, n: int) -> list[np.random.SeedSequence]:
    """``n`` independent random streams for ``n`` chunks: ``SeedSequence(seed).spawn(n)``.

    Chunk ``i`` draws from ``numpy.random.default_rng(children[i])``, wherever it runs. With
    ``seed=None`` one seed is drawn; every child carries it as ``child.entropy`` (report it
    to repeat the run).

    Raises:
        ExecutionError: A bad ``seed`` or ``n`` (a negative or non-integer count).
        LimitError: ``n`` over :data:`ftpin.limits.MAX_TASKS`.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ExecutionError(f"number of random streams must be an integer >= 0; got {n!r}")
    _check_task_count(int(n))
    return np.random.SeedSequence(draw_seed(seed)).spawn(int(n))


def _check_task_count(n: int) -> None:
    """Refuse ``n`` chunks over :data:`ftpin.limits.MAX_TASKS` (a LimitError)."""
    if n > MAX_TASKS:
        raise limit_error("number of chunks", n, "MAX_TASKS", hint="use larger chunks")


# --------------------------------------------------------------------------- limits
def best_starts(values: Sequence[float], k: int = 1, *, rtol: float) -> list[int]:
    """The ``k`` best of ``values`` (one per start, in start order), best first, with ties
    resolved by position: the one rule by which a multi-start search picks its winner.

    Each pick is the first remaining index whose value is within ``rtol`` of the best
    remaining one, ``v >= best - rtol * |best|``. The same start evaluated in another process
    can round its last bits differently (another BLAS, another thread layout), so a plain
    argmax could pick a different winner on Dask than in-process; with the tolerance it
    cannot.

    Args:
        values: One measure per start, in start order (larger is better).
        k: How many to pick (at most ``len(values)``).
        rtol: Relative tolerance of a tie [1].
    """
    left = list(range(len(values)))
    out: list[int] = []
    while left and len(out) < k:
        top = max(values[i] for i in left)
        pick = next(i for i in left if values[i] >= top - rtol * abs(top))
        out.append(pick)
        left.remove(pick)
    return out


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


def _close_quietly(client: Any, cluster: Any) -> None:
    for thing in (client, cluster):
        if thing is not None:
            try:
                thing.close()
            except Exception:  # pragma: no cover - best effort at shutdown
                pass


class Execution:
    """Where :meth:`map` runs chunk functions; make one with :func:`resolve_execution`.

    A context manager: leaving it closes a local cluster it started (or a client it
    opened); a caller's client is left open. Without a ``with``, the cluster is closed when
    the object is garbage-collected or at exit. Made with ``lazy=True``, it starts its
    cluster (or connects) only when first used.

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
        self._owns = owns
        self._start = start  # deferred: () -> (client, cluster), then the workers are probed
        self._finalizer: Any = None
        if client is not None:
            self._adopt(client, cluster)

    def _adopt(self, client: Any, cluster: Any) -> None:
        self._client, self._cluster = client, cluster
        if self._owns:
            self._finalizer = weakref.finalize(self, _close_quietly, client, cluster)

    @property
    def client(self) -> Any:
        """The Dask client (``None`` in-process); a lazy execution starts here."""
        if self._start is not None:
            client, cluster = self._start()  # on an error: not started, the next use retries
            self._start = None
            self._adopt(client, cluster)
            _check_workers_import(self)
        return self._client

    @property
    def started(self) -> bool:
        """Whether the cluster or connection exists (``False`` only while lazy and unused)."""
        return self._start is None

    @property
    def address(self) -> str | None:
        """The scheduler address, or ``None`` in-process."""
        c = self.client
        return None if c is None else str(c.scheduler.address)

    # ------------------------------------------------------------------ lifetime
    def __enter__(self) -> Execution:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the cluster or client this object started (a caller's client stays open);
        a lazy execution never used starts nothing and has nothing to close."""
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
        """The default number of tasks :meth:`imap` keeps outstanding: 2 x workers + 1 on Dask
        (every worker has its next task queued while a result travels), 1 in-process."""
        return 1 if self.client is None else 2 * max(self.n_workers, 1) + 1

    def imap(
        self,
        func: Callable[[S, T], R],
        tasks: Iterable[T],
        *,
        shared: S = None,  # type: ignore[assignment]
        window: int | None = None,
        progress: str | None = None,
        show_progress: bool | None = None,
        weights: Sequence[int] | None = None,
        unit: str = "chunk",
    ) -> Iterator[R]:
        """Yield ``func(shared, t)`` for ``t`` in ``tasks``, in task order, as they finish.

        A streaming :meth:`map`: ``shared`` is scattered once (on Dask, to every worker), and
        no more than ``window`` results exist at a time -- tasks outstanding on the workers
        plus finished results waiting for an earlier one (the reorder buffer) -- so the
        caller can reduce each result as it arrives and the memory stays O(window), whatever
        the number of tasks. A lost worker's tasks rerun elsewhere, as in :meth:`map`.
        Leaving the loop early (``break``, an error, Ctrl-C) cancels what is outstanding.

        ``tasks`` may be a lazy iterator: a task is drawn from it only when the window has
        room (in-process: when the caller asks for its result), so a caller can decide from
        the results so far whether to draw more, and cancel (by leaving the loop) the ones
        drawn ahead on Dask.

        Args:
            func, shared, progress, show_progress, unit: As :meth:`map`.
            tasks: A sequence of tasks, or an iterator of them (then without ``weights``,
                and a progress bar without a total).
            window: Results held at most (>= 1); default :meth:`default_window`. In-process
                the tasks run one at a time, when the caller asks for the next result.
            weights: As :meth:`map`; only with a sequence of tasks.

        Yields:
            ``func(shared, tasks[0])``, ``func(shared, tasks[1])``, ...

        Raises:
            KeyboardInterrupt: Ctrl-C; the outstanding futures are cancelled first.
            ExecutionError: A bad ``window`` or ``weights``; a task lost its worker too often.
            LimitError: More than :data:`ftpin.limits.MAX_TASKS` tasks on Dask (for an
                iterator: when the task over the bound is drawn, before it is submitted).
            Exception: Whatever ``func`` raised (with its type), on the first failed task.
        """
        total: int | None = None
        if isinstance(tasks, Sized):
            tasks = list(tasks)
            if self.client is not None:
                _check_task_count(len(tasks))
            w = [1] * len(tasks) if weights is None else [int(x) for x in weights]
            if len(w) != len(tasks):
                raise ExecutionError(f"{len(w)} weights for {len(tasks)} tasks")
            total, pairs = sum(w), zip(tasks, w, strict=True)
        elif weights is not None:
            raise ExecutionError("weights need a sequence of tasks, not an iterator")
        else:
            pairs = zip(tasks, repeat(1))
        if window is None:
            window = self.default_window()
        if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 1:
            raise ExecutionError(f"window must be an integer >= 1; got {window!r}")
        return self._imap(func, pairs, total, shared, int(window), progress, show_progress, unit)

    def _imap(
        self,
        func: Callable[[S, T], R],
        pairs: Iterator[tuple[T, int]],
        total: int | None,
        shared: S,
        window: int,
        progress: str | None,
        show_progress: bool | None,
        unit: str,
    ) -> Iterator[R]:
        show = False if progress is None else show_progress
        with progress_bar(total, desc=progress or "", progress=show, unit=unit) as bar:
            if self.client is None:
                for t, wt in pairs:
                    yield func(shared, t)
                    bar.update(wt)
            else:
                yield from self._imap_dask(func, pairs, shared, window, bar)

    def _imap_dask(
        self,
        func: Callable[[S, T], R],
        pairs: Iterator[tuple[T, int]],
        shared: S,
        window: int,
        bar: Any,
    ) -> Iterator[R]:
        first = next(pairs, None)
        if first is None:
            return
        pairs = chain([first], pairs)
        dd = _distributed()
        client = self.client
        pending: dict[str, tuple[int, Any]] = {}  # key -> (task index, future)
        ready: dict[int, Any] = {}  # the reorder buffer: finished, waiting for an earlier one
        weight: dict[int, int] = {}  # bar weight of each task submitted and not yet yielded
        ref: Any = None
        sent = 0
        with _Interrupts() as interrupts:
            try:
                ref = client.scatter(shared, broadcast=True, hash=False)
                done = dd.as_completed(loop=client.loop, with_results=True)

                def refill() -> None:
                    nonlocal sent
                    room = window - len(pending) - len(ready)
                    batch = list(islice(pairs, max(room, 0)))
                    if not batch:
                        return
                    _check_task_count(sent + len(batch))
                    futs = client.map(func, [ref] * len(batch), [t for t, _ in batch], pure=False)
                    for j, (f, (_, wt)) in enumerate(zip(futs, batch, strict=True)):
                        pending[f.key] = (sent + j, f)
                        weight[sent + j] = wt
                        done.add(f)
                    sent += len(batch)

                refill()
                nxt = 0
                for fut, value in done:
                    interrupts.check()
                    i, _ = pending.pop(fut.key)
                    fut.release()
                    ready[i] = value
                    while nxt in ready:
                        out = ready.pop(nxt)
                        bar.update(weight.pop(nxt))
                        nxt += 1
                        refill()
                        yield out
                    refill()
                interrupts.check()
            except dd.KilledWorker as exc:
                raise ExecutionError(
                    f"a chunk was on Dask workers that died too often "
                    f"(distributed.scheduler.allowed-failures): {exc}",
                    address=self.address,
                ) from None
            finally:  # on success a no-op; on Ctrl-C, an error or an early exit: nothing queued
                left = [f for _, f in pending.values()]
                if left:
                    client.cancel(left)
                for f in [*left, ref]:
                    if f is not None:
                        f.release()

    def map(
        self,
        func: Callable[[S, T], R],
        tasks: Sequence[T],
        *,
        shared: S = None,  # type: ignore[assignment]
        progress: str | None = None,
        show_progress: bool | None = None,
        weights: Sequence[int] | None = None,
        unit: str = "chunk",
    ) -> list[R]:
        """``[func(shared, t) for t in tasks]``, here or on the workers, in task order.

        Args:
            func: A module-level (picklable) function of ``(shared, task)``; its result
                should be small (a reduction of the chunk).
            tasks: Small picklable chunk descriptions.
            shared: The object every call needs (e.g. the arm); shipped once per worker.
            progress: Label of the progress bar over the chunks; ``None``: no bar.
            show_progress: ``None`` (default) shows the bar on a terminal only (after 1 s),
                ``True`` always, ``False`` never.
            weights: What each task counts on the bar (default 1 per chunk).
            unit: The bar's unit (e.g. ``"config"`` with weights = chunk sizes).

        Returns:
            The results, ``results[i] = func(shared, tasks[i])``.

        Raises:
            KeyboardInterrupt: Ctrl-C; the outstanding futures are cancelled first.
            ExecutionError: A task lost its worker too often (Dask's ``KilledWorker``).
            LimitError: More than :data:`ftpin.limits.MAX_TASKS` tasks on Dask.
            Exception: Whatever ``func`` raised (with its type), on the first failed task.
        """
        tasks = list(tasks)
        items = self.imap(
            func,
            tasks,
            shared=shared,
            window=max(len(tasks), 1),  # everything submitted at once
            progress=progress,
            show_progress=show_progress,
            weights=weights,
            unit=unit,
        )
        return list(items)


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
    # imports Dask: only with a local cluster
    from ftpin.dask_worker import IgnoreInterrupts, QuietClosedScheduler

    try:
        for plugin in (IgnoreInterrupts(), QuietClosedScheduler()):
            client.register_plugin(plugin, name=plugin.name)
    except Exception as exc:
        _close_quietly(client, cluster)
        raise ExecutionError(
            f"could not set up the local Dask workers: {type(exc).__name__}: {exc}"
        ) from None
    return client, cluster


def _connect(dd: Any, address: str) -> tuple[Any, Any]:
    _check_reachable(address)
    try:
        c = dd.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ExecutionError(
            f"cannot reach the Dask scheduler at {address} within {CONNECT_TIMEOUT:g} s "
            f"({type(exc).__name__}: {exc}); check the address and that a scheduler runs "
            f"there (`dask scheduler`)",
            address=address,
        ) from None
    return c, None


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
    50. A worker over its memory limit is still stopped, within a second.

    Ctrl-C: a terminal sends SIGINT to its whole foreground process group, the workers too.
    Only this process should act on it (cancel the futures, close the cluster); a worker
    interrupted mid-task prints a traceback. So SIGINT is ignored while the cluster starts:
    the worker processes inherit that and never see a terminal's Ctrl-C. The price: a Ctrl-C
    pressed during those one or two seconds is lost (press it again once the run has
    started). A worker that Dask restarts later (after a lost worker) ignores it too: the
    :class:`ftpin.dask_worker.IgnoreInterrupts` plugin is set up in every worker that joins.
    :class:`ftpin.dask_worker.QuietClosedScheduler` keeps Dask's harmless "failed heartbeat"
    traceback, which a worker may print while the cluster closes, off the user's terminal.
    """
    import dask

    key = "distributed.nanny.pre-spawn-environ"
    names = [*dask.config.get(key), "PYTHONHASHSEED"]
    saved = {k: os.environ.get(k) for k in names}
    try:
        quiet = {
            f"{key}.MALLOC_TRIM_THRESHOLD_": None,
            # the statistical profiler takes the GIL from the chunk every 10 ms
            "distributed.worker.profile.enabled": False,
            # event-loop callbacks that wake every 20 / 100 / 500 ms in the workers and the
            # scheduler: idle, they cost 25 ms/s per worker and 50 ms/s in this process
            "distributed.admin.tick.interval": "1s",
            "distributed.worker.memory.monitor-interval": "1s",
            "distributed.admin.system-monitor.interval": "5s",
        }
        with dask.config.set(quiet), _SigintIgnored():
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


class _SigintIgnored:
    """Ignore SIGINT in this process while local workers start; see :func:`_local_cluster`.

    The worker processes spawned meanwhile inherit the ignored signal (Python leaves a SIGINT
    that is ignored at start-up ignored), so a terminal's Ctrl-C never interrupts them. Off the
    main thread signal handlers cannot change, and nothing is done.
    """

    def __enter__(self) -> None:
        self._saved: Any = None
        if threading.current_thread() is threading.main_thread():
            self._saved = signal.signal(signal.SIGINT, signal.SIG_IGN)

    def __exit__(self, *exc: object) -> None:
        if self._saved is not None:
            signal.signal(signal.SIGINT, self._saved)


class _Interrupts:
    """Ctrl-C while Dask results are awaited: raised as usual and also counted, so that one
    landing in a finaliser (Python prints and drops an exception raised in ``__del__``, such
    as a released Dask future's) still stops a stream at its next result.

    One handler for the process, installed from the main thread while at least one stream
    is open (streams may close in any order: generators) and only in place of Python's
    default one; the handler that was there comes back when the last stream closes. A
    stream in another thread sees the count too, but installs nothing.
    """

    _lock = threading.Lock()
    _open = 0  # streams that installed (or share) the handler
    _saved: Any = None
    _count = 0  # Ctrl-Cs the handler has seen

    def __enter__(self) -> _Interrupts:
        cls = type(self)
        self._seen = cls._count
        self._shares = False
        if threading.current_thread() is threading.main_thread():
            with cls._lock:
                current = signal.getsignal(signal.SIGINT)
                if current is signal.default_int_handler:  # (also if it was put back)
                    cls._saved = signal.signal(signal.SIGINT, _Interrupts._handle)
                    current = _Interrupts._handle
                if current is _Interrupts._handle:
                    cls._open += 1
                    self._shares = True
        return self

    @staticmethod
    def _handle(signum: int, frame: Any) -> None:
        _Interrupts._count += 1
        raise KeyboardInterrupt

    def check(self) -> None:
        """Raise :class:`KeyboardInterrupt` if Ctrl-C was pressed since :meth:`__enter__`."""
        if type(self)._count != self._seen:
            raise KeyboardInterrupt

    def __exit__(self, *exc: object) -> None:
        cls = type(self)
        if not self._shares or threading.current_thread() is not threading.main_thread():
            return  # (a generator closed in another thread leaves the handler, which raises)
        self._shares = False
        with cls._lock:
            cls._open -= 1
            if cls._open == 0 and signal.getsignal(signal.SIGINT) is _Interrupts._handle:
                signal.signal(signal.SIGINT, cls._saved)
                cls._saved = None


def _check_reachable(address: str) -> None:
    """A plain TCP connection to the scheduler's port first: a refused connection is reported
    at once, not after Dask's retries for :data:`CONNECT_TIMEOUT` seconds."""
    hostport = address.split("://", 1)[-1]
    host, _, port = hostport.rpartition(":")
    host = host.strip("[]")
    try:
        with socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT):
            pass
    except OSError as exc:
        raise ExecutionError(
            f"cannot reach the Dask scheduler at {address} "
            f"({type(exc).__name__}: {exc or 'timed out'}); check the address and that a "
            f"scheduler runs there (`dask scheduler`)",
            address=address,
        ) from None


def _check_workers_import(ex: Execution) -> None:
    """Every connected worker imports ftpin; else close what we opened and say which worker
    failed and how. A scheduler without workers is an error too (tasks would wait forever)."""
    try:
        replies = ex.client.run(_probe_function(), on_error="return")
    except BaseException:
        ex.close()
        raise
    if not replies:
        ex.close()
        raise ExecutionError(
            f"the Dask scheduler at {ex.address} has no workers; start some "
            f"(`dask worker {ex.address}`)",
            address=ex.address,
        )
    for worker, reply in sorted(replies.items()):
        if isinstance(reply, BaseException):
            ex.close()
            raise ExecutionError(
                f"Dask worker {worker} cannot import ftpin: {type(reply).__name__}: {reply}; "
                f"install ftpin (the same version) in the workers' environment",
                address=ex.address,
                worker=str(worker),
            )
