"""The worker set-up of the local Dask clusters ftpin starts (ftpin/execution/plugins.py).

Read back from the worker processes themselves: their SIGINT disposition, and whether a
SIGINT sent to a worker's PID leaves it running, also for a worker that the nanny restarted
after it was killed.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def _disposition() -> tuple[int, str]:
    import os as _os
    import signal as _signal

    return _os.getpid(), str(_signal.getsignal(_signal.SIGINT))


def _pids(client) -> dict[str, tuple[int, str]]:  # type: ignore[no-untyped-def]
    return dict(client.run(_disposition))


def test_started_and_restarted_workers_ignore_sigint() -> None:
    pytest.importorskip("distributed")
    from ftpin.execution import resolve_execution

    ignored = str(signal.SIG_IGN)
    with resolve_execution(workers=2) as ex:
        client = ex.client
        before = _pids(client)
        assert len(before) == 2 and all(d == ignored for _, d in before.values()), before
        victim = sorted(before.values())[0][0]
        os.kill(victim, signal.SIGKILL)  # the nanny restarts it
        deadline = time.monotonic() + 60
        after = before
        while time.monotonic() < deadline:
            time.sleep(0.5)
            try:
                after = _pids(client)
            except Exception:  # a worker in the middle of its restart
                continue
            if len(after) == 2 and victim not in {p for p, _ in after.values()}:
                break
        new = [p for p, _ in after.values() if p not in {q for q, _ in before.values()}]
        assert len(new) == 1, (before, after)
        assert all(d == ignored for _, d in after.values()), after
        os.kill(new[0], signal.SIGINT)  # what a terminal's Ctrl-C does to it
        time.sleep(1.0)
        again = _pids(client)
        assert new[0] in {p for p, _ in again.values()} and len(again) == 2


def test_setup_off_the_main_thread_changes_nothing() -> None:
    pytest.importorskip("distributed")
    from ftpin.execution.plugins import IgnoreInterrupts

    before = signal.getsignal(signal.SIGINT)
    t = threading.Thread(target=IgnoreInterrupts().setup, args=(None,))
    t.start()
    t.join()
    assert signal.getsignal(signal.SIGINT) is before


def test_a_cluster_whose_workers_cannot_be_set_up_is_closed_and_named(monkeypatch) -> None:
    distributed = pytest.importorskip("distributed")
    from ftpin.execution import ExecutionError, resolve_execution

    def refuse(self, plugin, name=None, **kw):  # type: ignore[no-untyped-def]
        raise RuntimeError("no plugins here")

    monkeypatch.setattr(distributed.Client, "register_plugin", refuse)
    closed: list[int] = []
    close = distributed.LocalCluster.close

    def counted_close(self, *a, **k):  # type: ignore[no-untyped-def]
        closed.append(1)
        return close(self, *a, **k)

    monkeypatch.setattr(distributed.LocalCluster, "close", counted_close)
    with pytest.raises(
        ExecutionError, match="could not set up the local Dask workers: RuntimeError: no plugins"
    ):
        resolve_execution(workers=1).client  # noqa: B018 - starting it is the point
    assert closed, "the cluster that could not be set up was left running"


def _log_in_worker(message: str, closed: bool) -> None:
    """Log ``message`` as Dask's worker logs its heartbeat error, with a closed connection
    (or another OSError) as the exception."""
    import logging

    from distributed.comm.core import CommClosedError

    try:
        raise CommClosedError("in <TCP (closed)>: Stream is closed") if closed else TimeoutError()
    except OSError:
        logging.getLogger("distributed.worker").exception(message)


def test_closed_scheduler_filter_drops_only_the_closed_heartbeat() -> None:
    pytest.importorskip("distributed")
    import logging

    from distributed.comm.core import CommClosedError

    from ftpin.execution.plugins import HEARTBEAT_FAILED, ClosedSchedulerFilter

    def record(message: str, exc: BaseException | None) -> logging.LogRecord:
        info = (type(exc), exc, None) if exc is not None else None
        return logging.LogRecord("distributed.worker", logging.ERROR, "", 0, message, (), info)

    keep = ClosedSchedulerFilter().filter
    closed = CommClosedError("Stream is closed")
    assert not keep(record(HEARTBEAT_FAILED + ".", closed))
    assert keep(record(HEARTBEAT_FAILED + ".", TimeoutError()))  # another cause: kept
    assert keep(record(HEARTBEAT_FAILED + ".", None))
    assert keep(record("Compute Failed", closed))  # another message: kept


def test_local_workers_do_not_print_the_closed_heartbeat_error(capfd) -> None:
    # the workers write to the stderr they inherited from this process (captured by capfd)
    pytest.importorskip("distributed")
    from ftpin.execution import resolve_execution
    from ftpin.execution.plugins import HEARTBEAT_FAILED

    with resolve_execution(workers=1) as ex:
        ex.client.run(_log_in_worker, HEARTBEAT_FAILED + ".", True)
        ex.client.run(_log_in_worker, HEARTBEAT_FAILED + " (timeout).", False)
        ex.client.run(_log_in_worker, "another worker error", True)
        time.sleep(0.5)  # the workers' stderr is not this process's
    err = capfd.readouterr().err
    assert HEARTBEAT_FAILED + " (timeout)." in err and "another worker error" in err, err
    assert HEARTBEAT_FAILED + ".\n" not in err, err
