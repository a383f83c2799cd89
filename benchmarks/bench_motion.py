"""Benchmark of failure-tolerant motion (issue 24).

(a) ``ftpin.motion.check_trajectory`` on the Panda, position task, a 500-sample trajectory,
    every single locked joint at 100 instants: in this process, and on a LocalCluster of 2
    worker processes (started once and warmed up by one run, outside the timing); the results
    must be identical. Each round times both, interleaved: the wall time, and the CPU time of
    this process and of each worker (``time.process_time`` on the workers, before and after).
    Two speed-ups per round: the wall ratio, and the CPU ratio (in-process CPU) / (this
    process's CPU + the busiest worker's CPU), the wall ratio of a machine where every process
    has a core of its own; and that ratio again without the CPU the processes spend idle
    (measured once, per second of wall time) over the Dask run's wall time, which the load
    stretches several times.
(b) ``ftpin.pink.FaultToleranceTask.evaluate`` (the measure and its gradient, f = 1) on the
    full Panda model: the median, 10th and 90th percentiles of 2000 calls, per measure.

The machine is shared: the load average before and after is printed, and the CPU share this
session gets with one busy process and with two (Linux's autogroup scheduler shares the CPU
between sessions first, so two processes of one session may get no more CPU than one: then
no wall speed-up is possible, whatever the work split).

Run:  python3 benchmarks/bench_motion.py            (a few minutes)
      python3 benchmarks/bench_motion.py --quick    (100 samples, 20 instants, no Dask)
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

import ftpin
from ftpin.execution import resolve_execution
from ftpin.motion import check_trajectory


def trajectory(arm: ftpin.Arm, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """A smooth motion about the reference posture, within the joint limits [rad], over 5 s."""
    s = np.linspace(0.0, 1.0, samples)[:, None]
    amp = np.array([0.6, 0.3, 0.5, 0.4, 0.6, 0.4, 0.8])
    Q = arm.q_ref + amp * np.sin(np.pi * s * np.array([1.0, 2.0, 1.5, 1.0, 2.5, 1.0, 2.0]))
    return np.linspace(0.0, 5.0, samples), np.clip(Q, arm.lower + 0.01, arm.upper - 0.01)


def _spin(seconds: float, out: Any) -> None:
    t0 = time.perf_counter()
    c0 = time.process_time()
    while time.perf_counter() - t0 < seconds:
        pass
    out.put(time.process_time() - c0)


def cpu_share(seconds: float = 2.0) -> None:
    """The CPU one and two busy processes of this session get in ``seconds`` of wall time."""
    ctx = multiprocessing.get_context("spawn")
    for n in (1, 2):
        q = ctx.Queue()
        procs = [ctx.Process(target=_spin, args=(seconds, q)) for _ in range(n)]
        for p in procs:
            p.start()
        for p in procs:
            p.join()
        got = [q.get() for _ in procs]
        print(
            f"  {n} busy process(es) for {seconds:g} s: {sum(got):.2f} s of CPU in all "
            f"({', '.join(f'{g:.2f}' for g in got)} each)"
        )


def _idle_rates(ex: Any, seconds: float = 5.0) -> tuple[float, float]:
    """CPU per second of wall time of this process and of the busiest worker, idle."""
    w0, c0, t0 = ex.client.run(time.process_time), time.process_time(), time.perf_counter()
    time.sleep(seconds)
    w1, c1, t1 = ex.client.run(time.process_time), time.process_time(), time.perf_counter()
    return (c1 - c0) / (t1 - t0), max(w1[k] - w0[k] for k in w0) / (t1 - t0)


def bench_check(arm: ftpin.Arm, samples: int, instants: int, repeat: int, dask: bool) -> None:
    t, Q = trajectory(arm, samples)
    rows: list[dict[str, float]] = []
    ref = None
    ex = resolve_execution(workers=2) if dask else None

    def run(client: Any) -> tuple[Any, float, float]:
        c0, t0 = time.process_time(), time.perf_counter()
        res = check_trajectory(
            arm, Q, t, task="position", instants=instants, client=client, progress=False
        )
        return res, time.perf_counter() - t0, time.process_time() - c0

    try:
        if ex is not None:
            run(ex)  # warm-up: the workers' first chunk unpickles the arm and fills caches
            idle = _idle_rates(ex)
            print(
                f"  idle CPU per second of wall time: this process {1e3 * idle[0]:.1f} ms, "
                f"a worker {1e3 * idle[1]:.1f} ms (heartbeats, monitors)"
            )
        for _ in range(repeat):
            here, wall, cpu = run(None)
            row = {"wall": wall, "cpu": cpu}
            ref = here if ref is None else ref
            if ex is not None:
                w0 = ex.client.run(time.process_time)
                there, row["dask wall"], row["driver cpu"] = run(ex)
                w1 = ex.client.run(time.process_time)
                row["worker cpu"] = max(w1[k] - w0[k] for k in w0)
                row["workers cpu"] = sum(w1[k] - w0[k] for k in w0)
                row["busy"] = (
                    row["driver cpu"] + row["worker cpu"] - (idle[0] + idle[1]) * row["dask wall"]
                )
                same = (
                    np.array_equal(there.status, here.status)
                    and np.array_equal(there.max_error, here.max_error, equal_nan=True)
                    and np.array_equal(there.deviation, here.deviation, equal_nan=True)
                )
                print(f"  identical results on 2 workers: {same}")
            rows.append(row)
    finally:
        if ex is not None:
            ex.close()
    assert ref is not None
    counts = np.bincount(ref.status.ravel(), minlength=3)
    print(
        f"check: Panda, position, {samples} samples, 7 single failures x {instants} instants: "
        f"{counts[0]} survivable, {counts[1]} not, {counts[2]} undecided"
    )

    def line(label: str, v: list[float], unit: str = "s") -> None:
        print(
            f"  {label}: median {np.median(v):.2f} {unit} "
            f"(min {min(v):.2f}, max {max(v):.2f}, n={len(v)})"
        )

    line("in-process wall", [r["wall"] for r in rows])
    line("in-process CPU", [r["cpu"] for r in rows])
    if ex is not None:
        line("2 workers wall", [r["dask wall"] for r in rows])
        line("2 workers CPU, this process", [r["driver cpu"] for r in rows])
        line("2 workers CPU, the busiest worker", [r["worker cpu"] for r in rows])
        line("2 workers CPU, both workers", [r["workers cpu"] for r in rows])
        line("speed-up on 2 workers, wall", [r["wall"] / r["dask wall"] for r in rows], "x")
        line(
            "speed-up on 2 workers, CPU (a core each)",
            [r["cpu"] / (r["driver cpu"] + r["worker cpu"]) for r in rows],
            "x",
        )
        line(
            "the same without the idle CPU that the stretched wall time adds",
            [r["cpu"] / r["busy"] for r in rows],
            "x",
        )


def bench_pink(calls: int) -> None:
    import pink
    import pinocchio as pin

    from ftpin.pink import FaultToleranceTask
    from ftpin.robots import example_robot

    model = pin.buildModelFromUrdf(str(example_robot("panda").urdf_path))
    q = pin.neutral(model)
    q[:7] = [0.3, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5]
    conf = pink.Configuration(model, model.createData(), q)
    for measure in ("relative", "sigma"):
        task = FaultToleranceTask("panda_hand_tcp", failures=1, measure=measure)
        task.evaluate(conf)
        dt = np.empty(calls)
        for k in range(calls):
            t0 = time.perf_counter()
            task.evaluate(conf)
            dt[k] = time.perf_counter() - t0
        p10, p50, p90 = np.percentile(dt * 1e6, [10, 50, 90])
        print(f"pink task ({measure}, f = 1): median {p50:.0f} us (p10 {p10:.0f}, p90 {p90:.0f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    group = Path("/proc/self/autogroup")
    print(f"CPU share of this session ({group.read_text().strip() if group.exists() else '-'}):")
    cpu_share()
    arm = ftpin.Arm.from_example("panda")
    if a.quick:
        bench_check(arm, 100, 20, 1, dask=False)
    else:
        bench_check(arm, 500, 100, a.repeat, dask=True)
    bench_pink(200 if a.quick else 2000)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
