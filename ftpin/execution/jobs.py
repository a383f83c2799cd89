"""Chunks of work and how they run: one loop, in this process or on Dask workers.

A :class:`Job` is a module-level function ``func(shared, task)`` over tasks that come in
rounds, with what to do with each result (collect it, or ``reduce`` it) and, after each
round, whether to stop (``after_round``). :func:`run_jobs` runs several jobs at once: in
this process one after the other, on Dask interleaved on the same workers from one loop of
this thread (no threads of ftpin's own). Either way each job's results reach it in task
order, so a reduction never depends on where, or in which order, the chunks ran.

On Dask, this is the one place that handles what can go wrong while the chunks run:

* Ctrl-C cancels every outstanding future and raises :class:`KeyboardInterrupt`;
* a worker that left during the run is reported at its end (a
  :class:`~ftpin.errors.FtpinWarning`); Dask reran its chunks elsewhere, and a chunk's
  result depends only on ``(shared, task)``;
* when the last worker goes, the shared objects it held go with it: the loop waits up to
  :data:`WORKER_WAIT` for a worker, ships them again and resubmits what was outstanding, or
  raises :class:`~ftpin.execution.errors.ExecutionError`;
* a chunk whose workers died too often (Dask's ``KilledWorker``) is an ExecutionError;
* leaving early (an error, a job's stop) cancels what is outstanding.
"""

from __future__ import annotations

import importlib
import signal
import threading
import warnings
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from ftpin.errors import FtpinWarning
from ftpin.execution.errors import ExecutionError
from ftpin.execution.repeatability import check_task_count
from ftpin.progress import ProgressMeter

__all__ = ["MAX_RECOVERIES", "WORKER_WAIT", "Job", "run_jobs"]

S = TypeVar("S")
T = TypeVar("T")
R = TypeVar("R")

WORKER_WAIT: float = 10.0
"""Seconds to wait for a worker: at the connection to a scheduler that has none yet, and
after a cluster lost its last worker mid-run [s]."""

MAX_RECOVERIES: int = 3
"""Times one run ships its shared objects again after the cluster lost them (its last
worker) before it gives up [1]."""


@dataclass(frozen=True)
class Job(Generic[S, T, R]):
    """``func(shared, task)`` for every task of every round, results in task order.

    Attributes:
        func: A module-level (picklable) function of ``(shared, task)``; its result should be
            small (a reduction of the chunk, never raw Jacobians).
        rounds: Sequences of small picklable tasks. A lazy iterable is drawn a round at a time:
            in this process after the previous round's ``after_round``; on Dask as soon as
            the workers have room, while the previous round ends (a stop cancels it).
        shared: What every call needs (the arm, a sampling problem); shipped once per worker.
        reduce: Called with each result in task order; ``None``: the results are collected.
        after_round: Called after the last result of each round is reduced; ``True`` stops
            the job (its later rounds are never reduced).
        weight: What a task counts for the progress (default 1).
    """

    func: Callable[[S, T], R]
    rounds: Iterable[Sequence[T]]
    shared: S | None = None
    reduce: Callable[[R], object] | None = None
    after_round: Callable[[], bool] | None = None
    weight: Callable[[T], float] | None = None

    def weight_of(self, task: T) -> float:
        """The progress weight of ``task``."""
        return 1.0 if self.weight is None else float(self.weight(task))


def run_jobs(
    client: Any, jobs: Sequence[Job[Any, Any, Any]], meter: ProgressMeter, window: int
) -> list[list[Any] | None]:
    """Run ``jobs``: with ``client`` ``None`` in this process, else on its Dask workers with
    at most ``window`` results of each job outstanding or waiting for an earlier one.

    Returns:
        Per job, its results in task order, or ``None`` for a job with ``reduce``.
    """
    streams = [_Stream(job) for job in jobs]
    for s in streams:  # the first round of every job is known at once
        s.draw(meter)
    if client is None:
        for s in streams:
            s.run_here(meter)
    else:
        _DaskLoop(client, streams, meter, window).run()
    return [s.results for s in streams]


class _Stream:
    """One job's state in a run: the tasks drawn and not yet sent, the results waiting for an
    earlier one, the next index to reduce."""

    def __init__(self, job: Job[Any, Any, Any]) -> None:
        self.job = job
        self.rounds: Iterator[Sequence[Any]] = iter(job.rounds)
        self.queue: deque[tuple[int, Any]] = deque()  # drawn, not sent: (index, task)
        self.drawn = 0
        self.ends: set[int] = set()  # indices that end a round
        self.ready: dict[int, Any] = {}
        self.next = 0
        self.done = False  # stopped, or every round reduced
        self.results: list[Any] | None = [] if job.reduce is None else None

    def draw(self, meter: ProgressMeter) -> bool:
        """Draw the next round into the queue; ``False`` when there is none."""
        if self.done:
            return False
        for tasks in self.rounds:
            tasks = list(tasks)
            if not tasks:
                continue
            meter.add(sum(self.job.weight_of(t) for t in tasks))
            self.queue.extend(enumerate(tasks, self.drawn))
            self.drawn += len(tasks)
            self.ends.add(self.drawn - 1)
            return True
        if self.next == self.drawn:
            self.done = True
        return False

    def deliver(self, i: int, value: Any, weight: float, meter: ProgressMeter) -> None:
        """Result ``i`` (of a task of ``weight``) arrived: reduce what is now in order (and
        count it done); stop after a round if asked."""
        self.ready[i] = (value, weight)
        while not self.done and self.next in self.ready:
            out, w = self.ready.pop(self.next)
            meter.advance(w)
            if self.results is None:
                self.job.reduce(out)  # type: ignore[misc]
            else:
                self.results.append(out)
            end = self.next in self.ends
            self.next += 1
            if end and self.job.after_round is not None and self.job.after_round():
                self.stop()

    def stop(self) -> None:
        """No more results are wanted."""
        self.done = True
        self.queue.clear()
        self.ready.clear()

    def run_here(self, meter: ProgressMeter) -> None:
        """The job in this process, one task at a time."""
        while self.queue or self.draw(meter):
            i, t = self.queue.popleft()
            self.deliver(i, self.job.func(self.job.shared, t), self.job.weight_of(t), meter)
        self.done = True


class _DaskLoop:
    """The jobs of one run on Dask, driven from this thread (see the module docstring)."""

    def __init__(
        self, client: Any, streams: list[_Stream], meter: ProgressMeter, window: int
    ) -> None:
        self.dd = importlib.import_module("distributed")
        self.client = client
        self.address = str(client.scheduler.address)
        self.streams = streams
        self.meter = meter
        self.window = window
        self.pending: dict[str, tuple[_Stream, int, Any, Any]] = {}  # key: stream, i, task, fut
        self.refs: dict[int, Any] = {}  # id(shared) -> its future on the workers
        self.recoveries = 0
        self.workers = set(client.nthreads())

    def run(self) -> None:
        self.arrivals = self.dd.as_completed(loop=self.client.loop, with_results=True)
        with _Interrupts() as interrupts:
            try:
                self.ship()
                for s in self.streams:
                    self.refill(s)
                for fut, value in self.arrivals:
                    interrupts.check()
                    self.arrived(fut, value)
                    if not self.pending:
                        break
                interrupts.check()
                _say_who_left(self.client, self.address, self.workers)
            except self.dd.KilledWorker as exc:
                raise ExecutionError(
                    f"a chunk was on Dask workers that died too often "
                    f"(distributed.scheduler.allowed-failures): {exc}",
                    address=self.address,
                ) from None
            finally:  # the shared objects released; after Ctrl-C, an error or a stop, the rest
                self.forget()

    def ship(self) -> None:
        """Scatter every distinct shared object to every worker (once per run)."""
        for s in self.streams:
            key = id(s.job.shared)
            if key not in self.refs:  # a list, so that Dask ships the object, not its items
                self.refs[key] = self.client.scatter([s.job.shared], broadcast=True, hash=False)[0]

    def refill(self, s: _Stream) -> None:
        """Send ``s``'s next tasks while it has room (drawing rounds as needed)."""
        mine = sum(1 for e in self.pending.values() if e[0] is s)
        room = self.window - mine - len(s.ready)
        batch: list[tuple[int, Any]] = []
        while room > len(batch) and (s.queue or s.draw(self.meter)):
            check_task_count(s.drawn)
            batch.append(s.queue.popleft())
        self.submit(s, batch)

    def submit(self, s: _Stream, batch: list[tuple[int, Any]]) -> None:
        if not batch:
            return
        ref = self.refs[id(s.job.shared)]
        tasks = [t for _, t in batch]
        futs = self.client.map(s.job.func, [ref] * len(tasks), tasks, pure=False)
        for f, (i, t) in zip(futs, batch, strict=True):
            self.pending[f.key] = (s, i, t, f)
        self.arrivals.update(futs)

    def arrived(self, fut: Any, value: Any) -> None:
        entry = self.pending.pop(fut.key, None)
        if entry is None:  # a future resubmitted, or of a stopped job
            fut.release()
            return
        s, i, t, _ = entry
        if fut.cancelled():  # its shared object is gone: the cluster lost its last worker
            self.pending[fut.key] = entry
            self.recover()
            return
        fut.release()
        s.deliver(i, value, s.job.weight_of(t), self.meter)
        if not s.done:
            self.refill(s)
            return
        stopped = [k for k, e in self.pending.items() if e[0] is s]
        self.cancel([self.pending.pop(k)[3] for k in stopped])

    def recover(self) -> None:
        """The shared objects were lost with the workers that held them: wait for a worker,
        ship them again and resubmit everything outstanding."""
        self.recoveries += 1
        if self.client.status != "running":
            raise ExecutionError(
                f"lost the connection to the Dask scheduler at {self.address}; the run stopped "
                f"without a result",
                address=self.address,
            )
        if self.recoveries > MAX_RECOVERIES:
            raise ExecutionError(
                f"the Dask cluster at {self.address} lost its workers {self.recoveries} "
                f"times during the run (at most ftpin.execution.MAX_RECOVERIES = "
                f"{MAX_RECOVERIES}); the run stopped without a result",
                address=self.address,
            )
        try:
            self.client.wait_for_workers(1, timeout=WORKER_WAIT)
        except (TimeoutError, OSError):
            raise ExecutionError(
                f"the Dask cluster at {self.address} lost its last worker and none joined "
                f"within {WORKER_WAIT:g} s (ftpin.execution.WORKER_WAIT); the run stopped "
                f"without a result. Start workers (`dask worker {self.address}`) and run again",
                address=self.address,
            ) from None
        self.workers = _say_who_left(self.client, self.address, self.workers)
        old = self.forget()
        self.ship()
        for s in self.streams:
            self.submit(s, [(i, t) for st, i, t, _ in old if st is s])

    def forget(self) -> list[tuple[_Stream, int, Any, Any]]:
        """Cancel and release every outstanding future and the shared objects; what was
        outstanding."""
        old = list(self.pending.values())
        self.pending.clear()
        self.cancel([e[3] for e in old] + list(self.refs.values()), release=True)
        self.refs.clear()
        return old

    def cancel(self, futures: list[Any], *, release: bool = False) -> None:
        if futures and self.client.status == "running":
            try:
                self.client.cancel(futures)
            except Exception:  # pragma: no cover - a client closing under us
                pass
        if release:
            for f in futures:
                f.release()


def _say_who_left(client: Any, address: str, before: set[str]) -> set[str]:
    """Warn about every worker of ``before`` that is no longer in the cluster; the workers
    now (``before`` if the client cannot tell)."""
    try:
        now = set(client.nthreads())
    except Exception:  # a client closing: nothing to say
        return before
    for w in sorted(before - now):
        warnings.warn(
            f"Dask worker {w} left the cluster at {address} during the run; its unfinished "
            f"chunks ran again on the workers left or joined, with the same numbers (a "
            f"chunk's result depends only on the chunk)",
            FtpinWarning,
            stacklevel=4,
        )
    return now


class _Interrupts:
    """Ctrl-C while Dask results are awaited: raised as usual and also counted, so that one
    landing in a finaliser (Python prints and drops an exception raised in ``__del__``, such
    as a released Dask future's) still stops the loop at its next result.

    The handler replaces Python's default one (from the main thread only) while a loop runs;
    the default comes back when that loop ends. A loop inside it, or in another thread,
    installs nothing and sees the same count.
    """

    count = 0  # Ctrl-Cs the handler has seen

    def __enter__(self) -> _Interrupts:
        self.seen, self.saved = _Interrupts.count, None
        main = threading.current_thread() is threading.main_thread()
        if main and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self.saved = signal.signal(signal.SIGINT, _Interrupts._handle)
        return self

    @staticmethod
    def _handle(signum: int, frame: Any) -> None:
        _Interrupts.count += 1
        raise KeyboardInterrupt

    def check(self) -> None:
        """Raise :class:`KeyboardInterrupt` if Ctrl-C was pressed since :meth:`__enter__`."""
        if _Interrupts.count != self.seen:
            raise KeyboardInterrupt

    def __exit__(self, *exc: object) -> None:
        if self.saved is not None:
            signal.signal(signal.SIGINT, self.saved)
