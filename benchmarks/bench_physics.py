"""Benchmark of ftpin.physics (issue 25): holding torques over 10^5 configurations.

On the same random configurations of an arm (default: Panda, 7 joints), in one run and
interleaved, ``--repeat`` times each:

(a) the baseline: a bare Python loop calling ``pinocchio.computeGeneralizedGravity`` on
    Pinocchio configurations prepared beforehand, into a preallocated array;
(b) ``ftpin.physics.holding_torques(arm, Q)``: checks, conversion of Q to Pinocchio's
    configurations, the same loop, the effort limits and the result; then its holding margin
    and ``holds`` (vectorised);
(c) for scale, ``ftpin.physics.arrest`` (CRBA, gravity and a batched solve per
    configuration) and ``ftpin.physics.velocity_jump`` of every single locked joint, on the
    same configurations.

Prints the median and the spread (min..max) of each, and the ratio (b)/(a) with its spread
(the ratio of each interleaved pair), checks that (a) and (b) give the same torques, and
whether (b) meets issue 25's bound (10^5 configurations in <= 5 s).

Run:  python3 benchmarks/bench_physics.py              (N = 100000, 5 repeats; ~30 s)
      python3 benchmarks/bench_physics.py --quick      (N = 10000, 3 repeats)
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import pinocchio as pin

import ftpin
from ftpin import physics


def timed(fn):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def baseline(arm: ftpin.Arm, P: np.ndarray) -> np.ndarray:
    model, data = arm.model, arm.model.createData()
    out = np.empty((P.shape[0], model.nv))
    gravity = pin.computeGeneralizedGravity
    for k in range(P.shape[0]):
        out[k] = gravity(model, data, P[k])
    return out


def ftpin_holding(arm: ftpin.Arm, Q: np.ndarray) -> physics.Holding:
    h = physics.holding_torques(arm, Q)
    h.holding_margin, h.holds  # noqa: B018  (what a map of the margin asks for)
    return h


def spread(values: list[float]) -> str:
    return f"{np.median(values):.4g} (min {min(values):.4g}, max {max(values):.4g})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="panda")
    parser.add_argument("-n", "--samples", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--json", help="write the measurements to this file")
    args = parser.parse_args()
    if args.quick:
        args.samples, args.repeat = 10_000, 3
    arm = ftpin.Arm.from_example(args.robot)
    Q = arm.sample(args.samples, seed=0)
    P = arm.to_pinocchio_batch(Q)
    base, ours, ratio = [], [], []
    for _ in range(args.repeat):
        tb, ref = timed(lambda: baseline(arm, P))
        to, h = timed(lambda: ftpin_holding(arm, Q))
        base.append(tb)
        ours.append(to)
        ratio.append(to / tb)
        diff = float(np.max(np.abs(h.torque - ref[:, arm.velocity_columns])))
        assert diff == 0.0, f"holding torques differ from the baseline by {diff}"
    n_small = min(args.samples, 10_000)
    t_arrest, _ = timed(lambda: physics.arrest(arm, Q[:n_small], [1]))
    t_jump, _ = timed(lambda: physics.velocity_jump(arm, Q[:n_small], np.ones_like(Q[:n_small])))
    N = args.samples
    print(f"{arm.name}, {arm.n} joints, N = {N:,} configurations, {args.repeat} repeats")
    print(f"(a) loop over computeGeneralizedGravity: {spread(base)} s")
    print(f"(b) ftpin.physics.holding_torques:        {spread(ours)} s")
    print(f"    ratio (b)/(a):                        {spread(ratio)}")
    print(f"    per configuration (b):                {np.median(ours) / N * 1e6:.3g} us")
    print(f"(c) arrest, one free joint:               {t_arrest / n_small * 1e6:.3g} us/config")
    print(f"    velocity_jump, {arm.n} locked sets:      {t_jump / n_small * 1e6:.3g} us/config")
    bound = 5.0 * N / 100_000
    verdict = "meets" if max(ours) <= bound else "MISSES"
    print(
        f"issue 25: 10^5 configurations in <= 5 s -> {verdict} ({max(ours):.3g} s <= {bound:.3g} s)"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"N": N, "baseline": base, "holding": ours, "ratio": ratio}, fh, indent=1)


if __name__ == "__main__":
    main()
