"""Benchmark of failure-tolerant motion (issue 24).

(a) ``ftpin.motion.check_trajectory`` on the Panda, position task, a 500-sample trajectory,
    every single locked joint at 100 instants: in this process, and on a LocalCluster of 2
    worker processes (started once, outside the timing); the results must be identical; the
    speed-up is (in-process) / (2 workers), both medians of ``--repeat`` interleaved rounds.
(b) ``ftpin.pink.FaultToleranceTask.evaluate`` (the measure and its gradient, f = 1) on the
    full Panda model: the median, 10th and 90th percentiles of 2000 calls, per measure.

The load average before and after is printed: the machine is shared, so a ratio measured
under load is a ratio of two equally loaded runs, not of idle ones.

Run:  python3 benchmarks/bench_motion.py            (a few minutes)
      python3 benchmarks/bench_motion.py --quick    (100 samples, 20 instants, no Dask)
"""

from __future__ import annotations

import argparse
import os
import time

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


def bench_check(arm: ftpin.Arm, samples: int, instants: int, repeat: int, dask: bool) -> None:
    t, Q = trajectory(arm, samples)
    times: dict[str, list[float]] = {"in-process": [], "2 workers": []}
    ref = None
    ex = resolve_execution(workers=2) if dask else None
    try:
        for _ in range(repeat):
            t0 = time.perf_counter()
            here = check_trajectory(arm, Q, t, task="position", instants=instants, progress=False)
            times["in-process"].append(time.perf_counter() - t0)
            ref = here if ref is None else ref
            if ex is not None:
                t0 = time.perf_counter()
                there = check_trajectory(
                    arm, Q, t, task="position", instants=instants, client=ex, progress=False
                )
                times["2 workers"].append(time.perf_counter() - t0)
                same = np.array_equal(there.status, here.status) and np.array_equal(
                    there.max_error, here.max_error, equal_nan=True
                )
                print(f"  identical results on 2 workers: {same}")
    finally:
        if ex is not None:
            ex.close()
    assert ref is not None
    counts = np.bincount(ref.status.ravel(), minlength=3)
    print(
        f"check: Panda, position, {samples} samples, 7 single failures x {instants} instants: "
        f"{counts[0]} survivable, {counts[1]} not, {counts[2]} undecided"
    )
    for k, v in times.items():
        if v:
            print(
                f"  {k}: median {np.median(v):.2f} s "
                f"(min {min(v):.2f}, max {max(v):.2f}, n={len(v)})"
            )
    if times["2 workers"]:
        ratios = np.array(times["in-process"]) / np.array(times["2 workers"])
        print(
            f"  speed-up on 2 workers: median {np.median(ratios):.2f}x "
            f"(rounds: {', '.join(f'{r:.2f}' for r in ratios)})"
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
    arm = ftpin.Arm.from_example("panda")
    if a.quick:
        bench_check(arm, 100, 20, 1, dask=False)
    else:
        bench_check(arm, 500, 100, a.repeat, dask=True)
    bench_pink(200 if a.quick else 2000)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
