"""``ftpin trajectory check|plan``: does a motion survive a joint locking at any instant, and
which motion makes it survive (docs/theory.md §10)."""

from __future__ import annotations

import argparse
from typing import Any

from ftpin import Arm, FtpinError
from ftpin.cli import options
from ftpin.cli.common import (
    TASK_CHOICES,
    add_arm_source_args,
    check_outputs,
    load_arm,
    print_result,
    wrote,
)
from ftpin.cli.execution_args import add_execution_args, execution_from_args
from ftpin.cli.failure_physics import trajectory_jumps
from ftpin.io import configuration_from_degrees, read_configurations
from ftpin.motion import (
    MEASURES,
    ToolPath,
    TrajectoryError,
    check_trajectory,
    plan_trajectory,
    read_path,
    read_trajectory,
    safe_lock_angles,
    task_points,
)

__all__ = ["register", "run_safe_lock_angles"]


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
    add_arm_source_args(p)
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
    c.add_argument(
        "--jump",
        action="store_true",
        help="also the tool velocity jump of each set at each instant (joint rates by central "
        "differences of the samples) and the worst instant (docs/theory.md §9.4)",
    )
    c.add_argument("--png", metavar="FILE", help="write the heat map (sets x instants) as PNG")
    add_execution_args(c)
    c.set_defaults(func=run_check)
    p = tsub.add_parser(
        "plan",
        help="a motion along a tool path that maximises the worst-case fault tolerance",
        description="Track a tool path (CSV t,x,y[,z] [s, m], or a joint trajectory t,<joint "
        "names> whose tool path is taken with --task) and spend the redundancy on the "
        "worst-case fault tolerance (null-space gradient); compare with the pseudo-inverse "
        "motion from the same start. Writes the planned trajectory as the CSV `check` reads.",
    )
    _arm_args(p)
    p.add_argument("--path", required=True, metavar="PATH", help="the tool path (.csv)")
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--start-deg",
        nargs="+",
        metavar="Q",
        type=options.finite_float(),
        help="start configuration, degrees (metres for prismatic joints); default the "
        "trajectory's first sample, else the arm's reference",
    )
    g.add_argument("--start", metavar="FILE", help="start configuration file (one row, rad | m)")
    p.add_argument("--measure", choices=MEASURES, default="relative", help="default relative")
    p.add_argument("--failures", type=int, default=1, choices=(1, 2), help="f (default 1)")
    p.add_argument(
        "--rate",
        type=options.positive_float(),
        default=1.0,
        metavar="RAD_S",
        help="largest null-space joint rate [rad/s] (default 1)",
    )
    p.add_argument(
        "--instants",
        type=options.count("MAX_TRAJECTORY_SAMPLES"),
        default=50,
        metavar="N",
        help="instants at which both motions are checked (default 50)",
    )
    p.add_argument("-o", "--output", required=True, metavar="TRAJ.csv", help="planned trajectory")
    add_execution_args(p, progress=False)
    p.set_defaults(func=run_plan)


def run_check(args: argparse.Namespace) -> int:
    """Run ``ftpin trajectory check``."""
    check_outputs(args, endings={"--png": (args.png, ".png")}, inputs=(args.trajectory,))
    arm = load_arm(args)
    traj = read_trajectory(args.trajectory, arm)
    res = check_trajectory(
        arm,
        traj,
        task=args.task,
        failures=args.failures,
        instants=args.instants,
        tol=args.tol,
        **execution_from_args(args, progress=True),
    )
    if args.png:
        res.plot(args.png, force=args.force)
    data, lines = trajectory_jumps(arm, traj, res) if args.jump else ({}, [])
    text = "\n".join([res.summary(), *lines]) + wrote(args.png)
    return print_result(args, res.to_dict() | data, text)


def _path_and_start(arm: Arm, args: argparse.Namespace) -> tuple[ToolPath, Any]:
    """The tool path of ``--path`` (points, or a trajectory traced with ``--task``) and the
    start of ``--start`` / ``--start-deg``, else the trajectory's first sample (or ``None``)."""
    with open(args.path, encoding="utf-8", errors="replace") as fh:
        head = fh.readline(1000).strip().split(",")
    start = None
    if len(head) > 1 and head[1].strip() in arm.joint_names:
        traj = read_trajectory(args.path, arm)
        path = ToolPath.traced(arm, traj, args.task or arm.default_task)
        start = traj.q[0]
    else:
        if args.task:
            raise TrajectoryError(
                "a path of points has its task in its header (t,x,y[,z]); --task applies to a "
                "joint trajectory given as --path",
                source=args.path,
            )
        path = read_path(args.path)
    if args.start_deg:
        start = configuration_from_degrees(args.start_deg, arm.joint_types)
    elif args.start:
        rows = read_configurations(args.start, arm.n)
        if rows.shape[0] != 1:
            raise FtpinError(f"--start {args.start}: {rows.shape[0]} configurations; give one")
        start = rows[0]
    return path, start


def run_plan(args: argparse.Namespace) -> int:
    """Run ``ftpin trajectory plan``."""
    check_outputs(args, endings={"-o": (args.output, ".csv")}, inputs=(args.path, args.start))
    arm = load_arm(args)
    try:
        path, start = _path_and_start(arm, args)
    except OSError as exc:
        raise TrajectoryError(f"cannot read it ({exc.strerror or exc})", source=args.path) from None
    res = plan_trajectory(
        arm,
        path,
        start,
        measure=args.measure,
        failures=args.failures,
        rate=args.rate,
        instants=args.instants,
        **execution_from_args(args),
    )
    res.trajectory.save(args.output, force=args.force)
    data = {**res.to_dict(), "output": args.output}
    return print_result(args, data, res.summary() + wrote(args.output))


_NOT_WITH_LOCK_ANGLES = (
    "limits",
    "failure_probability",
    "npz",
    "starts",
    "polish",
    "workers",
    "scheduler",
)


def run_safe_lock_angles(arm: Arm, args: argparse.Namespace) -> int:
    """Run ``ftpin workspace ROBOT --safe-lock-angles POINTS`` (the workspace command's flag:
    its ``--task``, ``--failures``, ``--resolution`` (a box's spacing), ``--seed``, ``--png``,
    ``--json``, ``-o`` and ``--force``)."""
    given = [f"--{k.replace('_', '-')}" for k in _NOT_WITH_LOCK_ANGLES if getattr(args, k)]
    if args.method != "auto":
        given.append("--method")
    if args.robot2 is not None:  # ftpin workspace optimize ROBOT
        given.append("optimize")
    if given:
        raise FtpinError(f"--safe-lock-angles takes no {', '.join(given)}")
    points = task_points(arm, args.safe_lock_angles, task=args.task, resolution=args.resolution)
    res = safe_lock_angles(arm, points, failures=args.failures, seed=args.seed)
    if args.png:
        res.plot(args.png, force=args.force)
    text = res.summary() + wrote(args.png, args.output)
    return print_result(args, res.to_dict(), text, save=args.output)
