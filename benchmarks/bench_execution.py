"""Benchmark of the execution layer (issue 13): in-process vs a Dask LocalCluster.

In one run, on the Panda (7 joints, spatial task, every locked and free-swinging set of 1 and
2 joints, dynamics on): ``ftpin.analysis.sample_statistics`` over N configurations

(a) in this process;
(b) on a LocalCluster (127.0.0.1) of 1 worker process;
(c) on a LocalCluster of 2 worker processes;

interleaved over ``--repeat`` rounds (best kept), checks that the three give the same
statistics bit for bit, and prints the wall times, the
overhead of (b) over (a), the speed-up of (c) over (b), the workers' CPU time (so that a
machine shared with other jobs shows up as CPU time < wall time), and the numbers the
scaling model of ``docs/scaling.md`` needs: the cost of one chunk, the scheduler's cost per
task (a map of no-op tasks), the start of a cluster, and the serial reduction on the
driver (the quantiles over N values).

Run:  python3 benchmarks/bench_execution.py                  (N = 10^6; a few minutes)
      python3 benchmarks/bench_execution.py --samples 10000000
      python3 benchmarks/bench_execution.py --quick            (N = 50 000, seconds)
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

import ftpin
from ftpin.analysis import sample_statistics
from ftpin.analysis.batch import DEFAULT_CHUNK
from ftpin.analysis.stats import IndexStatistics
from ftpin.execution import resolve_execution


def _noop(shared: object, task: int) -> int:
    """A task that does nothing: its time is the scheduler's and the transport's."""
    return task


def _cpu_seconds() -> float:
    import psutil

    t = psutil.Process().cpu_times()
    return float(t.user + t.system)


def _workers_cpu(ex) -> float:  # type: ignore[no-untyped-def]
    return float(sum(ex.client.run(_cpu_seconds).values()))


def _same(a, b) -> bool:  # type: ignore[no-untyped-def]
    return a.to_dict() == b.to_dict() and all(
        np.array_equal(a.values[k], b.values[k], equal_nan=True) for k in a.values
    )


def project(m: dict, n_samples: int, workers: int) -> dict:
    """Amdahl projection (docs/scaling.md) of one ``sample_statistics`` run on ``workers``.

    T(p) = S + ceil(K / p) (c + o_w), S = T0 + K o_d + R + V / B, with K chunks, c the CPU
    of one chunk, o_w and o_d the worker's and the driver's (client + scheduler) CPU per
    task, R the driver's reduction (scaled from the measured N as N log N), V the bytes of
    the chunk results (8 bytes per configuration and summary index) at B = 1 GB/s, T0 the
    connection to a running cluster (0.5 s). Scheduler-bound beyond p = (c + o_w) / o_d.
    """
    chunk = m["chunk"]
    k = -(-n_samples // chunk)
    c = m["in_process"]["cpu"] / m["chunks"]
    o_w = m["workers"]["1"]["task_cpu_worker"]
    o_d = m["workers"]["1"]["task_cpu_driver"]
    scale = n_samples / m["samples"] * np.log(n_samples) / np.log(m["samples"])
    reduce = m["reduce"] * scale
    volume = n_samples * m["indices"] * 8 / 1e9  # [s] at 1 GB/s
    serial = 0.5 + k * o_d + reduce + volume
    parallel = -(-k // workers) * (c + o_w)
    total = serial + parallel
    one = serial + k * (c + o_w)
    return dict(
        workers=workers,
        chunks=k,
        serial=serial,
        parallel=parallel,
        total=total,
        speedup=one / total,
        efficiency=one / total / workers,
        scheduler_bound=(c + o_w) / o_d,
    )


def print_projection(m: dict, n_samples: int) -> None:
    print(f"projection for N = {n_samples:,} (docs/scaling.md):")
    print(
        f"{'workers':>8} {'serial [s]':>11} {'parallel [s]':>13} {'total [s]':>10} "
        f"{'speed-up':>9} {'efficiency':>11}"
    )
    for p in (1, 2, 16, 64, 256):
        r = project(m, n_samples, p)
        print(
            f"{p:8d} {r['serial']:11.1f} {r['parallel']:13.1f} {r['total']:10.1f} "
            f"{r['speedup']:8.1f}x {100 * r['efficiency']:10.0f}%"
        )
    r = project(m, n_samples, 1)
    print(f"the scheduler saturates at about {r['scheduler_bound']:.0f} workers")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--chunk", type=int, default=DEFAULT_CHUNK)
    ap.add_argument("--repeat", type=int, default=3, help="rounds of the three runs (best kept)")
    ap.add_argument("--quick", action="store_true", help="N = 50 000")
    ap.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    ap.add_argument("--project", metavar="FILE", help="only print the projection of a --json")
    ap.add_argument("--project-samples", type=int, default=10_000_000)
    args = ap.parse_args()
    if args.project:
        with open(args.project, encoding="utf-8") as fh:
            print_projection(json.load(fh), args.project_samples)
        return
    n = 50_000 if args.quick else args.samples
    chunk = args.chunk
    chunks = -(-n // chunk)
    arm = ftpin.Arm.from_example("panda")
    kw = dict(seed=0, failures=2, chunk=chunk, progress=False)
    sample_statistics(arm, 2 * chunk, **kw)  # warm-up (imports, caches)
    load0 = os.getloadavg()
    print(f"Panda, N = {n:,} configurations in {chunks} chunks of {chunk}, failures 1 and 2,")
    print(f"dynamics on; {os.cpu_count()} cores, load average {load0[0]:.2f} at the start")

    # one chunk alone, in-process: the unit of work (best of 5)
    per_chunk = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        sample_statistics(arm, chunk, **kw)
        per_chunk = min(per_chunk, time.perf_counter() - t0)

    ref = sample_statistics(arm, n, **kw)
    t0 = time.perf_counter()
    for k, v in ref.values.items():
        IndexStatistics.of(k, v)
    t_reduce = time.perf_counter() - t0

    # both clusters up front, then the three runs interleaved, `repeat` times: the load of a
    # shared machine drifts, and each round sees about the same load for the three
    starts, places = {}, {}
    for w in (1, 2):
        t0 = time.perf_counter()
        places[w] = resolve_execution(workers=w)
        starts[w] = time.perf_counter() - t0
        sample_statistics(arm, 2 * chunk, client=places[w], **kw)  # warm the workers
    tasks = list(range(2000))
    places[1].map(_noop, tasks[:200], shared=arm)
    t0, c0, w0 = time.perf_counter(), _cpu_seconds(), _workers_cpu(places[1])
    places[1].map(_noop, tasks, shared=arm)
    task_overhead = (time.perf_counter() - t0) / len(tasks)
    # CPU per task of this process (client and the LocalCluster's scheduler) and the worker
    task_cpu_driver = (_cpu_seconds() - c0) / len(tasks)
    task_cpu_worker = (_workers_cpu(places[1]) - w0) / len(tasks)

    runs: dict[str, list[tuple[float, float]]] = {"in": [], "1": [], "2": []}
    same = True
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), _cpu_seconds()
        sample_statistics(arm, n, **kw)
        runs["in"].append((time.perf_counter() - t0, _cpu_seconds() - c0))
        for w in (1, 2):
            c0 = _workers_cpu(places[w])
            t0 = time.perf_counter()
            st = sample_statistics(arm, n, client=places[w], **kw)
            runs[str(w)].append((time.perf_counter() - t0, _workers_cpu(places[w]) - c0))
            same = same and _same(st, ref)
    for w in (2, 1):  # last started, first closed: each restores the log level it found
        places[w].close()
    t_in, cpu_in = min(runs["in"])
    rows = {}
    for w in (1, 2):
        wall, cpu = min(runs[str(w)])
        rows[w] = dict(start=starts[w], wall=wall, cpu=cpu, same=same, runs=runs[str(w)])
    rows[1]["task_overhead"] = task_overhead
    rows[1]["task_cpu_driver"] = task_cpu_driver
    rows[1]["task_cpu_worker"] = task_cpu_worker

    one, two = rows[1], rows[2]
    print()
    print(f"best of {args.repeat} interleaved rounds:")
    print(f"{'':26} {'wall [s]':>10} {'CPU [s]':>10} {'same numbers':>13}")
    print(f"{'in-process':26} {t_in:10.2f} {cpu_in:10.2f} {'(reference)':>13}")
    for w in (1, 2):
        r = rows[w]
        label = f"LocalCluster, {w} worker{'s' if w > 1 else ''}"
        print(f"{label:26} {r['wall']:10.2f} {r['cpu']:10.2f} {r['same']!s:>13}")
    print()
    print(f"overhead of 1 worker over in-process: {100 * (one['wall'] / t_in - 1):+.1f} %")
    print(f"speed-up of 2 workers over 1: {one['wall'] / two['wall']:.2f}x")
    print(
        f"  (CPU time / wall time with 2 workers: {two['cpu'] / two['wall']:.2f} of 2 cores; "
        f"load average now {os.getloadavg()[0]:.2f})"
    )
    print()
    print("scaling model inputs (docs/scaling.md):")
    print(f"  one chunk of {chunk} configurations in-process: {per_chunk * 1e3:.1f} ms")
    print(
        f"  scheduler + transport per task (no-op map): {one['task_overhead'] * 1e3:.2f} ms wall,"
        f" CPU {task_cpu_driver * 1e3:.2f} ms here (client + scheduler) and"
        f" {task_cpu_worker * 1e3:.2f} ms on the worker"
    )
    print(f"  one chunk in-process, CPU (best round / chunks): {cpu_in / chunks * 1e3:.1f} ms")
    print(f"  cluster start: 1 worker {one['start']:.2f} s, 2 workers {two['start']:.2f} s")
    print(f"  driver reduction (quantiles of {len(ref.values)} indices): {t_reduce:.2f} s")
    out = dict(
        samples=n,
        chunk=chunk,
        chunks=chunks,
        cores=os.cpu_count(),
        load_start=load0[0],
        load_end=os.getloadavg()[0],
        in_process=dict(wall=t_in, cpu=cpu_in, runs=runs["in"]),
        workers=rows,
        per_chunk=per_chunk,
        reduce=t_reduce,
        indices=len(ref.values),
    )
    out = json.loads(json.dumps(out))  # worker counts as keys "1", "2", as in a saved file
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1)
    print()
    print_projection(out, 10_000_000)


if __name__ == "__main__":
    main()
