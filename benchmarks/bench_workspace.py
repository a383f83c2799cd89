"""Benchmark of the failure-tolerant workspace (issue 12).

For the Panda (7 joints, task ``position``, f = 1, artificial = physical limits, in-process)
at 5 cm and 2.5 cm cells, each in a child process (so its peak RSS is its own):

* wall time of ``ftpin.workspace.failure_tolerant_workspace``, split into forward kinematics
  (the numpy batched chain, ``fk_seconds``), membership and set operations (cell and ring
  look-up, marking, reductions, tolerant sets: ``set_seconds``), and the rest;
* peak memory (RSS of the child);
* the bare Pinocchio forward-kinematics loop (``framesForwardKinematics`` + copying the tool
  position, per sample, from Python) timed on a subset and scaled to the same number of
  forward-kinematics evaluations, and the ratio "everything beyond FK / bare FK loop";

then the 2.5 cm / 5 cm time ratio, and how the cost grows with the resolution (Panda at
10, 5, 2.5 cm) and with n (planar 3R, UR5, Panda).

Targets (issue 12, 2-core machine): Panda f = 1 at 5 cm <= 60 s and <= 2 GB; 2.5 cm <= 8 x
the 5 cm time; beyond FK <= 2 x the bare loop over the same samples.

Run:  python3 benchmarks/bench_workspace.py            (5 cm and 2.5 cm; several minutes)
      python3 benchmarks/bench_workspace.py --quick    (10 cm and 5 cm)
      python3 benchmarks/bench_workspace.py --json     (also the rows as JSON)
      python3 benchmarks/bench_workspace.py --dask 0.05 --repeat 3
          (in-process vs 1 and 2 Dask workers, three times: medians)
      python3 benchmarks/bench_workspace.py --optimum panda 0.1 2
          (optimal_limits with its defaults on 2 Dask workers: wall time, FTW ± error)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

CHILD = r"""
import hashlib, json, resource, sys, time
import ftpin
from ftpin.workspace import failure_tolerant_workspace
arm = ftpin.Arm.from_example(sys.argv[1])
t0 = time.perf_counter()
method = sys.argv[3] if len(sys.argv) > 3 else "auto"
workers = int(sys.argv[4]) if len(sys.argv) > 4 and int(sys.argv[4]) > 0 else None
r = failure_tolerant_workspace(
    arm, resolution=float(sys.argv[2]), method=method, progress=False, workers=workers
)
wall = time.perf_counter() - t0
s = r.samples
rot = 4 if "rotation" in r.symmetry else 1
fk_calls = (s.get("w", 0) + s.get("cells", 0)) // rot + s.get("frame", 0) + s.get("cylinder", 0)
print(json.dumps({
    "robot": sys.argv[1], "resolution": r.grid.resolution, "method": r.method,
    "wall_s": wall, "fk_s": r.fk_seconds, "set_s": r.set_seconds,
    "ftw": r.ftw_measure, "w": r.w_measure, "share": r.share, "band": r.band,
    "samples": s, "fk_calls": fk_calls, "symmetry": list(r.symmetry),
    "tolerant": {",".join(k): r.tolerant_measure(k) for k in r.tolerant},
    "digest": hashlib.sha256(
        r.w.tobytes() + b"".join(r.tolerant[k].tobytes() for k in sorted(r.tolerant))
    ).hexdigest(),
    "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
}))
"""


def child(robot: str, h: float, method: str = "auto", workers: int = 0) -> dict:
    """One run in a fresh interpreter (this worktree first on the path)."""
    env = dict(os.environ)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    out = subprocess.run(
        [sys.executable, "-c", CHILD, robot, str(h), method, str(workers)],
        capture_output=True,
        text=True,
        env=env,
    )
    if out.returncode != 0:
        raise RuntimeError(f"{robot} at {h} m failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def bare_fk_per_sample(robot: str, count: int = 20000) -> float:
    """Seconds per sample of the bare Pinocchio FK loop (tool position into an array)."""
    import pinocchio as pin

    import ftpin

    arm = ftpin.Arm.from_example(robot)
    P = arm.to_pinocchio_batch(arm.sample(count, seed=0))
    model, data, fid = arm.model, arm.model.createData(), arm.tip_id
    out = np.empty((count, 3))
    t0 = time.perf_counter()
    for i in range(count):
        pin.framesForwardKinematics(model, data, P[i])
        out[i] = data.oMf[fid].translation
    return (time.perf_counter() - t0) / count


def load() -> str:
    """The load averages (``uptime``): the machine is shared."""
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def dask_comparison(h: float, as_json: bool, repeat: int = 1) -> int:
    """In-process vs LocalCluster(1) vs LocalCluster(2), interleaved in that order, ``repeat``
    times: the medians, their spread, and the ratios of the medians and of each repetition."""
    print(f"load average at start: {load()} ({os.cpu_count()} cores)", flush=True)
    reps: list[dict[int, dict]] = []
    for k in range(repeat):
        runs = {w: child("panda", h, "auto", w) for w in (0, 1, 2)}
        base = runs[0]
        ref = reps[0][0]["digest"] if reps else base["digest"]  # the first in-process run
        for w, r in runs.items():
            where = "in-process" if w == 0 else f"LocalCluster, {w} worker(s)"
            same = r["digest"] == ref
            print(
                f"[{k + 1}/{repeat}] {where:28s} {r['wall_s']:8.1f} s  FTW {r['ftw']:.4f} m^3  "
                f"W {r['w']:.4f} m^3  same sets: {same}",
                flush=True,
            )
        one, two = runs[1]["wall_s"], runs[2]["wall_s"]
        print(
            f"[{k + 1}/{repeat}] overhead of 1 worker {100 * (one / base['wall_s'] - 1):+.1f} %, "
            f"speed-up of 2 workers over 1 {one / two:.2f}x  (load {load()})",
            flush=True,
        )
        reps.append(runs)
    med = {w: float(np.median([r[w]["wall_s"] for r in reps])) for w in (0, 1, 2)}
    for w in (0, 1, 2):
        xs = [r[w]["wall_s"] for r in reps]
        print(f"median {w} worker(s): {med[w]:.1f} s (range {min(xs):.1f}-{max(xs):.1f})")
    print(f"overhead of 1 worker over in-process (medians): {100 * (med[1] / med[0] - 1):+.1f} %")
    print(f"speed-up of 2 workers over 1 (medians): {med[1] / med[2]:.2f}x")
    print(f"load average at end: {load()}")
    if as_json:
        print(json.dumps([{str(w): r for w, r in runs.items()} for runs in reps], indent=2))
    return 0


OPTIMUM = r"""
import json, sys, time
import ftpin
from ftpin.workspace import optimal_limits
arm = ftpin.Arm.from_example(sys.argv[1])
workers = int(sys.argv[3]) or None
r = optimal_limits(arm, resolution=float(sys.argv[2]), workers=workers, progress=True)
print(json.dumps(r.to_dict()))
"""


def optimum(robot: str, h: float, workers: int) -> int:
    """``optimal_limits`` with its defaults (200 starts, 3 polished) on ``workers`` Dask
    workers: the wall time with the load around it, the optimum's FTW with its error."""
    env = dict(os.environ)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    print(f"load average at start: {load()} ({os.cpu_count()} cores)", flush=True)
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", OPTIMUM, robot, str(h), str(workers)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        raise RuntimeError(f"the optimum of {robot} at {h} m failed")
    r = json.loads(out.stdout.strip().splitlines()[-1])
    print(
        f"{robot} optimum at {h:g} m on {workers} worker(s): {wall:.0f} s wall "
        f"({r['evaluations']} evaluations); FTW {r['ftw']:.4g} ± {r['ftw_error']:.2g} "
        f"({r['ftw_evaluation']}); the search saw {r['ftw_in_search']:.4g}; "
        f"limits {r['artificial_limits']}"
    )
    print(f"load average at end: {load()}")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", action="store_true")
    ap.add_argument(
        "--dask",
        type=float,
        metavar="H",
        help="only compare the Panda at cells of H m in-process, on a LocalCluster of 1 and "
        "of 2 workers (wall time including the cluster's start; same sets?)",
    )
    ap.add_argument(
        "--repeat",
        type=int,
        default=1,
        metavar="K",
        help="with --dask: repeat the three runs K times and report medians (default 1)",
    )
    ap.add_argument(
        "--optimum",
        nargs=3,
        metavar=("ROBOT", "H", "WORKERS"),
        help="only time optimal_limits of ROBOT at cells of H m on WORKERS Dask workers",
    )
    args = ap.parse_args()
    if args.optimum:
        return optimum(args.optimum[0], float(args.optimum[1]), int(args.optimum[2]))
    if args.repeat < 1 or args.repeat > 10:
        ap.error("--repeat takes 1 to 10")
    if args.dask:
        return dask_comparison(args.dask, args.json, args.repeat)
    sizes = (0.10, 0.05) if args.quick else (0.05, 0.025)
    print(f"load average at start: {load()} ({os.cpu_count()} cores)", flush=True)
    bare = bare_fk_per_sample("panda")
    print(f"bare Pinocchio FK loop: {1e6 * bare:.2f} us per sample", flush=True)
    rows = []
    for h in sizes:
        r = child("panda", h)
        r["bare_fk_loop_s"] = bare * r["fk_calls"]
        r["rest_s"] = r["wall_s"] - r["fk_s"] - r["set_s"]
        r["beyond_fk_s"] = r["wall_s"] - r["fk_s"]
        r["beyond_fk_over_bare"] = r["beyond_fk_s"] / r["bare_fk_loop_s"]
        r["load"] = load()
        rows.append(r)
        print(
            f"panda f=1 at {h:g} m: {r['wall_s']:.1f} s = FK {r['fk_s']:.1f} s + sets "
            f"{r['set_s']:.1f} s + rest {r['rest_s']:.1f} s; beyond FK {r['beyond_fk_s']:.1f} s "
            f"= {r['beyond_fk_over_bare']:.2f} x the bare Pinocchio loop's "
            f"{r['bare_fk_loop_s']:.1f} s over the same {r['fk_calls']:.3g} FK samples; "
            f"peak {r['peak_rss_mb']:.0f} MB; W {r['w']:.3f} m^3, FTW {r['ftw']:.3f} m^3 "
            f"(band {r['band']:.3f}); samples {r['samples']}; load {r['load']}",
            flush=True,
        )
    ratio = rows[1]["wall_s"] / rows[0]["wall_s"]
    print(f"time ratio {sizes[1]:g} m / {sizes[0]:g} m: {ratio:.1f} (target <= 8)", flush=True)
    growth = []
    for robot, h in (("planar3r", 0.05), ("ur5", 0.1), ("panda", 0.1)):
        r = rows[0] if (robot, h) == ("panda", sizes[0]) else child(robot, h, "sampled")
        growth.append(r)
        print(
            f"growth: {robot} at {h:g} m: {r['wall_s']:.1f} s (FK {r['fk_s']:.1f} s), "
            f"{r['fk_calls']:.3g} FK samples, peak {r['peak_rss_mb']:.0f} MB",
            flush=True,
        )
    print(f"load average at end: {load()}")
    if args.json:
        print(json.dumps({"runs": rows, "growth": growth, "ratio": ratio}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
