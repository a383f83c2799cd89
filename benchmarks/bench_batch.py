"""Benchmark of ftpin's batched analysis (issues 6 and 23).

On the same random configurations of an arm (default: Panda, 7 joints, spatial task), in one
run:

(a) a bare loop calling Pinocchio for J (computeFrameJacobian, LOCAL_WORLD_ALIGNED) and H
    (crba) only, storing them into preallocated arrays -- the floor any Python tool pays
    (the baseline of the ratios: full analysis <= 2.5 x, kinematic indices <= 1.2 x);
(b) ftpin's batched analysis, ``ftpin.analyze(arm, Q, failures=2)``: every locked set of size
    1 and 2 (relative and reduced manipulability, worst case and bound), sigma_min, condition
    number, dynamic manipulability, the locked (physical and published) and free-swinging
    dynamic indices of every set of size 1 and 2; and the kinematic indices alone
    (``dynamics=False``);
(c) the obvious user code: per configuration, per failure set, ``np.linalg.svd``/``det`` of
    the reduced Jacobian (and of J H^-1 for the dynamic indices), on a subset;

prints per-configuration times and the ratios, checks that (b) and (c) give the same numbers,
measures time and peak memory of streaming 10^6 configurations through
``ftpin.sample_statistics`` in chunks (in a child process, so that its peak RSS is its own),
and the compiled kernel's start-up cost: the first analysis of a fresh process with numba's
cache warm (import of numba and loading the compiled code) and cold (compilation).

Run:  python3 benchmarks/bench_batch.py            (N = 20000, 10^6 streamed; ~1-2 min)
      python3 benchmarks/bench_batch.py --quick    (a few seconds)
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from itertools import combinations

import numpy as np

import ftpin
from ftpin.analysis import Report
from ftpin.analysis.request import DEFAULT_CHUNK
from ftpin.arm import Arm


def best_of(repeat: int, fn):  # type: ignore[no-untyped-def]
    best = float("inf")
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def bare_loop(arm: Arm, P: np.ndarray, with_h: bool = True) -> tuple[np.ndarray, np.ndarray]:
    import pinocchio as pin

    model, data, fid = arm.model, arm.model.createData(), arm.tip_id
    ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    N = P.shape[0]
    J = np.empty((N, 6, model.nv))
    H = np.empty((N, model.nv, model.nv))
    cfj, crba = pin.computeFrameJacobian, pin.crba
    if with_h:
        for k in range(N):
            J[k] = cfj(model, data, P[k], fid, ref)
            H[k] = crba(model, data, P[k])
    else:
        for k in range(N):
            J[k] = cfj(model, data, P[k], fid, ref)
    return J, H


def obvious(arm: Arm, P: np.ndarray, rows: list[int]) -> dict[str, np.ndarray]:
    """What a user would write: Pinocchio, then SVD/det per configuration and failure set."""
    import pinocchio as pin

    model, data, fid = arm.model, arm.model.createData(), arm.tip_id
    ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    n = arm.n
    sets1 = list(combinations(range(n), 1))
    sets2 = list(combinations(range(n), 2))
    out: dict[str, list] = {
        k: []
        for k in ("w", "smin", "cond", "rho1", "rho2", "worst1", "worst2", "d", "dl1", "dp1", "du1")
    }
    for q in P:
        J6 = pin.computeFrameJacobian(model, data, q, fid, ref)
        H = pin.crba(model, data, q)
        H = np.triu(H) + np.triu(H, 1).T
        J = J6[rows]
        s = np.linalg.svd(J, compute_uv=False)
        w = np.prod(s)
        out["w"].append(w)
        out["smin"].append(s[-1])
        out["cond"].append(s[0] / s[-1])
        for key, sets in (("1", sets1), ("2", sets2)):
            rho = []
            for S in sets:
                Jr = np.delete(J, S, axis=1)
                if Jr.shape[1] < Jr.shape[0]:  # fewer joints than task dimensions
                    rho.append(0.0)
                else:
                    rho.append(np.sqrt(max(np.linalg.det(Jr @ Jr.T), 0.0)) / w)
            out["rho" + key].append(rho)
            out["worst" + key].append(min(rho))
        Hinv = np.linalg.inv(H)
        M = J @ Hinv
        out["d"].append(np.prod(np.linalg.svd(M, compute_uv=False)))
        dl, dp, du = [], [], []
        for (i,) in sets1:
            A = [j for j in range(n) if j != i]
            JA = J[:, A]
            dl.append(np.prod(np.linalg.svd(JA @ np.linalg.inv(H[np.ix_(A, A)]), compute_uv=False)))
            dp.append(np.prod(np.linalg.svd(JA @ Hinv[np.ix_(A, A)], compute_uv=False)))
            du.append(np.prod(np.linalg.svd(M[:, A], compute_uv=False)))
        out["dl1"].append(dl)
        out["dp1"].append(dp)
        out["du1"].append(du)
    return {k: np.array(v) for k, v in out.items()}


def from_batch(b: Report, k: int) -> dict[str, np.ndarray]:
    n = b.n
    get = {}
    get["w"] = b.manipulability[:k]
    get["smin"] = b.min_singular_value[:k]
    get["cond"] = b.condition_number[:k]
    for f in (1, 2):
        get[f"rho{f}"] = b.worst_case[f].all_values[:k]
        get[f"worst{f}"] = b.worst_case[f].relative_manipulability[:k]
    get["d"] = b.dynamic_manipulability[:k]
    names = b.joints
    get["dl1"] = np.stack(
        [b.failure(locked=[names[i]]).dynamic_locked[:k] for i in range(n)], axis=1
    )
    get["dp1"] = np.stack(
        [b.failure(locked=[names[i]]).dynamic_locked_published[:k] for i in range(n)], axis=1
    )
    get["du1"] = np.stack([b.failure(free=[names[i]]).dynamic_free[:k] for i in range(n)], axis=1)
    return get


def compare(
    ours: dict[str, np.ndarray], theirs: dict[str, np.ndarray]
) -> dict[str, tuple[float, tuple[int, ...]]]:
    """Max difference per index and where: relative for magnitudes, absolute for rho (<= 1).

    The obvious code never reports an exact 0 (round-off of a vanishing determinant), so
    values below 1e-6 of their scale are compared as absolute differences over the scale.
    """
    res = {}
    for key in ours:
        a, c = np.asarray(ours[key], float), np.asarray(theirs[key], float)
        if key.startswith(("rho", "worst")):
            d = np.abs(a - c)
        else:
            scale = np.max(np.abs(c[np.isfinite(c)]))
            big = np.abs(c) > 1e-6 * scale
            with np.errstate(invalid="ignore", divide="ignore"):
                d = np.where(big, np.abs(a - c) / np.abs(c), np.abs(a - c) / scale)
        d = np.where(np.isfinite(d), d, 0.0)
        at = tuple(int(x) for x in np.unravel_index(int(np.argmax(d)), d.shape))
        res[key] = (float(d[at]), at)
    return res


def exact_value(key: str, at: tuple[int, ...], J: np.ndarray, H: np.ndarray) -> float | None:
    """The index at one entry in 40-digit arithmetic (mpmath) from the same J and H."""
    try:
        import mpmath as mp
    except ImportError:  # optional
        return None
    mp.mp.dps = 40
    m, n = J.shape
    Jm, Hm = mp.matrix(J.tolist()), mp.matrix(H.tolist())

    def wedge(M):  # type: ignore[no-untyped-def]  # sqrt(det(M M^T))
        return mp.sqrt(abs(mp.det(M * M.T))) if M.cols >= M.rows else mp.mpf(0)

    def cols(M, idx):  # type: ignore[no-untyped-def]
        out = mp.matrix(M.rows, len(idx))
        for c, j in enumerate(idx):
            for r in range(M.rows):
                out[r, c] = M[r, j]
        return out

    def sub(M, idx):  # type: ignore[no-untyped-def]
        out = mp.matrix(len(idx), len(idx))
        for a, i in enumerate(idx):
            for b, j in enumerate(idx):
                out[a, b] = M[i, j]
        return out

    Hinv = Hm**-1
    i = at[1] if len(at) > 1 else None
    A = [j for j in range(n) if j != i]
    if key == "w":
        return float(wedge(Jm))
    if key == "d":
        return float(wedge(Jm * Hinv))
    if key in ("smin", "cond"):
        sv = mp.svd_r(Jm, compute_uv=False)
        sv = sorted(sv[k] for k in range(m))
        return float(sv[0] if key == "smin" else sv[-1] / sv[0])
    if key == "rho1":
        return float(wedge(cols(Jm, A)) / wedge(Jm))
    if key == "dl1":
        return float(wedge(cols(Jm, A) * sub(Hm, A) ** -1))
    if key == "dp1":
        return float(wedge(cols(Jm, A) * sub(Hinv, A)))
    if key == "du1":
        return float(wedge(cols(Jm * Hinv, A)))
    return None


def peak_rss_mb() -> float:
    """This process's peak resident memory [MB]: VmHWM of /proc/self/status (getrusage's
    ru_maxrss would count the parent's memory at the fork, on Linux it survives exec)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def stream(robot: str, count: int, chunk: int) -> dict[str, float]:
    arm = Arm.load(robot)
    from ftpin import sample_statistics

    sample_statistics(arm, 1000, seed=1, failures=2, chunk=chunk, progress=False)  # warm-up
    rss0 = peak_rss_mb()
    c0 = time.process_time()
    t0 = time.perf_counter()
    st = sample_statistics(arm, count, seed=0, failures=2, chunk=chunk, progress=False)
    dt = time.perf_counter() - t0
    cpu = time.process_time() - c0
    rss1 = peak_rss_mb()
    return {
        "count": count,
        "seconds": dt,
        "cpu_seconds": cpu,
        "load_average": os.getloadavg()[0],
        "us_per_config": dt / count * 1e6,
        "peak_rss_mb": rss1,
        "rss_before_mb": rss0,
        "kept_mb": sum(v.nbytes for v in st.values.values()) / 1e6,
        "worst1_median": st.indices["worst_relative:1"].quantiles[0.5],
    }


def first_call(robot: str, cold: bool) -> float:
    """Seconds of ``import ftpin`` + the first ``ftpin.analyze`` of a fresh process, with
    numba's cache as it is (warm) or in an empty folder (cold: the kernel is compiled)."""
    code = (
        "import time; t = time.perf_counter(); import ftpin; "
        f"ftpin.analyze(ftpin.Arm.load({robot!r})); print(time.perf_counter() - t)"
    )
    env = dict(os.environ)
    if cold:
        import tempfile

        env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="ftpin-numba-")
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    return float(res.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default="panda")
    ap.add_argument("--n", type=int, default=20000, help="configurations for (a), (b)")
    ap.add_argument("--obvious", type=int, default=500, help="configurations for (c)")
    ap.add_argument(
        "--stream",
        type=int,
        default=None,
        help="configurations streamed (default 10^6, --quick 50000; 0: skip)",
    )
    ap.add_argument("--chunk", type=int, default=DEFAULT_CHUNK)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--quick", action="store_true", help="small sizes, a few seconds")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--stream-only", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.stream_only is not None:
        print(json.dumps(stream(args.robot, args.stream_only, args.chunk)))
        return 0
    if args.quick:
        args.n, args.obvious, args.repeat = 4000, 60, 5
    if args.stream is None:
        args.stream = 50_000 if args.quick else 1_000_000

    arm = Arm.load(args.robot)
    Q = arm.sample(args.n, seed=0)
    P = arm.to_pinocchio_batch(Q)
    rows = list(range(6))
    N = args.n
    # interleaved, best of `repeat`: the machine's load hits every variant alike
    runs = {
        "a": lambda: bare_loop(arm, P),
        "aj": lambda: bare_loop(arm, P, with_h=False),
        "b": lambda: ftpin.analyze(arm, Q, failures=2),
        "k": lambda: ftpin.analyze(arm, Q, failures=2, dynamics=False),
    }
    best = dict.fromkeys(runs, float("inf"))
    batch = None
    for _ in range(args.repeat):
        for key, fn in runs.items():
            t, out = best_of(1, fn)
            best[key] = min(best[key], t)
            if key == "b":
                batch = out
    ta, ta_j, tb, tk = best["a"], best["aj"], best["b"], best["k"]
    k = min(args.obvious, N)
    tc, obv = best_of(1, lambda: obvious(arm, P[:k], rows))
    us = lambda t, m: t / m * 1e6  # noqa: E731
    ours = from_batch(batch, k)
    found = compare(ours, obv)
    diffs = {key: v for key, (v, _) in found.items()}
    # at the worst entry of each index: who is right? (40-digit arithmetic on the same J, H)
    arbiter = {}
    for key, (v, at) in found.items():
        if v > 1e-10:
            ex = exact_value(key, at, batch.jacobian[at[0]], batch.inertia[at[0]])
            if ex is not None and ex != 0:
                arbiter[key] = {
                    "ftpin": abs(float(ours[key][at]) - ex) / abs(ex),
                    "obvious": abs(float(obv[key][at]) - ex) / abs(ex),
                    "ftpin_value": float(ours[key][at]),
                    "exact": ex,
                }
    figures = {
        "robot": arm.name,
        "n_joints": arm.n,
        "N": N,
        "N_obvious": k,
        "bare_JH_us": us(ta, N),
        "bare_J_us": us(ta_j, N),
        "ftpin_full_us": us(tb, N),
        "ftpin_kinematic_us": us(tk, N),
        "obvious_us": us(tc, k),
        "ratio_full_over_bare": tb / ta,
        "ratio_kinematic_over_bare": tk / ta,
        "ratio_kinematic_over_bare_J": tk / ta_j,
        "speedup_over_obvious": us(tc, k) / us(tb, N),
        "max_difference": diffs,
        "error_vs_40_digits_at_worst_entry": arbiter,
    }
    ok = all(v <= 1e-6 for v in diffs.values())
    figures["identical_numbers"] = ok
    figures["first_call_s"] = {"warm": first_call(args.robot, False)}
    if not args.quick:
        figures["first_call_s"]["cold"] = first_call(args.robot, True)
    if args.stream > 0:
        cmd = [
            sys.executable,
            os.path.abspath(__file__),
            "--robot",
            args.robot,
            "--stream-only",
            str(args.stream),
            "--chunk",
            str(args.chunk),
        ]
        res = subprocess.run(cmd, capture_output=True, text=True, check=True)
        figures["stream"] = json.loads(res.stdout.strip().splitlines()[-1])
    if args.json:
        print(json.dumps(figures, indent=2))
        return 0 if ok else 1
    print(
        f"{arm.name}: {arm.n} joints, spatial task, N = {N} random configurations "
        f"({k} for the obvious code)"
    )
    print(f"(a) bare Pinocchio loop, J + H         {us(ta, N):8.2f} us/config")
    print(f"    bare Pinocchio loop, J only        {us(ta_j, N):8.2f} us/config")
    print(
        f"(b) ftpin full analysis (f <= 2, dyn)  {us(tb, N):8.2f} us/config   "
        f"= {tb / ta:.2f} x (a)   [target <= 2.5]"
    )
    print(
        f"    ftpin kinematic indices alone      {us(tk, N):8.2f} us/config   "
        f"= {tk / ta:.2f} x (a)   [target <= 1.2]"
    )
    print(
        f"(c) obvious per-configuration code     {us(tc, k):8.2f} us/config   "
        f"= {us(tc, k) / us(tb, N):.0f} x slower than (b)   [target >= 50]"
    )
    print(
        "max difference (b) vs (c): "
        + ", ".join(f"{key} {v:.1e}" for key, v in diffs.items())
        + ("   -> the same numbers (<= 1e-6)" if ok else "   -> DIFFERENT")
    )
    for key, e in arbiter.items():
        note = ""
        if e["ftpin_value"] == 0.0:
            note = (
                f" (ftpin reports 0 where the value is {e['exact']:.3g}: the failure's "
                "relative index is at most INTOLERANT_TOL, so it is fault-intolerant, "
                "docs/theory.md §3)"
            )
        print(
            f"    worst {key} entry vs 40-digit arithmetic: ftpin {e['ftpin']:.1e}, "
            f"obvious code {e['obvious']:.1e}{note}"
        )
    fc = figures["first_call_s"]
    print(
        "first analysis of a fresh process (import + numba): "
        + ", ".join(f"{k} cache {v:.2f} s" for k, v in fc.items())
    )
    if "stream" in figures:
        s = figures["stream"]
        print(
            f"streaming {s['count']:,} configurations in chunks of {args.chunk}: "
            f"{s['seconds']:.1f} s ({s['us_per_config']:.2f} us/config; {s['cpu_seconds']:.1f} s "
            f"of CPU, load average {s['load_average']:.1f}), peak RSS "
            f"{s['peak_rss_mb']:.0f} MB (before: {s['rss_before_mb']:.0f} MB; summary values "
            f"kept: {s['kept_mb']:.0f} MB)"
        )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
