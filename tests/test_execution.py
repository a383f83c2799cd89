"""The execution layer (ftpin.execution): in-process and Dask runs give the same numbers.

Independent references: the in-process run (plain Python loop over the chunks), numpy's
own ``SeedSequence.spawn``, Pinocchio on the original (unpickled) model. The cluster tests
share one module-scoped LocalCluster on 127.0.0.1 (1 worker, then scaled to 2).
"""

from __future__ import annotations

import dataclasses
import json
import os
import pickle
import signal
import socket
import sys
import threading
import time
import warnings

import numpy as np
import pytest
from _robots import random_arm_urdf

import ftpin
from ftpin.errors import FtpinError, FtpinWarning
from ftpin.execution import (
    CONNECT_TIMEOUT,
    Execution,
    ExecutionError,
    Job,
    max_workers,
    resolve_execution,
    spawn_seeds,
)
from ftpin.limits import LimitError
from ftpin.progress import Progress, ProgressMeter

# --------------------------------------------------------------------------- chunk functions
# Module level, so Dask pickles them by reference; the workers import this module (a spawned
# worker gets the parent's sys.path, which holds tests/).

_UNPICKLED: dict[str, int] = {}  # token -> times a _Counted was unpickled in this process


class _Counted:
    """Holds an arm and counts, per process, how often it was unpickled."""

    def __init__(self, arm: ftpin.Arm, token: str) -> None:
        self.arm = arm
        self.token = token

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        _UNPICKLED[self.token] = _UNPICKLED.get(self.token, 0) + 1


def _jacobian_chunk(shared: _Counted, task: tuple[int, np.random.SeedSequence, float]):
    """Sums of Jacobian entries and the smallest singular value over a random chunk, plus
    where it ran and how often this process unpickled the shared object."""
    count, ss, pause = task
    arm = shared.arm
    Q = arm.sample(count, rng=np.random.default_rng(ss))
    J = arm.jacobian(Q, warn_limits=False)
    sv = np.linalg.svd(J, compute_uv=False)
    if pause:
        time.sleep(pause)
    return float(J.sum()), float(sv[:, -1].min()), os.getpid(), _UNPICKLED.get(shared.token, 0)


def _sleepy(shared: None, task: tuple[int, float]) -> int:
    i, pause = task
    time.sleep(pause)
    return i


def _identity(shared: None, task: int) -> int:
    return task


def _timed(shared: None, task: tuple[int, float]) -> tuple[int, float, float]:
    """Task ``i`` sleeps ``pause`` and says when it started and ended (wall clock [s])."""
    i, pause = task
    t0 = time.time()
    time.sleep(pause)
    return i, t0, time.time()


def _raises(shared: None, task: int) -> int:
    if task == 3:
        raise FtpinError(f"chunk {task} is bad")
    return task


def _poison_ftpin() -> None:
    """On a worker: make ``import ftpin`` fail as on a machine without it."""
    sys.modules["_ftpin_saved"] = sys.modules["ftpin"]
    sys.modules["ftpin"] = None  # type: ignore[assignment]


def _heal_ftpin() -> None:
    if "_ftpin_saved" in sys.modules:  # not on a worker that joined after the poisoning
        sys.modules["ftpin"] = sys.modules.pop("_ftpin_saved")


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def cluster():
    """One LocalCluster (1 worker process) and a client, shared by the cluster tests; as
    docs/scaling.md advises for a user's cluster, without Dask's active memory manager."""
    distributed = pytest.importorskip("distributed")
    import dask

    with dask.config.set({"distributed.scheduler.active-memory-manager.start": False}):
        lc = distributed.LocalCluster(
            n_workers=1,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",
            silence_logs=50,
        )
    client = distributed.Client(lc, set_as_default=False)
    yield lc, client
    client.close()
    lc.close()


def _closed_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


# --------------------------------------------------------------------------- pickling
@pytest.mark.parametrize("which", ["panda", "random"])
def test_arm_pickles_with_identical_jacobians_and_inertia(which: str, panda: ftpin.Arm) -> None:
    arm = panda if which == "panda" else ftpin.Arm.from_urdf(random_arm_urdf(5, seed=4))
    back = pickle.loads(pickle.dumps(arm))
    Q = arm.sample(64, seed=2)
    np.testing.assert_array_equal(back.jacobian(Q), arm.jacobian(Q))
    np.testing.assert_array_equal(back.inertia(Q), arm.inertia(Q))
    assert back.data is not arm.data
    assert back.joint_names == arm.joint_names and back.tip == arm.tip
    np.testing.assert_array_equal(back.q_ref, arm.q_ref)
    assert back.info == arm.info and type(back.info.joints) is type(arm.info.joints)
    with pytest.raises(TypeError):  # still read-only after the round trip
        back.info.joints["x"] = None  # type: ignore[index]
    np.testing.assert_array_equal(
        back.locked([1]).jacobian(Q[:, [0, *range(2, arm.n)]]),
        arm.locked([1]).jacobian(Q[:, [0, *range(2, arm.n)]]),
    )


# --------------------------------------------------------------------------- seeds
def test_spawn_seeds_are_numpy_spawn_children() -> None:
    kids = spawn_seeds(7, 5)
    ref = np.random.SeedSequence(7).spawn(5)
    assert len(kids) == 5
    for a, b in zip(kids, ref, strict=True):
        np.testing.assert_array_equal(a.generate_state(4), b.generate_state(4))
    drawn = spawn_seeds(None, 3)
    again = spawn_seeds(int(drawn[0].entropy), 3)  # the reported seed repeats the streams
    for a, b in zip(drawn, again, strict=True):
        np.testing.assert_array_equal(a.generate_state(4), b.generate_state(4))
    assert spawn_seeds(1, 0) == []


@pytest.mark.parametrize("seed, n", [(-1, 3), (1.5, 3), (True, 3), (1, -1), (1, 2.0)])
def test_spawn_seeds_bad_arguments(seed: object, n: object) -> None:
    with pytest.raises(ExecutionError, match=r"seed|streams"):
        spawn_seeds(seed, n)  # type: ignore[arg-type]


# --------------------------------------------------------------------------- bad arguments
@pytest.mark.parametrize("workers", [0, -2, True, 2.5, "2"])
def test_bad_workers(workers: object) -> None:
    with pytest.raises(ExecutionError, match="workers"):
        resolve_execution(workers=workers)  # type: ignore[arg-type]


def test_too_many_workers() -> None:
    with pytest.raises(LimitError, match="MAX_WORKERS_PER_CORE") as info:
        resolve_execution(workers=max_workers() + 1)
    assert info.value.bound == (os.cpu_count() or 1) * 4
    assert isinstance(info.value, FtpinError)


def test_workers_and_scheduler_together() -> None:
    with pytest.raises(ExecutionError, match=r"workers .*and scheduler"):
        resolve_execution(workers=2, scheduler="tcp://127.0.0.1:8786")


@pytest.mark.parametrize("address", ["", "127.0.0.1", "http://127.0.0.1:80/x", "tcp://a b:1", 5])
def test_bad_scheduler_address(address: object) -> None:
    with pytest.raises(ExecutionError, match="tcp://HOST:PORT"):
        resolve_execution(scheduler=address)  # type: ignore[arg-type]


def test_client_of_the_wrong_type() -> None:
    pytest.importorskip("distributed")
    with pytest.raises(ExecutionError, match="Client; got str"):
        resolve_execution(client="tcp://127.0.0.1:1")


def test_unreachable_scheduler_fails_fast() -> None:
    pytest.importorskip("distributed")
    address = f"tcp://127.0.0.1:{_closed_port()}"
    t0 = time.monotonic()
    with pytest.raises(ExecutionError, match="cannot reach the Dask scheduler") as info:
        resolve_execution(scheduler=address)
    assert time.monotonic() - t0 < CONNECT_TIMEOUT + 5
    assert info.value.address == address


# --------------------------------------------------------------------------- in-process
def test_in_process_map_is_a_loop(panda: ftpin.Arm) -> None:
    ex = resolve_execution()
    assert ex.kind == "in-process" and ex.client is None and ex.n_workers == 1
    tasks = [(50, s, 0.0) for s in spawn_seeds(3, 4)]
    shared = _Counted(panda, "loop")
    seen: list[Progress] = []
    meter = ProgressMeter(seen.append, unit="config")
    got = ex.map(_jacobian_chunk, tasks, shared=shared, weight=lambda t: t[0], progress=meter)
    assert got == [_jacobian_chunk(shared, t) for t in tasks]
    assert [p.done for p in seen] == [0, 50, 100, 150, 200] and seen[-1].total == 200
    with pytest.raises(FtpinError, match="chunk 3 is bad"):
        ex.map(_raises, range(5))


# --------------------------------------------------------------------------- on a cluster
def test_same_numbers_in_process_and_on_1_and_2_workers(cluster, panda: ftpin.Arm) -> None:
    lc, client = cluster
    tasks = [(400, s, 0.0) for s in spawn_seeds(2026, 12)]
    reference = resolve_execution().map(_jacobian_chunk, tasks, shared=_Counted(panda, "ref"))

    ex = resolve_execution(client=client)
    assert ex.kind == "client" and ex.n_workers == 1
    one = ex.map(_jacobian_chunk, tasks, shared=_Counted(panda, "one"))
    assert [r[:2] for r in one] == [r[:2] for r in reference]  # bit for bit
    assert {r[3] for r in one} == {1}  # unpickled once on the worker, not once per task

    lc.scale(2)
    client.wait_for_workers(2, timeout=60)
    assert ex.n_workers == 2
    two = ex.map(_jacobian_chunk, tasks, shared=_Counted(panda, "two"))
    assert [r[:2] for r in two] == [r[:2] for r in reference]
    assert {r[3] for r in two} == {1}  # once per worker, not once per task (12 tasks)
    assert len({r[2] for r in one} | {r[2] for r in two}) >= 2  # both workers were used

    # task order whatever the completion order: the first tasks finish last
    assert ex.map(_sleepy, [(i, 0.05 * (6 - i)) for i in range(6)]) == list(range(6))
    with pytest.raises(FtpinError, match="chunk 3 is bad"):  # the worker's error, same type
        ex.map(_raises, range(6))
    ex.close()  # the caller's client stays open
    assert client.status == "running"


def _kill_a_worker_mid_run(cluster, panda: ftpin.Arm, seed: int, run) -> tuple[list, int]:
    """Start ``run(ex, tasks, shared) -> results`` on 2 workers in a thread, kill one worker
    by its PID once both are busy with chunks, and check that the results equal the
    undisturbed in-process ones. Returns the results and the killed PID."""
    lc, client = cluster
    lc.scale(2)
    client.wait_for_workers(2, timeout=60)
    tasks = [(300, s, 0.15) for s in spawn_seeds(seed, 16)]
    undisturbed = resolve_execution().map(_jacobian_chunk, tasks, shared=_Counted(panda, "u"))
    ex = resolve_execution(client=client)
    pids = client.run(os.getpid)
    got: list = []
    errors: list = []

    def work() -> None:
        try:
            got.extend(run(ex, tasks, _Counted(panda, f"k{seed}")))
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    th = threading.Thread(target=work)
    th.start()
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # wait until both workers are busy with chunks
        busy = client.processing()
        if len(busy) == 2 and all(busy.values()):
            break
        time.sleep(0.05)
    victim = sorted(pids.values())[0]
    assert th.is_alive()  # mid-run
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        os.kill(victim, signal.SIGKILL)
        th.join(120)
    assert not th.is_alive() and not errors, errors
    assert [r[:2] for r in got] == [r[:2] for r in undisturbed]
    lost = [w for w in said if "left the cluster" in str(w.message)]
    assert len(lost) == 1 and issubclass(lost[0].category, FtpinWarning), said
    return got, victim


def test_lost_worker_changes_nothing(cluster, panda: ftpin.Arm) -> None:
    _, client = cluster
    _, victim = _kill_a_worker_mid_run(
        cluster, panda, 11, lambda ex, tasks, shared: ex.map(_jacobian_chunk, tasks, shared=shared)
    )
    client.wait_for_workers(1, timeout=60)
    assert victim not in client.run(os.getpid).values()  # that process is gone


def test_worker_that_cannot_import_ftpin_is_reported(cluster) -> None:
    _, client = cluster
    client.run(_poison_ftpin)
    try:
        with pytest.raises(ExecutionError, match=r"cannot import ftpin: .*Error") as info:
            resolve_execution(client=client)
        assert info.value.worker in client.scheduler_info()["workers"]
    finally:
        client.run(_heal_ftpin)
    assert isinstance(resolve_execution(client=client), Execution)


def _scheduler_tasks(dask_scheduler) -> int:  # Dask passes its Scheduler by this name
    return len(dask_scheduler.tasks)


def test_ctrl_c_cancels_the_futures(cluster, default_sigint) -> None:
    _, client = cluster
    ex = resolve_execution(client=client)
    before = client.run_on_scheduler(_scheduler_tasks)
    timer = threading.Timer(0.8, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            ex.map(_sleepy, [(i, 0.25) for i in range(40)])  # 5 s of work on 2 workers
    finally:
        timer.cancel()
    assert time.monotonic() - t0 < 3.0
    deadline = time.monotonic() + 5
    while client.run_on_scheduler(_scheduler_tasks) > before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert client.run_on_scheduler(_scheduler_tasks) <= before  # nothing left queued


# --------------------------------------------------------------------------- the sweeps
def _same_statistics(a, b) -> None:
    assert a.to_dict() == b.to_dict()
    assert a.values.keys() == b.values.keys()
    for k in a.values:
        np.testing.assert_array_equal(a.values[k], b.values[k])  # bit for bit (nan == nan)


def test_sample_statistics_same_on_workers_and_any_chunking(cluster, panda: ftpin.Arm) -> None:
    from ftpin.analysis import sample_statistics, statistics_of

    _, client = cluster
    kw = dict(seed=5, failures=2, progress=False)
    here = sample_statistics(panda, 1500, chunk=400, **kw)
    # the independent reference: the same rows drawn in one piece, analysed as given
    given = statistics_of(panda, panda.sample(1500, seed=5), failures=2, progress=False)
    assert given.to_dict() | {"seed": 5} == here.to_dict()
    for k in given.values:
        np.testing.assert_array_equal(given.values[k], here.values[k])
    _same_statistics(sample_statistics(panda, 1500, chunk=400, client=client, **kw), here)
    _same_statistics(sample_statistics(panda, 1500, chunk=1024, client=client, **kw), here)


def test_configuration_map_same_on_workers(cluster, panda: ftpin.Arm) -> None:
    from ftpin.analysis import configuration_map

    _, client = cluster
    args = (panda, "min_dynamic_free:1", ["panda_joint2", "panda_joint4"])
    kw = dict(grid=(19, 13), chunk=50, progress=False)
    here = configuration_map(*args, **kw)
    there = configuration_map(*args, client=client, **kw)
    np.testing.assert_array_equal(there.values, here.values)
    # the independent reference: the index at each grid point, one configuration at a time
    i, j = 7, 11
    q = panda.q_ref.copy()
    q[1], q[3] = here.x[j], here.y[i]
    report = ftpin.analyze(panda, q, failures=1)
    ref = min(f.dynamic_free for f in report.failures if len(f.free) == 1 and not f.locked)
    np.testing.assert_allclose(here.values[i, j], ref, rtol=1e-9, atol=1e-14)


def test_in_process_sweeps_import_no_dask() -> None:
    import subprocess

    code = (
        "import sys, ftpin\n"
        "from ftpin.analysis import sample_statistics, configuration_map\n"
        "arm = ftpin.Arm.from_example('planar3r')\n"
        "sample_statistics(arm, 50, task='vx,vy', failures=1, progress=False)\n"
        "configuration_map(arm, 'manipulability', [0, 1], grid=5, task='vx,vy', progress=False)\n"
        "from ftpin.cli.main import build_parser\n"
        "build_parser()\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed'))\n"
        "print(bad)\n"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


# --------------------------------------------------------------------------- the CLI
def _cli(capsys, *argv: str) -> tuple[int, str, str]:
    from ftpin.cli.main import main

    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(
    "extra, message",
    [
        (("--workers", "0"), "workers must be at least 1"),
        (("--workers", str(max_workers() + 1)), "MAX_WORKERS_PER_CORE"),
        (("--workers", "2", "--scheduler", "tcp://127.0.0.1:1"), "not both"),
        (("--scheduler", "nowhere"), "tcp://HOST:PORT"),
        (("--scheduler", "CLOSED"), "cannot reach the Dask scheduler"),
    ],
)
def test_cli_bad_execution_options_exit_2(capsys, extra: tuple[str, ...], message: str) -> None:
    pytest.importorskip("distributed")
    extra = tuple(f"tcp://127.0.0.1:{_closed_port()}" if a == "CLOSED" else a for a in extra)
    t0 = time.monotonic()
    code, out, err = _cli(capsys, "analyze", "planar3r", "--samples", "50", *extra)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("ftpin: error:") and message in err, err
    assert time.monotonic() - t0 < CONNECT_TIMEOUT + 2


def test_cli_execution_options_need_samples(capsys) -> None:
    code, _, err = _cli(capsys, "analyze", "planar3r", "--workers", "2")
    assert code == 2 and "need --samples" in err


def test_cli_samples_on_workers_and_scheduler_match_in_process(cluster, capsys) -> None:
    lc, _ = cluster
    base = ("analyze", "panda", "--samples", "3000", "--seed", "8", "--json", "--no-progress")
    code, here, _ = _cli(capsys, *base)
    assert code == 0
    environ = dict(os.environ)
    code, local, err = _cli(capsys, *base, "--workers", "2")
    assert code == 0, err
    assert json.loads(local) == json.loads(here)
    assert dict(os.environ) == environ  # the nanny's pre-spawn variables were undone
    code, remote, err = _cli(capsys, *base, "--scheduler", lc.scheduler_address)
    assert code == 0, err
    assert json.loads(remote) == json.loads(here)


def test_optimize_starts_same_on_workers(cluster) -> None:
    from ftpin.design import optimize_null_space

    _, client = cluster
    here = optimize_null_space(3, 5, 1, seed=2, restarts=3)
    there = optimize_null_space(3, 5, 1, seed=2, restarts=3, client=client)
    # The same starts, run by iterative optimisers whose BLAS calls may round the last bit
    # differently in another process (seen once in a full-suite run: 0.6324555320336758 vs
    # ...755), so the values agree to rounding, not bit for bit as the sweeps do.
    np.testing.assert_allclose(there.start_values, here.start_values, rtol=0, atol=1e-12)
    assert there.value == pytest.approx(here.value, abs=1e-12)
    # the independent reference: the closed-form bound sqrt(C(r,f)/C(n,f)) (4.37) is attained
    assert here.value == pytest.approx(np.sqrt(2 / 5), abs=1e-6)
    # every start attains it, so they tie up to rounding: the winner is the first start
    # within START_TIE_RTOL of the best, the same start here and on 2 workers
    assert max(here.start_values) - min(here.start_values) < 1e-9
    assert here.best_start == there.best_start == 0
    np.testing.assert_allclose(there.null_space, here.null_space, atol=1e-9)


def test_optimize_winner_same_on_2_workers_when_starts_tie_to_rounding(cluster) -> None:
    from ftpin.design.worst_case import START_TIE_RTOL, best_start, optimize_null_space

    lc, client = cluster
    lc.scale(2)
    client.wait_for_workers(2, timeout=60)
    # (3, 7, 2): no equally fault-tolerant design; the four starts reach the same optimum,
    # 0.52095640527862..., differing in the last digits (a plain argmax picks whichever start
    # rounded highest in its process)
    here = optimize_null_space(3, 7, 2, seed=4, restarts=4, polish_iter=60)
    there = optimize_null_space(3, 7, 2, seed=4, restarts=4, polish_iter=60, client=client)
    assert there.best_start == here.best_start
    assert here.best_start == best_start(here.start_values)
    top = max(here.start_values)
    assert here.value == pytest.approx(top, rel=1e-9)
    assert max(there.start_values) - min(there.start_values) < START_TIE_RTOL * top
    # the rule itself, on constructed values (rounding-size differences do not win)
    assert best_start([0.5, 0.7, 0.7 + 1e-16, 0.7 - 1e-13]) == 1
    assert best_start([0.5, 0.7 * (1 - START_TIE_RTOL / 2), 0.7]) == 1
    assert best_start([0.5, 0.7 * (1 - 10 * START_TIE_RTOL), 0.7]) == 2
    assert best_start([0.0, 0.0]) == 0 and best_start([0.1, 0.2]) == 1


def test_task_limit_applies_on_dask_only(cluster) -> None:
    from ftpin.limits import MAX_TASKS

    _, client = cluster
    many = range(MAX_TASKS + 1)
    with pytest.raises(LimitError, match="MAX_TASKS"):
        resolve_execution(client=client).map(_raises, many)  # refused before submitting
    assert resolve_execution().map(_identity, many) == list(many)  # in-process: no limit
    with pytest.raises(LimitError, match="MAX_TASKS"):
        spawn_seeds(0, MAX_TASKS + 1)


def test_workspace_same_on_workers(cluster) -> None:
    """The sampled FTW (every chunk its own SeedSequence child, marks OR-reduced in chunk
    order) is the same on a worker as here, and near the exact planar-3R closed form."""
    _, client = cluster
    arm = ftpin.Arm.from_example("planar3r")
    limits = {"joint1": (-1.5, 1.5), "joint2": (0.35, 1.75), "joint3": (0.35, 1.75)}
    kw = dict(task="vx,vy", resolution=0.2, progress=False)
    here = ftpin.workspace.failure_tolerant_workspace(arm, limits, method="sampled", **kw)
    there = ftpin.workspace.failure_tolerant_workspace(
        arm, limits, method="sampled", client=client, **kw
    )
    np.testing.assert_array_equal(there.w, here.w)
    np.testing.assert_array_equal(there.ftw, here.ftw)
    exact = ftpin.workspace.failure_tolerant_workspace(arm, limits, method="exact", **kw)
    a, b = here.to_dict(), exact.to_dict()
    assert a["method"] == "sampled" and b["method"] == "exact"
    assert abs(a["ftw"] - b["ftw"]) <= 0.1 * b["ftw"] and b["ftw"] > 0


# --------------------------------------------------------------------------- jobs in rounds
class _Rounds:
    """Rounds of ``(i, pause)`` tasks, drawn lazily (``drawn`` counts the rounds taken), and
    the reduction that records the results and stops after round ``stop``."""

    def __init__(self, sizes: list[int], pause: float, stop: int | None = None) -> None:
        self.sizes, self.pause, self.stop = sizes, pause, stop
        self.drawn = 0
        self.got: list[int] = []
        self.settled = 0

    def rounds(self):  # type: ignore[no-untyped-def]
        start = 0
        for n in self.sizes:
            self.drawn += 1
            yield [(start + i, self.pause) for i in range(n)]
            start += n

    def after_round(self) -> bool:
        self.settled += 1
        return self.settled == self.stop

    def job(self, func=None) -> Job:  # type: ignore[no-untyped-def]
        return Job(func or _sleepy, self.rounds(), None, self.got.append, self.after_round)


def test_job_in_process_draws_a_round_after_the_last_one_settled() -> None:
    r = _Rounds([3, 2, 4, 5], 0.0, stop=2)
    seen: list[Progress] = []
    assert resolve_execution().run(r.job(), progress=ProgressMeter(seen.append)) == [None]
    assert r.got == [0, 1, 2, 3, 4]  # the rounds settled, in task order, nothing after
    assert r.drawn == 2 and r.settled == 2  # the third round was never drawn
    # the progress: 3 known at once, 2 more when the second round was drawn
    assert [p.total for p in seen] == [3, 3, 3, 3, 5, 5, 5]
    assert [p.done for p in seen] == [0, 1, 2, 3, 3, 4, 5]
    fractions = [p.fraction for p in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0  # 3/3 = 1 stays 1


def test_jobs_on_dask_draw_rounds_as_the_window_allows_and_stop_cancels(cluster) -> None:
    lc, client = cluster
    lc.scale(2)
    client.wait_for_workers(2, timeout=60)
    ex = resolve_execution(client=client)
    before = client.run_on_scheduler(_scheduler_tasks)
    a, b = _Rounds([4, 4, 4, 4, 4], 0.05, stop=2), _Rounds([3, 6], 0.0)
    assert ex.run(a.job(), b.job()) == [None, None]
    assert a.got == list(range(8)) and a.settled == 2  # its later rounds never reduced
    assert a.drawn <= 4  # drawn ahead by at most the window (5 tasks), then cancelled
    assert b.got == list(range(9)) and b.drawn == 2
    deadline = time.monotonic() + 5
    while client.run_on_scheduler(_scheduler_tasks) > before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert client.run_on_scheduler(_scheduler_tasks) <= before  # nothing left queued


def test_task_limit_of_a_lazy_job_before_its_round_is_submitted(cluster, monkeypatch) -> None:
    import ftpin.execution.repeatability as repeatability

    _, client = cluster
    monkeypatch.setattr(repeatability, "MAX_TASKS", 4)
    r = _Rounds([3, 3], 0.0)
    with pytest.raises(LimitError, match="MAX_TASKS"):
        resolve_execution(client=client).run(r.job())
    assert r.got == list(range(len(r.got))) and len(r.got) <= 3


def test_map_scatters_once_and_keeps_order(cluster, panda: ftpin.Arm, monkeypatch) -> None:
    lc, client = cluster
    lc.scale(2)
    client.wait_for_workers(2, timeout=60)
    ex = resolve_execution(client=client)
    assert ex.default_window() == 5
    calls: list[int] = []
    scatter = client.scatter

    def counted(*a, **k):  # type: ignore[no-untyped-def]
        calls.append(1)
        return scatter(*a, **k)

    monkeypatch.setattr(client, "scatter", counted)
    tasks = [(300, s, 0.0) for s in spawn_seeds(77, 14)]
    reference = resolve_execution().map(_jacobian_chunk, tasks, shared=_Counted(panda, "r"))
    got: list = []
    ex.run(Job(_jacobian_chunk, [tasks[:6], tasks[6:]], _Counted(panda, "job"), got.append))
    assert len(calls) == 1  # one scatter for 14 tasks in two rounds, not one per task
    assert [r[:2] for r in got] == [r[:2] for r in reference]  # bit for bit, task order
    # each worker unpickled the shared object once, not once per task (shipped with every
    # task, the count of a worker would reach its number of tasks: 7 of the 14 or more)
    assert {r[3] for r in got} == {1}
    # completion out of order (the first tasks sleep longest): still in task order
    pauses = [0.6, 0.0, 0.2, 0.0, 0.1, 0.0, 0.0, 0.0]
    out = ex.map(_timed, list(enumerate(pauses)))
    assert [r[0] for r in out] == list(range(len(pauses)))
    assert sum(r[2] < out[0][2] for r in out[1:]) >= 2  # later tasks did finish first


def test_a_local_cluster_keeps_one_copy_of_the_shared_object_per_worker(panda) -> None:
    """Between two rounds no task waits for the shared object; Dask's active memory manager
    (its ReduceReplicas policy, every 2 s) would then drop all copies but one, and the
    second round's tasks would fetch and unpickle it again on the other worker."""
    shared = _Counted(panda, "idle")

    def rounds():  # type: ignore[no-untyped-def]
        yield [(200, s, 0.05) for s in spawn_seeds(5, 6)]
        time.sleep(2.5)  # the workers idle: a full interval of the memory manager
        yield [(200, s, 0.1) for s in spawn_seeds(6, 8)]

    with resolve_execution(workers=2) as ex:
        got = ex.run(Job(_jacobian_chunk, rounds(), shared))[0]
    assert got is not None and len({r[2] for r in got[6:]}) == 2  # both workers, round 2
    assert {r[3] for r in got} == {1}


def test_a_job_holds_at_most_window_results(cluster) -> None:
    """Task 0 is slow and the rest instant: with a window of 5 (2 workers), tasks 1 to 4
    finish and wait in the reorder buffer, so no task from 5 on may start before task 0
    has ended."""
    lc, client = cluster
    lc.scale(2)
    client.wait_for_workers(2, timeout=60)
    ex = resolve_execution(client=client)
    tasks = [(0, 1.0)] + [(i, 0.0) for i in range(1, 12)]
    out: list = []
    ex.run(Job(_timed, [tasks[:6], tasks[6:]], None, out.append))  # 2 rounds: a lazy job
    assert [r[0] for r in out] == list(range(12))
    end0 = out[0][2]
    assert all(r[1] >= end0 - 0.01 for r in out[5:]), [(r[0], r[1] - end0) for r in out]


def test_an_error_cancels_what_is_outstanding(cluster) -> None:
    _, client = cluster
    ex = resolve_execution(client=client)
    before = client.run_on_scheduler(_scheduler_tasks)
    with pytest.raises(FtpinError, match="chunk 3 is bad"):
        ex.map(_raises, range(20))
    with pytest.raises(ZeroDivisionError):  # the reduction's own error, same type
        ex.run(Job(_sleepy, [[(i, 0.3) for i in range(20)]], None, lambda r: 1 / 0))
    deadline = time.monotonic() + 5
    while client.run_on_scheduler(_scheduler_tasks) > before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert client.run_on_scheduler(_scheduler_tasks) <= before  # nothing left queued


def test_a_job_survives_a_lost_worker_and_says_so(cluster, panda: ftpin.Arm) -> None:
    _, client = cluster

    def run(ex, tasks, shared):  # type: ignore[no-untyped-def]
        got: list = []
        ex.run(Job(_jacobian_chunk, [tasks[:5], tasks[5:]], shared, got.append))
        return got

    _kill_a_worker_mid_run(cluster, panda, 12, run)
    client.wait_for_workers(2, timeout=60)


# --------------------------------------------------------------------------- sketched statistics
def test_sketched_statistics_same_on_1_and_2_workers(cluster, panda: ftpin.Arm) -> None:
    from ftpin.analysis import sample_statistics

    lc, client = cluster
    kw = dict(seed=21, failures=2, progress=False, chunk=500, exact_quantiles=False)
    here = sample_statistics(panda, 4000, **kw)
    assert here.relative_error == 1e-3
    lc.scale(1)
    deadline = time.monotonic() + 30
    while len(client.nthreads()) != 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    one = sample_statistics(panda, 4000, client=client, **kw)
    lc.scale(2)
    client.wait_for_workers(2, timeout=60)
    two = sample_statistics(panda, 4000, client=client, **kw)
    for other in (one, two):
        assert other.to_dict() == here.to_dict()  # bit for bit: quantiles, means, std
        assert other.sketches == here.sketches  # every bucket


def test_cli_samples_forced_to_sketches(cluster, capsys, monkeypatch) -> None:
    from ftpin import limits

    lc, _ = cluster
    base = ("analyze", "panda", "--samples", "3000", "--seed", "8", "--json", "--no-progress")
    code, exact, _ = _cli(capsys, *base)
    assert code == 0 and json.loads(exact)["quantiles"] == "exact"
    values = ftpin.sample_statistics(ftpin.Arm.from_example("panda"), 3000, seed=8).values
    # 3000 configurations x 10 summary values x 8 B = 0.24 MB: over a bound of 0.1 MB
    monkeypatch.setattr(limits, "MAX_STATISTICS_MB", 0.1)
    code, here, err = _cli(capsys, *base)
    assert code == 0, err
    code, remote, err = _cli(capsys, *base, "--scheduler", lc.scheduler_address)
    assert code == 0, err
    d = json.loads(here)
    assert d["quantiles"] == {"sketch": {"relative_error": 0.001}}
    assert json.loads(remote) == d
    e = json.loads(exact)
    for name, st in d["indices"].items():
        ref = e["indices"][name]
        assert (st["count"], st["min"], st["max"]) == (ref["count"], ref["min"], ref["max"])
        v = values[name][np.isfinite(values[name])]
        for p, x in st["quantiles"].items():  # within 0.1 % of the value of rank floor(q(N-1))
            lower = float(np.quantile(v, float(p), method="lower"))
            assert abs(x - lower) <= 1e-3 * abs(lower) * (1 + 1e-12), (name, p, x, lower)
    code, text, _ = _cli(capsys, *base[:-2], "--no-progress")
    assert code == 0 and "quantiles from a sketch" in text


def test_workspace_ships_its_problem_once_per_run(cluster, monkeypatch) -> None:
    """The sampled workspace runs its chunks as jobs: W, then every post-failure pass at
    once on the same workers, each pass all its rounds; one scatter of the sampling problem
    per run (not one per round or per group of chunks), and the same marks as in-process."""
    lc, client = cluster
    lc.scale(2)
    client.wait_for_workers(2, timeout=60)
    arm = ftpin.Arm.from_example("planar3r")
    limits = {"joint1": (-1.5, 1.5), "joint2": (0.35, 1.75), "joint3": (0.35, 1.75)}
    kw = dict(task="vx,vy", resolution=0.1, hits=100.0, progress=False, method="sampled")
    here = ftpin.workspace.failure_tolerant_workspace(arm, limits, **kw)
    scatters: list[int] = []
    groups: list[list[int]] = []  # per run: tasks drawn per job
    scatter, run = client.scatter, Execution.run

    def counted_scatter(*a, **k):  # type: ignore[no-untyped-def]
        scatters.append(1)
        return scatter(*a, **k)

    def counted_run(self, *jobs, **k):  # type: ignore[no-untyped-def]
        groups.append([0] * len(jobs))
        me = len(groups) - 1

        def tap(j, rounds):  # type: ignore[no-untyped-def]
            for r in rounds:
                groups[me][j] += len(r)
                yield r

        jobs = [dataclasses.replace(job, rounds=tap(j, job.rounds)) for j, job in enumerate(jobs)]
        return run(self, *jobs, **k)

    monkeypatch.setattr(client, "scatter", counted_scatter)
    monkeypatch.setattr(Execution, "run", counted_run)
    there = ftpin.workspace.failure_tolerant_workspace(arm, limits, client=client, **kw)
    np.testing.assert_array_equal(there.ftw, here.ftw)
    assert len(groups) == 2 and len(scatters) == 2  # W; then the passes together
    assert len(groups[1]) >= 2  # at least two passes shared the workers
    assert max(max(g) for g in groups) > 2 * 2 + 1  # more groups than a window: streamed


def test_lazy_execution_checks_now_and_starts_on_first_use(monkeypatch) -> None:
    distributed = pytest.importorskip("distributed")
    with pytest.raises(ExecutionError, match="workers must be at least 1"):
        resolve_execution(workers=0, lazy=True)  # bad options: still at once
    with pytest.raises(ExecutionError, match="tcp://HOST:PORT"):
        resolve_execution(scheduler="nowhere", lazy=True)
    started: list[int] = []

    def no_cluster(*a, **k):  # type: ignore[no-untyped-def]
        started.append(1)
        raise OSError("no cluster in this test")

    monkeypatch.setattr(distributed, "LocalCluster", no_cluster)
    ex = resolve_execution(workers=2, lazy=True)
    assert not ex.started and started == [] and "not started" in repr(ex)
    ex.close()  # nothing to close
    ex = resolve_execution(workers=2, lazy=True)
    with pytest.raises(ExecutionError, match="could not start a local Dask cluster"):
        ex.map(_identity, range(3))  # the first use starts it
    assert started == [1] and not ex.started  # not silently in-process afterwards
    with pytest.raises(ExecutionError, match="could not start"):
        ex.map(_identity, range(3))
    # an unreachable scheduler, lazily: reported at the first use, not before
    lazy = resolve_execution(scheduler=f"tcp://127.0.0.1:{_closed_port()}", lazy=True)
    with pytest.raises(ExecutionError, match="cannot reach the Dask scheduler"):
        _ = lazy.n_workers


def test_exact_workspace_with_workers_starts_no_cluster(monkeypatch) -> None:
    """The exact planar method never uses the workers: workers=2 starts no cluster (a
    LocalCluster that cannot start proves it), while the sampled method does start one."""
    distributed = pytest.importorskip("distributed")
    started: list[int] = []

    def no_cluster(*a, **k):  # type: ignore[no-untyped-def]
        started.append(1)
        raise OSError("no cluster in this test")

    monkeypatch.setattr(distributed, "LocalCluster", no_cluster)
    arm = ftpin.Arm.from_example("planar3r")
    kw = dict(task="vx,vy", resolution=0.2, progress=False)
    here = ftpin.workspace.failure_tolerant_workspace(arm, method="exact", **kw)
    t0 = time.monotonic()
    there = ftpin.workspace.failure_tolerant_workspace(arm, method="exact", workers=2, **kw)
    assert started == [] and time.monotonic() - t0 < 5
    np.testing.assert_array_equal(there.ftw, here.ftw)
    with pytest.raises(ExecutionError, match="workers must be at least 1"):  # still checked
        ftpin.workspace.failure_tolerant_workspace(arm, method="exact", workers=0, **kw)
    with pytest.raises(ExecutionError, match="could not start a local Dask cluster"):
        ftpin.workspace.failure_tolerant_workspace(arm, method="sampled", workers=2, **kw)
    assert started == [1]


def test_sample_statistics_group_chunks_into_tasks_on_dask(cluster, monkeypatch) -> None:
    """On Dask, consecutive chunks form one task (fewer tasks for the scheduler); each chunk
    is still reduced on its own, so the numbers (exact and sketched) are in-process's."""
    from ftpin.analysis import sample_statistics

    lc, client = cluster
    lc.scale(1)
    deadline = time.monotonic() + 30
    while len(client.nthreads()) != 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    r3 = ftpin.Arm.from_example("planar3r")
    tasks: list[int] = []
    run = Execution.run

    def counted(self, job, **k):  # type: ignore[no-untyped-def]
        tasks.append(len(job.rounds[0]))
        return run(self, job, **k)

    monkeypatch.setattr(Execution, "run", counted)
    kw = dict(seed=2, task="vx,vy", failures=1, chunk=64, progress=False)
    for exact in (True, False):
        here = sample_statistics(r3, 64 * 64 + 5, exact_quantiles=exact, **kw)
        there = sample_statistics(r3, 64 * 64 + 5, exact_quantiles=exact, client=client, **kw)
        assert there.to_dict() == here.to_dict()
        assert there.sketches == here.sketches and there.values.keys() == here.values.keys()
        for k in here.values:
            np.testing.assert_array_equal(there.values[k], here.values[k])
    # 65 chunks: one task each here; on 1 worker ceil(65 / 4) = 17 chunks per task, 4 tasks
    assert tasks == [65, 4, 65, 4]
