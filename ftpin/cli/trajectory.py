"""``ftpin trajectory check|plan``: does a motion survive a joint locking at any instant, and
which motion makes it survive (docs/theory.md §9)."""

from __future__ import annotations

import argparse
from typing import Any

from ftpin import Arm, FtpinError
from ftpin.cli import options
from ftpin.cli.common import TASK_CHOICES, check_distinct_outputs, print_result
from ftpin.cli.execution_args import add_execution_args, execution_from_args
from ftpin.io import check_writable
from ftpin.motion import check_trajectory, read_trajectory

__all__ = ["register"]


def _arm_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "robot",
        metavar="ROBOT",
        type=options.nonempty("a URDF file or a robot name (see `ftpin robots`)"),
        help="a URDF file, or a known arm (see `ftpin robots`)",
    )
    p.add_argument("--tip", type=options.nonempty("a frame name"), help="tool frame")
    p.add_argument("--srdf", type=options.nonempty("an SRDF file"), help="SRDF of a URDF file")
    p.add_argument(
        "--task",
        type=options.nonempty(TASK_CHOICES),
        help=f"task rows of the tool path ({TASK_CHOICES}; default the arm's task)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin trajectory`` and its subcommands ``check`` and ``plan``."""
    p = sub.add_parser(
        "trajectory",
        help="failure-tolerant motion: check a joint trajectory, plan one",
        description="Does a motion survive a joint locking at any instant of it (check), and "
        "which motion of a redundant arm makes it survive (plan).",
    )
    tsub = p.add_subparsers(dest="trajectory_command", metavar="COMMAND")
    tsub.required = True
    c = tsub.add_parser(
        "check",
        help="survivable / not survivable / undecided for every failure set and instant",
        description="For every set of 1..f joints and every instant: lock the set there and "
        "try to track the rest of the tool path with the other joints within their limits. "
        "TRAJ is a CSV with the header t,<joint names> [s, rad | m], or .npy (S, 1+n) / .npz "
        "(t, q).",
    )
    _arm_args(c)
    c.add_argument("trajectory", metavar="TRAJ", help="the joint trajectory (.csv, .npy, .npz)")
    c.add_argument("--failures", type=int, default=1, choices=(1, 2), help="f (default 1)")
    c.add_argument(
        "--instants",
        type=options.count("MAX_TRAJECTORY_SAMPLES"),
        metavar="N",
        help="try failures at N instants spread over the samples (default every sample)",
    )
    c.add_argument(
        "--tol",
        type=options.positive_float(),
        default=1e-6,
        metavar="TOL",
        help="largest tracking error at a sample [m | rad] (default 1e-6)",
    )
    c.add_argument("--png", metavar="FILE", help="write the heat map (sets x instants) as PNG")
    c.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_execution_args(c)
    c.set_defaults(func=run_check)


def _load(args: argparse.Namespace) -> Arm:
    kwargs: dict[str, Any] = {"srdf": args.srdf} if args.srdf else {}
    return Arm.load(args.robot, args.tip, **kwargs)


def run_check(args: argparse.Namespace) -> int:
    """Run ``ftpin trajectory check``."""
    if args.png:
        if not args.png.lower().endswith(".png"):
            raise FtpinError(f"--png {args.png!r} must end in .png")
        check_distinct_outputs([args.png], [args.trajectory])
        check_writable(args.png, force=args.force)
    arm = _load(args)
    traj = read_trajectory(args.trajectory, arm)
    res = check_trajectory(
        arm,
        traj,
        task=args.task,
        failures=args.failures,
        instants=args.instants,
        tol=args.tol,
        progress=False if args.no_progress else None,
        **execution_from_args(args),
    )
    if args.png:
        res.plot(args.png, force=args.force)
    text = res.summary() + (f"\nwrote {args.png}" if args.png else "")
    return print_result(args, res.to_dict(), text)
