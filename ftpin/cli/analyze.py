"""``ftpin analyze``: fault-tolerance indices of an arm at a configuration."""

from __future__ import annotations

import argparse
import sys
import warnings

from ftpin.analysis.analyze import analyze
from ftpin.cli.common import add_robot_args, configuration_from_args, load_arm, print_json

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin analyze``."""
    p = sub.add_parser(
        "analyze",
        help="fault-tolerance indices of an arm at a configuration",
        description="Kinematic and dynamic fault-tolerance indices of an arm: manipulability, "
        "relative manipulability of every locked-joint set up to f failures, the worst case and "
        "its bound, and dynamic indices for locked, free-swinging and mixed failures.",
    )
    add_robot_args(p)
    p.add_argument(
        "--failures",
        "-f",
        type=int,
        default=None,
        metavar="F",
        help="largest number of simultaneous failures (default min(2, n - m))",
    )
    p.add_argument(
        "--lock",
        nargs="+",
        default=[],
        metavar="JOINT",
        help="joints of a named scenario that are locked",
    )
    p.add_argument(
        "--free",
        nargs="+",
        default=[],
        metavar="JOINT",
        help="joints of a named scenario that swing free",
    )
    p.add_argument("--no-dynamics", action="store_true", help="skip the dynamic indices")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin analyze``."""
    arm = load_arm(args)
    q = configuration_from_args(arm, args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        report = analyze(
            arm,
            q,
            task=args.task or arm.default_task,
            failures=args.failures,
            locked=args.lock,
            free=args.free,
            dynamics=False if args.no_dynamics else None,
        )
    for w in caught:
        print(f"ftpin: warning: {w.message}", file=sys.stderr)
    if args.json:
        print_json(report.to_dict())
    else:
        print(report.to_text())
    return 0
