"""``ftpin workspace``: the failure-tolerant workspace, optimal artificial limits, and the
probability of task completion (docs/theory.md §7)."""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

from ftpin import Arm, FtpinError, Task
from ftpin.cli.common import (
    add_arm_source_args,
    add_seed_arg,
    check_outputs,
    load_arm,
    print_result,
    wrote,
)
from ftpin.cli.execution_args import add_execution_args, execution_from_args
from ftpin.cli.trajectory import run_safe_lock_angles
from ftpin.workspace import (
    METHODS,
    completion_probability,
    default_task,
    failure_probabilities,
    failure_tolerant_workspace,
    optimal_limits,
    parse_limits,
)

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin workspace``."""
    p = sub.add_parser(
        "workspace",
        help="failure-tolerant workspace, optimal artificial limits, task-completion map",
        description="Compute the failure-tolerant workspace (FTW) of an arm: the task points "
        "it reaches before any failure (within the artificial limits) and after any f joints "
        "lock anywhere in their artificial ranges. `ftpin workspace optimize ROBOT` searches "
        "the artificial limits that maximise it. Angles on the command line are in degrees; "
        "the JSON is in rad, m^2 or m^3 and s.",
    )
    p.add_argument("robot", metavar="ROBOT", help="a URDF file or a known arm, or 'optimize'")
    p.add_argument("robot2", nargs="?", metavar="ROBOT", help="the arm, after 'optimize'")
    p.add_argument("--tip", help="tool frame (default: the arm's)")
    p.add_argument("--srdf", help="SRDF with reference postures (default: next to the URDF)")
    add_arm_source_args(p)
    p.add_argument(
        "--task",
        help="positional rows: vx,vy (area) or position (volume); default the arm's task "
        "when positional, else position",
    )
    p.add_argument(
        "--limits",
        metavar="LIMITS",
        help="artificial limits in degrees (metres for prismatic joints), "
        '"joint1=-90:90,joint2=20:100"; other joints keep their physical limits',
    )
    p.add_argument("--failures", type=int, default=1, choices=(1, 2), help="f (default 1)")
    p.add_argument("--resolution", type=float, metavar="M", help="cell edge [m]")
    p.add_argument("--method", choices=METHODS, default="auto", help="workspace method")
    add_seed_arg(p, help="random seed (default 0)")
    p.add_argument(
        "--failure-probability",
        metavar="P",
        help="per-joint failure probability: one number, or joint=p,... (others 0); maps "
        "the probability of task completion (the PNG shows it)",
    )
    p.add_argument("--starts", type=int, default=None, help="optimize: random starts (default 200)")
    p.add_argument("--polish", type=int, default=None, help="optimize: starts polished (default 3)")
    p.add_argument(
        "--safe-lock-angles",
        metavar="POINTS",
        help="instead of the FTW: the lock angles of each joint (and pair, --failures 2) that "
        "keep every task point reachable; POINTS is a box x0:x1,y0:y1[,z0:z1] [m] (spacing "
        "--resolution), a joint trajectory or tool path (.csv, .npy, .npz), or a workspace .npz",
    )
    p.add_argument("--png", metavar="FILE", help="write the plot as PNG")
    p.add_argument("--npz", metavar="FILE", help="write the grids as .npz")
    p.add_argument("-o", "--output", metavar="FILE", help="write the JSON to FILE")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    add_execution_args(p)
    p.set_defaults(func=run)


def _probability(text: str) -> Any:
    if "=" not in text:
        try:
            return float(text)
        except ValueError:
            raise FtpinError(
                f"--failure-probability {text!r}: give a number in [0, 1] or joint=p,..."
            ) from None
    out: dict[str, Any] = {}
    for item in (s.strip() for s in text.split(",") if s.strip()):
        name, _, value = item.partition("=")
        if name.strip() in out:
            raise FtpinError(
                f"--failure-probability names joint {name.strip()!r} twice; give each joint once"
            )
        out[name.strip()] = value.strip()
    return out


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin workspace``."""
    optimize = args.robot == "optimize" and args.robot2 is not None
    if args.robot2 is not None and not optimize:
        raise FtpinError(f"unexpected argument {args.robot2!r} (did you mean 'optimize ROBOT'?)")
    if args.resolution is not None and not (math.isfinite(args.resolution) and args.resolution > 0):
        raise FtpinError(f"--resolution must be a positive length in metres; got {args.resolution}")
    files = {"--png": (args.png, ".png"), "--npz": (args.npz, ".npz")}
    files |= {"-o": (args.output, ".json")}
    check_outputs(args, endings=files, inputs=(args.safe_lock_angles,))  # before any work
    if not optimize and (args.starts is not None or args.polish is not None):
        raise FtpinError("--starts and --polish set the search of 'ftpin workspace optimize ROBOT'")
    if args.limits is not None and not args.limits.strip():
        raise FtpinError('--limits: empty; give NAME=LO:HI,... (e.g. "joint1=-90:90")')
    arm = load_arm(args, args.robot2 if optimize else args.robot)
    if args.safe_lock_angles is not None:
        return run_safe_lock_angles(arm, args)
    if optimize:
        return _optimize(arm, args)
    limits = parse_limits(args.limits, arm) if args.limits else None
    prob = _probability(args.failure_probability) if args.failure_probability else None
    if prob is not None:
        failure_probabilities(arm.joint_names, prob)  # bad values fail before the work
    t0 = time.perf_counter()
    ftw = failure_tolerant_workspace(
        arm,
        limits,
        task=args.task,
        failures=args.failures,
        resolution=args.resolution,
        method=args.method,
        seed=args.seed,
        **execution_from_args(args, progress=True),
    )
    data = ftw.to_dict()
    completion = None
    if prob is not None:
        completion = completion_probability(ftw, prob)
        data["completion"] = completion.to_dict()
    data["seconds"] = time.perf_counter() - t0
    result: Any = ftw if completion is None else completion  # what --npz and --png hold
    if args.npz:
        result.save_npz(args.npz, force=args.force)
    if args.png:
        result.plot(args.png, force=args.force)
    text = ftw.summary()
    if completion is not None:
        text += (
            f"\nprobability of task completion over W: mean {completion.mean:.4g}, "
            f"min {completion.minimum:.4g}"
        )
    return print_result(args, data, text + wrote(args.png, args.npz, args.output), save=args.output)


def _optimize(arm: Arm, args: argparse.Namespace) -> int:
    if args.limits or args.failure_probability or args.png or args.npz:
        raise FtpinError("optimize takes no --limits, --failure-probability, --png or --npz")
    given = {"resolution": args.resolution, "starts": args.starts, "polish": args.polish}
    search = {k: v for k, v in given.items() if v is not None}  # else optimal_limits' defaults
    search |= {"task": args.task, "failures": args.failures, "seed": args.seed}
    # one bar over every evaluation of the search, with the best FTW and the time left; Ctrl-C
    # leaves through optimal_limits (the bar closes and nothing is written)
    where = execution_from_args(args, progress=True)
    res = optimal_limits(arm, **search, method=args.method, **where)
    data = res.to_dict()
    data["robot"] = arm.name
    task = Task.parse(args.task) if args.task else default_task(arm)
    text = f"{arm.name}: {res.summary(f'm^{len(task.rows)}')}" + wrote(args.output)
    return print_result(args, data, text, save=args.output)
