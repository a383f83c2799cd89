"""Benchmark of failure-tolerant motion (issue 24).

(a) ``ftpin.motion.check_trajectory`` on the Panda, position task, a 500-sample trajectory,
    every single locked joint at 100 instants: in this process, and on a LocalCluster of 2
    worker processes (started once and warmed up by one run outside the timing, as a user's
    cluster that ran a check before: the workers have imported the motion modules; each run
    ships its own arm, so the unpickling is timed); the results must be identical. Each
    round times both, interleaved: the wall time, the CPU time of this process and of each
    worker (``time.process_time`` there, before and after), and from Dask's task stream the
    compute time of each chunk, each worker's idle time, the wait before the first chunk
    and after the last, and how often a worker fetched the shared object again. Speed-ups
    per round: the wall ratio, and the CPU ratio (in-process CPU) / (this process's CPU +
    the busiest worker's CPU), the wall ratio of a machine where every process has a core
    of its own. The in-process check is one chunk; on 2 workers it is two, each of the
    entries of every other instant.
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
import pickle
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


def _tasks(stream: list[dict[str, Any]], t0: float, t1: float) -> dict[str, Any]:
    """From Dask's task stream of one run (wall clock ``t0`` .. ``t1``): each chunk's compute
    time and worker, the fetches of a dependency (a transfer: the shared object shipped
    again), the wait before the first chunk starts and after the last one ends."""
    spans = [(r["worker"], ss) for r in stream for ss in r["startstops"]]
    compute = [(w, ss["start"], ss["stop"]) for w, ss in spans if ss["action"] == "compute"]
    busy: dict[str, float] = {}
    for w, a, b in compute:
        busy[w] = busy.get(w, 0.0) + b - a
    return {
        "chunks": sorted(b - a for _, a, b in compute),
        "idle": sorted(t1 - t0 - v for v in busy.values()),
        "fetches": sum(ss["action"] == "transfer" for _, ss in spans),
        "start": min(a for _, a, _ in compute) - t0,
        "tail": t1 - max(b for _, _, b in compute),
    }


def bench_check(arm: ftpin.Arm, samples: int, instants: int, repeat: int, dask: bool) -> None:
    t, Q = trajectory(arm, samples)
    blob = pickle.dumps(arm)
    c0 = time.process_time()
    pickle.loads(blob)
    print(
        f"  the arm pickled: {len(blob) / 1e3:.0f} kB, unpickled in "
        f"{1e3 * (time.process_time() - c0):.1f} ms (once per worker and run)"
    )
    rows: list[dict[str, Any]] = []
    ex = resolve_execution(workers=2) if dask else None

    def run(client: Any) -> tuple[Any, float, float]:
        c0, t0 = time.process_time(), time.perf_counter()
        res = check_trajectory(
            arm, Q, t, task="position", instants=instants, client=client, progress=False
        )
        return res, time.perf_counter() - t0, time.process_time() - c0

    try:
        if ex is not None:
            run(ex)  # warm-up: the workers import the chunk's modules and fill their caches
        for _ in range(repeat):
            here, wall, cpu = run(None)
            row: dict[str, Any] = {"wall": wall, "cpu": cpu, "load": os.getloadavg()[0]}
            if ex is not None:
                from distributed import get_task_stream

                w0 = ex.client.run(time.process_time)
                with get_task_stream(client=ex.client) as ts:
                    t0 = time.time()
                    there, row["dask wall"], row["driver cpu"] = run(ex)
                    t1 = time.time()
                w1 = ex.client.run(time.process_time)
                row["worker cpu"] = sorted(w1[k] - w0[k] for k in w0)
                row |= _tasks(ts.data, t0, t1)
                same = all(
                    np.array_equal(getattr(there, k), getattr(here, k), equal_nan=True)
                    for k in ("status", "max_error", "deviation")
                )
                print(f"  identical results on 2 workers: {same}")
            rows.append(row)
    finally:
        if ex is not None:
            ex.close()
    counts = np.bincount(here.status.ravel(), minlength=3)
    print(
        f"check: Panda, position, {samples} samples, 7 single failures x {instants} instants: "
        f"{counts[0]} survivable, {counts[1]} not, {counts[2]} undecided"
    )

    def line(label: str, v: list[float], unit: str = "s") -> None:
        print(
            f"  {label}: median {np.median(v):.2f} {unit} "
            f"(min {min(v):.2f}, max {max(v):.2f}, n={len(v)})"
        )

    line("load average (1 min)", [r["load"] for r in rows], "")
    line("in-process wall", [r["wall"] for r in rows])
    line("in-process CPU", [r["cpu"] for r in rows])
    line("in-process CPU share (CPU / wall)", [r["cpu"] / r["wall"] for r in rows], "")
    if ex is None:
        return
    line("2 workers wall", [r["dask wall"] for r in rows])
    line("2 workers CPU, this process (driver and scheduler)", [r["driver cpu"] for r in rows])
    for k, name in enumerate(("the less busy worker", "the busiest worker")):
        line(f"2 workers CPU, {name}", [r["worker cpu"][k] for r in rows])
        line(f"2 workers compute of a chunk, {name}", [r["chunks"][k] for r in rows])
        line(f"2 workers idle (wall - compute), {name}", [r["idle"][-1 - k] for r in rows])
    line(
        "2 workers CPU share ((driver + workers) / (2 wall))",
        [(r["driver cpu"] + sum(r["worker cpu"])) / (2 * r["dask wall"]) for r in rows],
        "",
    )
    line("wait before the first chunk starts (scatter, scheduling)", [r["start"] for r in rows])
    line("wait after the last chunk ends (results back)", [r["tail"] for r in rows])
    print(f"  shared object fetched again by a worker: {sum(r['fetches'] for r in rows)} times")
    line("speed-up on 2 workers, wall", [r["wall"] / r["dask wall"] for r in rows], "x")
    line(
        "speed-up on 2 workers, CPU (a core each: in-process CPU / (driver + busiest worker))",
        [r["cpu"] / (r["driver cpu"] + r["worker cpu"][-1]) for r in rows],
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
    ap.add_argument("--repeat", type=int, default=7)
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
