"""Ctrl-C in a terminal during a run on a local Dask cluster (ftpin/execution/jobs.py).

A terminal sends SIGINT to the whole foreground process group: the ftpin process and the
worker processes of the local cluster it started. Only ftpin should act on it (cancel the
futures, close the cluster, exit 130 with one line), and nothing partial is written.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX process groups")


def _workers_started(pid: int, n: int, timeout: float) -> bool:
    """True once ``pid`` has ``n`` worker processes (multiprocessing spawns) past their start
    (4 s of CPU each: more than their imports), so the cluster has started."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        # user CPU [s] of each worker spawn; a child may exit (or be a zombie) between the
        # listing and the reads, and is then not one of them
        kids: list[float] = []
        for p in psutil.Process(pid).children(recursive=True):
            try:
                if "spawn_main" in " ".join(p.cmdline()):
                    kids.append(p.cpu_times().user)
            except psutil.Error:
                continue
        if len(kids) >= n and all(cpu > 4.0 for cpu in kids):
            return True
        time.sleep(0.2)
    return False


def _interrupted(argv: list[str], tmp_path: Path, wait: float | None = None) -> None:
    """Run ``argv`` as a terminal's foreground job, Ctrl-C it once its two workers work (and
    ``wait`` more seconds), and check the one-line exit 130."""
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    proc = subprocess.Popen(
        argv,
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's foreground job
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        assert _workers_started(proc.pid, 2, timeout=240), "the workers did not start working"
        if wait:
            time.sleep(wait)
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert err.strip().splitlines() == ["ftpin: interrupted"], err
    assert out == ""


def test_ctrl_c_on_the_process_group_stops_cleanly(tmp_path: Path) -> None:
    png = tmp_path / "h.png"
    argv = [sys.executable, "-m", "ftpin", "analyze", "planar3r", "--samples", "50000000"]
    argv += ["--workers", "2", "--no-progress", "--histogram", str(png)]
    _interrupted(argv, tmp_path)
    assert not png.exists()


def test_ctrl_c_while_two_workspace_passes_share_the_workers(tmp_path: Path) -> None:
    # the Panda's frame and cylinder passes run as two jobs of one loop on the workers: one
    # Ctrl-C stops both, cancels their chunks while the client is open, writes nothing
    npz = tmp_path / "ftw.npz"
    argv = [sys.executable, "-m", "ftpin", "workspace", "panda", "--resolution", "0.05"]
    argv += ["--workers", "2", "--no-progress", "--npz", str(npz)]
    _interrupted(argv, tmp_path, wait=3.0)
    assert not npz.exists()


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")  # the drop itself
def test_a_ctrl_c_dropped_in_a_finaliser_still_stops_the_wait(default_sigint) -> None:
    """Python prints and drops an exception raised in ``__del__`` (a Dask future releases
    itself there): the interrupt is remembered, and the stream raises it at its next step."""
    from ftpin.execution.jobs import _Interrupts

    class Finalised:
        def __del__(self) -> None:
            signal.raise_signal(signal.SIGINT)  # the handler's KeyboardInterrupt is dropped

    before = signal.getsignal(signal.SIGINT)
    with _Interrupts() as interrupts:
        interrupts.check()  # nothing yet
        Finalised()  # collected at once: the interrupt lands in __del__
        with pytest.raises(KeyboardInterrupt):
            interrupts.check()
    assert signal.getsignal(signal.SIGINT) is before  # the default handler is back


def test_a_loop_inside_a_loop_keeps_the_outer_handler(default_sigint) -> None:
    """The outer loop installs the handler and puts the default one back when it ends; an
    inner loop installs nothing, and a Ctrl-C seen while both run stops both."""
    from ftpin.execution.jobs import _Interrupts

    before = signal.getsignal(signal.SIGINT)
    with _Interrupts() as outer:
        installed = signal.getsignal(signal.SIGINT)
        assert installed is not before
        with _Interrupts() as inner:
            with pytest.raises(KeyboardInterrupt):
                signal.raise_signal(signal.SIGINT)
            for loop in (inner, outer):
                with pytest.raises(KeyboardInterrupt):
                    loop.check()
        assert signal.getsignal(signal.SIGINT) is installed  # the outer loop still runs
    assert signal.getsignal(signal.SIGINT) is before
    with _Interrupts() as fresh:  # a new loop starts from no interrupt
        fresh.check()
