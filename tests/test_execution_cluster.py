"""Clusters started by hand (``dask scheduler``, ``dask worker ADDRESS``): what ftpin says
when they have no workers or lose them, and the allocator ftpin sets up in their workers.

The clusters are real processes of this machine on 127.0.0.1, killed by their PIDs; the
independent references are the in-process run (for the numbers) and glibc's own accounting
of mapped memory (``mallinfo2``, for the allocator).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

import ftpin
from ftpin.errors import FtpinWarning
from ftpin.execution import CONNECT_TIMEOUT, ExecutionError, resolve_execution

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="POSIX processes and glibc")
distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class _Cluster:
    address: str
    scheduler: subprocess.Popen
    workers: list[subprocess.Popen]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def _user_cluster(workers: int, *, nanny: bool = True) -> Iterator[_Cluster]:
    """``dask scheduler`` and ``workers`` x ``dask worker ADDRESS`` (one thread each), as a
    user starts them; every process is killed at the end."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    # the workers import this checkout's ftpin, and this module (for its functions)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "tests")]))
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env}
    quiet["start_new_session"] = True  # a process group to kill, with the nanny's workers
    dask = [sys.executable, "-m", "dask"]
    sched = subprocess.Popen(
        [*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
        **quiet,  # type: ignore[call-overload]
    )
    procs = [sched]
    try:
        deadline = time.monotonic() + 60
        while True:
            with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 1):
                break
            assert time.monotonic() < deadline and sched.poll() is None, "no scheduler"
            time.sleep(0.1)
        worker = [*dask, "worker", address, "--nthreads", "1", "--no-dashboard"]
        worker += ["--host", "127.0.0.1"] + ([] if nanny else ["--no-nanny"])
        ws = [subprocess.Popen(worker, **quiet) for _ in range(workers)]  # type: ignore[call-overload]
        procs += ws
        if workers:
            with distributed.Client(address, timeout=30) as c:
                c.wait_for_workers(workers, timeout=60)
        yield _Cluster(address, sched, ws)
    finally:
        _kill_all(procs)


def _kill_all(procs: list[subprocess.Popen]) -> None:
    """Kill ``procs`` and what they started (a nanny's worker): each is its own session."""
    for p in procs:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(p.pid, signal.SIGKILL)
        p.wait(30)


def _worker_pids(address: str) -> list[int]:
    with distributed.Client(address, timeout=30) as c:
        return sorted(c.run(os.getpid).values())


def _kill_when_busy(address: str, pid: int, killed: list[float]) -> None:
    """Kill ``pid`` (SIGKILL) once the cluster at ``address`` has tasks processing."""
    with distributed.Client(address, timeout=30) as c:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if any(c.processing().values()):
                break
            time.sleep(0.05)
        time.sleep(0.3)  # well inside a chunk
        os.kill(pid, signal.SIGKILL)
        killed.append(time.monotonic())


def _cli(capsys, *argv: str) -> tuple[int, str, str]:  # type: ignore[no-untyped-def]
    from ftpin.cli.main import main

    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# --------------------------------------------------------------------------- no workers
def test_a_scheduler_without_workers_is_one_line_after_a_bounded_wait(capsys, monkeypatch) -> None:
    import ftpin.execution.jobs as jobs

    monkeypatch.setattr(jobs, "WORKER_WAIT", 2.0)
    with _user_cluster(0) as c:
        t0 = time.monotonic()
        code, out, err = _cli(
            capsys, "analyze", "planar3r", "--samples", "50", "--scheduler", c.address
        )
        took = time.monotonic() - t0
        with pytest.raises(ExecutionError, match="has no workers") as info:
            resolve_execution(scheduler=c.address)
    assert code == 2 and out == "", err
    assert err.count("\n") == 1 and err.startswith("ftpin: error:"), err
    assert f"the Dask cluster at {c.address} has no workers" in err
    assert "none joined within 2 s" in err and f"dask worker {c.address}" in err
    assert 2.0 <= took < 2.0 + CONNECT_TIMEOUT + 5  # the documented wait, not forever
    assert info.value.address == c.address


# --------------------------------------------------------------------------- lost workers
def test_losing_the_last_worker_mid_run_is_one_line_and_writes_nothing(
    capsys, monkeypatch, tmp_path: Path
) -> None:
    import ftpin.execution.jobs as jobs

    monkeypatch.setattr(jobs, "WORKER_WAIT", 2.0)
    png = tmp_path / "h.png"
    with _user_cluster(1, nanny=False) as c:  # no nanny: nothing restarts it
        (pid,) = _worker_pids(c.address)
        killed: list[float] = []
        killer = threading.Thread(target=_kill_when_busy, args=(c.address, pid, killed))
        killer.start()
        argv = ["analyze", "panda", "--samples", "400000", "--failures", "2", "--seed", "1"]
        code, out, err = _cli(capsys, *argv, "--scheduler", c.address, "--histogram", png)
        done = time.monotonic()
        killer.join(60)
    assert killed, "the worker was not killed mid-run"
    assert code == 2 and out == "", err
    assert err.count("\n") == 1 and err.startswith("ftpin: error:"), err
    assert f"the Dask cluster at {c.address} lost its last worker" in err
    assert "none joined within 2 s" in err and "the run stopped without a result" in err
    assert done - killed[0] < 2.0 + 10  # the wait, then the error
    assert not png.exists()


def test_a_restarted_worker_carries_the_run_on_with_the_same_numbers(panda: ftpin.Arm) -> None:
    """The nanny restarts the only worker: the arm it held is gone with it, so ftpin ships it
    again and resubmits; same statistics as in this process, and a warning says so."""
    kw = dict(seed=3, failures=2, progress=False)
    here = ftpin.sample_statistics(panda, 60_000, **kw)
    with _user_cluster(1) as c:
        (pid,) = _worker_pids(c.address)
        killed: list[float] = []
        killer = threading.Thread(target=_kill_when_busy, args=(c.address, pid, killed))
        killer.start()
        with pytest.warns(FtpinWarning, match=rf"Dask worker \S+ left the cluster at {c.address}"):
            there = ftpin.sample_statistics(panda, 60_000, scheduler=c.address, **kw)
        killer.join(60)
        assert killed and _worker_pids(c.address) != [pid]  # a new worker did the rest
    assert there.to_dict() == here.to_dict()
    for k in here.values:
        assert there.values[k].tobytes() == here.values[k].tobytes(), k  # bit for bit


# --------------------------------------------------------------------------- the allocator
class _MallInfo2(ctypes.Structure):
    _fields_ = [
        (name, ctypes.c_size_t)
        for name in (
            "arena",
            "ordblks",
            "smblks",
            "hblks",
            "hblkhd",
            "usmblks",
            "fsmblks",
            "uordblks",
            "fordblks",
            "keepcost",
        )
    ]


def _worker_state(dask_worker) -> tuple[int, str | None, float, float]:  # type: ignore[no-untyped-def]
    """On a worker: the bytes glibc maps afresh for an 8 MB numpy temporary
    (``mallinfo2().hblkhd``), its ``MALLOC_TRIM_THRESHOLD_``, its profiler's and its tick's
    intervals [ms] (Dask passes the worker by that argument's name)."""
    pc = dask_worker.periodic_callbacks
    trim = os.environ.get("MALLOC_TRIM_THRESHOLD_")
    return _mapped_by_a_temporary(), trim, pc["profile"].callback_time, pc["tick"].callback_time


def _mapped_by_a_temporary() -> int:
    """Bytes glibc maps afresh for an 8 MB numpy temporary, after one has been freed."""
    import numpy as np

    libc = ctypes.CDLL("libc.so.6")
    libc.mallinfo2.restype = _MallInfo2
    np.ones(1 << 20).sum()  # one freed already: glibc's dynamic threshold has risen
    before = libc.mallinfo2().hblkhd
    a = np.ones(1 << 20)
    during = libc.mallinfo2().hblkhd
    del a
    return int(during - before)


def test_ftpin_makes_a_nanny_worker_as_fast_as_its_own_while_connected() -> None:
    from ftpin.execution.plugins import QUIET

    mb8 = 8 * 2**20
    with _user_cluster(1) as c, distributed.Client(c.address, timeout=30) as mine:
        ((mapped, trim, profile, tick),) = mine.run(_worker_state).values()
        # Dask's nanny: every temporary mapped; the profiler every 10 ms, the tick every 20
        assert trim == "65536" and mapped >= mb8 and (profile, tick) == (10, 20)
        with resolve_execution(scheduler=c.address):
            for _ in range(2):  # and a worker that joins later (after the restart) too
                ((mapped, _, profile, tick),) = mine.run(_worker_state).values()
                assert mapped == 0  # from the heap, as in a process without the variable
                assert profile >= 3.6e6 and tick == 1000 * QUIET["tick"][1]
                mine.restart()
        # ftpin left: the worker is as Dask made it again
        ((mapped, _, profile, tick),) = mine.run(_worker_state).values()
        assert mapped >= mb8 and (profile, tick) == (10, 20)
    assert _mapped_by_a_temporary() == 0  # nor does this process (started by no nanny)
