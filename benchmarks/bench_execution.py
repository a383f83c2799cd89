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
driver (exact quantiles: the quantiles over N values; sketches: merging one task's result).

The first in-process run of a round is also the reference of the bit-for-bit check, so
N = 10^7 (the issue's N) takes one in-process run, one on 1 worker and one on 2 per round.

With ``--user-cluster`` it measures instead a cluster started by hand, as a user does
(``dask scheduler``; ``dask worker ADDRESS --nworkers 2 --nthreads 1``, with Dask's nanny),
against ``--workers 2`` (ftpin's LocalCluster) in the same run: the sample statistics and
the sampled Panda FTW, interleaved, on the user's cluster as ftpin sets it up
(:class:`ftpin.execution.plugins.FastWorker`) and with that plugin taken away (the
workers as the nanny made them, the 5x slower case of issue 22).

Run:  python3 benchmarks/bench_execution.py                  (N = 10^6; a few minutes)
      python3 benchmarks/bench_execution.py --user-cluster --samples 1000000 --resolution 0.1
      python3 benchmarks/bench_execution.py --samples 10000000 --repeat 1   (about 5 min idle)
      python3 benchmarks/bench_execution.py --quick            (N = 50 000, seconds)
      --quantiles exact|sketch   force exact quantiles or sketches (default: ftpin's choice)
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import os
import pickle
import signal
import socket
import statistics
import subprocess
import sys
import time
from collections.abc import Iterator

import numpy as np

import ftpin
from ftpin.analysis import sample_statistics
from ftpin.analysis.analyze import TASK_CONFIGURATIONS
from ftpin.analysis.request import DEFAULT_CHUNK
from ftpin.analysis.statistics import IndexStatistics, StatisticsAccumulator
from ftpin.execution import resolve_execution

stats_module = importlib.import_module("ftpin.analysis.analyze")  # the package's is a function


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
    return (
        a.to_dict() == b.to_dict()
        and a.values.keys() == b.values.keys()
        and all(np.array_equal(a.values[k], b.values[k], equal_nan=True) for k in a.values)
        and a.sketches == b.sketches
    )


def _merge_cost(arm, chunk: int, exact: bool, per_task: int) -> float:  # type: ignore[no-untyped-def]
    """Driver time [s] to merge one task's result (``per_task`` configurations, pickled
    and unpickled as a worker's result would be) into the run's accumulator."""
    alpha = None if exact else 1e-3
    Q = arm.sample(chunk, seed=1)
    b = ftpin.analyze(arm, Q, failures=2)
    part = StatisticsAccumulator(alpha)
    for _ in range(max(1, per_task // chunk)):
        part.add(b)
    blob = pickle.dumps(part)
    acc = StatisticsAccumulator(alpha)
    t0 = time.perf_counter()
    for _ in range(20):
        acc.merge(pickle.loads(blob))
    return (time.perf_counter() - t0) / 20


def _parts(m: dict, n_samples: int, workers: int) -> dict:
    chunk = m["chunk"]
    chunks = -(-n_samples // chunk)
    per = max(1, min(TASK_CONFIGURATIONS // chunk, -(-chunks // (4 * workers))))
    k = -(-chunks // per)
    c = m["in_process"]["cpu"] / m["chunks"] * per
    o_w = m["workers"]["1"]["task_cpu_worker"]
    o_d = m["workers"]["1"]["task_cpu_driver"]
    exact = m["quantiles"] == "exact" and n_samples * m["indices"] * 8 <= 2e9
    g = m["merge_exact" if exact else "merge_sketch"] * per / m["merge_per_task_chunks"]
    scale = n_samples / m["samples"] * np.log(n_samples) / np.log(m["samples"])
    reduce = m["reduce"] * scale if exact else 0.0
    volume = n_samples * m["indices"] * 8 / 1e9 if exact else 0.0  # [s] at 1 GB/s
    serial = 0.5 + k * (o_d + g) + reduce + volume
    parallel = -(-k // workers) * (c + o_w)
    return dict(
        workers=workers,
        chunks=k,
        serial=serial,
        parallel=parallel,
        total=serial + parallel,
        scheduler_bound=(c + o_w) / (o_d + g),
        quantiles="exact" if exact else "sketch",
    )


def project(m: dict, n_samples: int, workers: int) -> dict:
    """Amdahl projection (docs/scaling.md) of one ``sample_statistics`` run on ``workers``.

    T(p) = S + ceil(K / p) (c_t + o_w), S = T0 + K (o_d + g) + R + V / B, with K tasks of
    up to TASK_CONFIGURATIONS configurations (fewer when that leaves under four per worker),
    c_t the CPU of one task (its chunks' CPU in-process), o_w and o_d the worker's and the
    driver's (client + scheduler) CPU per task, g the driver's merge of one task's result,
    R the exact quantiles' sort over N values (scaled as N log N; 0 with sketches), V the
    bytes of the results (8 per configuration and summary index when exact, else small) at
    B = 1 GB/s, T0 the connection to a running cluster (0.5 s). Scheduler-bound beyond
    p = (c_t + o_w) / (o_d + g). ``chunks`` in the result is K, the number of tasks.
    """
    r = _parts(m, n_samples, workers)
    one = _parts(m, n_samples, 1)["total"]
    r["speedup"] = one / r["total"]
    r["efficiency"] = r["speedup"] / workers
    return r


def print_projection(m: dict, n_samples: int) -> None:
    q = project(m, n_samples, 1)["quantiles"]
    print(f"projection for N = {n_samples:,} ({q} quantiles; docs/scaling.md):")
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
    print(f"(tasks: {r['chunks']} on 1 worker, {project(m, n_samples, 256)['chunks']} on 256)")


def _cells(ftw) -> tuple[bytes, bytes]:  # type: ignore[no-untyped-def]
    """What must be the same wherever the chunks ran: W and the FTW, cell by cell."""
    return np.asarray(ftw.w).tobytes(), np.asarray(ftw.ftw).tobytes()


@contextlib.contextmanager
def _user_cluster(workers: int) -> Iterator[str]:
    """A scheduler and ``workers`` nanny-started worker processes (one thread each) on
    127.0.0.1, started as a user would; killed at the end. Yields the address."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    one_thread = ["--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard"]
    procs = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            **quiet,  # type: ignore[arg-type]
        )
    ]
    try:
        time.sleep(2.0)
        procs.append(
            subprocess.Popen(
                [*dask, "worker", address, "--nworkers", str(workers), *one_thread],
                **quiet,  # type: ignore[arg-type]
            )
        )
        yield address
    finally:  # each process is a session of its own: its group holds the nanny's workers
        for p in procs:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def bench_user_cluster(args: argparse.Namespace) -> None:
    """``--user-cluster``: a hand-started cluster against ``--workers 2`` (module doc)."""
    from ftpin.execution.plugins import FastWorker
    from ftpin.workspace import failure_tolerant_workspace

    arm = ftpin.Arm.from_example("panda")
    n, h = (50_000, 0.25) if args.quick else (args.samples, args.resolution)
    kw = dict(seed=0, failures=2, progress=False)
    work = {
        f"statistics N={n:,}": lambda ex: sample_statistics(arm, n, client=ex, **kw).to_dict(),
        f"FTW at {h:g} m": lambda ex: _cells(
            failure_tolerant_workspace(
                arm, resolution=h, method="sampled", progress=False, client=ex
            )
        ),
    }
    places = ("--workers 2", "user cluster (ftpin)", "user cluster (as Dask set it)")
    times: dict[tuple[str, str], list[float]] = {(w, p): [] for w in work for p in places}
    answers: dict[str, list] = {w: [] for w in work}
    print(f"Panda, 2 workers of 1 thread; {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    with _user_cluster(2) as address, resolve_execution(workers=2) as local:

        @contextlib.contextmanager
        def place(name: str) -> Iterator[object]:
            if name == places[0]:
                yield local
                return
            with resolve_execution(scheduler=address) as ex:
                ex.client.wait_for_workers(2, timeout=60)
                if name == places[2]:
                    ex.client.unregister_worker_plugin(FastWorker.name)
                yield ex

        for name in places:  # warm-up: imports and caches in every worker
            with place(name) as ex:
                sample_statistics(arm, 8192, client=ex, **kw)
        for r in range(args.repeat):
            for w, run in work.items():
                for name in places:
                    with place(name) as ex:
                        t0, c0 = time.perf_counter(), _workers_cpu(ex)
                        answers[w].append(run(ex))
                        wall, cpu = time.perf_counter() - t0, _workers_cpu(ex) - c0
                    times[w, name].append((wall, cpu))
                    print(f"round {r + 1}, {w}, {name}: {wall:.2f} s, workers' CPU {cpu:.2f} s")
    print(f"\n{args.repeat} interleaved rounds: median (min-max) [s], ratio of medians to")
    print("--workers 2; the workers' CPU time is the cost per core, robust to a shared machine")
    out = {}
    for w in work:
        same = all(a == answers[w][0] for a in answers[w])
        base = [statistics.median(x) for x in zip(*times[w, places[0]], strict=True)]
        for name in places:
            cols = []
            for k, t in enumerate(zip(*times[w, name], strict=True)):
                m = statistics.median(t)
                cols.append(f"{m:7.2f} ({min(t):.2f}-{max(t):.2f}) {m / base[k]:5.2f}x")
            print(f"  {w:24} {name:30} wall {cols[0]}   CPU {cols[1]}")
            out[f"{w} | {name}"] = times[w, name]
        print(f"  {w:24} same numbers in every run: {same}")
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--chunk", type=int, default=DEFAULT_CHUNK)
    ap.add_argument("--repeat", type=int, default=3, help="rounds of the three runs (best kept)")
    ap.add_argument("--quick", action="store_true", help="N = 50 000")
    ap.add_argument("--quantiles", choices=("auto", "exact", "sketch"), default="auto")
    ap.add_argument(
        "--ungrouped",
        action="store_true",
        help="each round also runs 1 worker with one chunk per task (as before tasks grouped "
        "whole chunks)",
    )
    ap.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    ap.add_argument("--project", metavar="FILE", help="only print the projection of a --json")
    ap.add_argument("--project-samples", type=int, default=10_000_000)
    ap.add_argument("--user-cluster", action="store_true", help="a hand-started cluster")
    ap.add_argument("--resolution", type=float, default=0.1, help="FTW cell [m]")
    args = ap.parse_args()
    if args.user_cluster:
        bench_user_cluster(args)
        return
    if args.project:
        with open(args.project, encoding="utf-8") as fh:
            print_projection(json.load(fh), args.project_samples)
        return
    n = 50_000 if args.quick else args.samples
    chunk = args.chunk
    chunks = -(-n // chunk)
    arm = ftpin.Arm.from_example("panda")
    exact = {"auto": None, "exact": True, "sketch": False}[args.quantiles]
    kw = dict(seed=0, failures=2, chunk=chunk, progress=False, exact_quantiles=exact)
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
    merge_chunks = max(1, TASK_CONFIGURATIONS // chunk)
    merge_exact = _merge_cost(arm, chunk, True, merge_chunks * chunk)
    merge_sketch = _merge_cost(arm, chunk, False, merge_chunks * chunk)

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
    ref = None
    for r in range(args.repeat):
        t0, c0 = time.perf_counter(), _cpu_seconds()
        st = sample_statistics(arm, n, **kw)
        runs["in"].append((time.perf_counter() - t0, _cpu_seconds() - c0))
        print(f"round {r + 1}: in-process {runs['in'][-1][0]:.2f} s", end="", flush=True)
        if ref is None:
            ref = st
        same = same and _same(st, ref)
        del st
        for w in (1, 2):
            c0 = _workers_cpu(places[w])
            t0 = time.perf_counter()
            st = sample_statistics(arm, n, client=places[w], **kw)
            runs[str(w)].append((time.perf_counter() - t0, _workers_cpu(places[w]) - c0))
            print(f", {w} worker(s) {runs[str(w)][-1][0]:.2f} s", end="", flush=True)
            same = same and _same(st, ref)
            del st
        if args.ungrouped:
            grouped, stats_module.TASK_CONFIGURATIONS = stats_module.TASK_CONFIGURATIONS, chunk
            try:
                c0 = _workers_cpu(places[1])
                t0 = time.perf_counter()
                st = sample_statistics(arm, n, client=places[1], **kw)
                runs.setdefault("1u", []).append(
                    (time.perf_counter() - t0, _workers_cpu(places[1]) - c0)
                )
            finally:
                stats_module.TASK_CONFIGURATIONS = grouped
            print(f", 1 worker ungrouped {runs['1u'][-1][0]:.2f} s", end="", flush=True)
            same = same and _same(st, ref)
            del st
        print(f" (load {os.getloadavg()[0]:.2f})")
    for w in (2, 1):  # last started, first closed: each restores the log level it found
        places[w].close()
    assert ref is not None
    quantiles = "exact" if ref.relative_error is None else "sketch"
    t0 = time.perf_counter()
    for k, v in ref.values.items():  # exact quantiles: the driver's sort over N values
        IndexStatistics.of(k, v)
    t_reduce = time.perf_counter() - t0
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
    print(f"best of {args.repeat} interleaved rounds ({quantiles} quantiles):")
    print(f"{'':26} {'wall [s]':>10} {'CPU [s]':>10} {'same numbers':>13}")
    print(f"{'in-process':26} {t_in:10.2f} {cpu_in:10.2f} {'(reference)':>13}")
    for w in (1, 2):
        r = rows[w]
        label = f"LocalCluster, {w} worker{'s' if w > 1 else ''}"
        print(f"{label:26} {r['wall']:10.2f} {r['cpu']:10.2f} {r['same']!s:>13}")
    if "1u" in runs:
        wall, cpu = min(runs["1u"])
        print(f"{'1 worker, 1 chunk per task':26} {wall:10.2f} {cpu:10.2f} {same!s:>13}")
        print(f"  overhead ungrouped: {100 * (wall / t_in - 1):+.1f} %")
    print()
    print(f"overhead of 1 worker over in-process: {100 * (one['wall'] / t_in - 1):+.1f} %")
    print(f"speed-up of 2 workers over 1: {one['wall'] / two['wall']:.2f}x")
    print(f"speed-up of 2 workers over in-process: {t_in / two['wall']:.2f}x")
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
    print(
        f"  driver merge of one task's result ({merge_chunks} chunks): exact"
        f" {merge_exact * 1e3:.2f} ms, sketch {merge_sketch * 1e3:.2f} ms"
    )
    print(f"  driver reduction (exact quantiles of {len(ref.values)} indices): {t_reduce:.2f} s")
    out = dict(
        samples=n,
        chunk=chunk,
        chunks=chunks,
        quantiles=quantiles,
        cores=os.cpu_count(),
        load_start=load0[0],
        load_end=os.getloadavg()[0],
        in_process=dict(wall=t_in, cpu=cpu_in, runs=runs["in"]),
        ungrouped=runs.get("1u"),
        workers=rows,
        per_chunk=per_chunk,
        reduce=t_reduce,
        merge_exact=merge_exact,
        merge_sketch=merge_sketch,
        merge_per_task_chunks=merge_chunks,
        indices=len(ref.indices),
    )
    out = json.loads(json.dumps(out))  # worker counts as keys "1", "2", as in a saved file
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1)
    print()
    print_projection(out, 10_000_000)


if __name__ == "__main__":
    main()
