"""``ftpin design wrist``: the optimally fault-tolerant spherical wrist.

The dissertation, ch. 7; docs/theory.md §6.
"""

from __future__ import annotations

import argparse

from ftpin import FtpinError
from ftpin.cli import options
from ftpin.cli.common import DESIGN_JSON_KEYS, add_output_args, check_outputs, emit_design
from ftpin.design import wrist_design

__all__ = ["register", "run"]


def register(dsub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin design wrist``."""
    p = dsub.add_parser(
        "wrist",
        help="optimally fault-tolerant 4-joint (or 6-joint) spherical wrist",
        description="The 3 x 4 orientational wrist Jacobian (7.11) with twist alpha and "
        "rotation beta: every single-failure relative manipulability 1/2. alpha or beta a "
        "multiple of 180 deg is singular and refused. --joints 6 gives (7.19).",
    )
    p.add_argument(
        "--alpha",
        type=options.finite_float(),
        default=None,
        help="twist alpha [deg] (default 120)",
    )
    p.add_argument(
        "--beta",
        type=options.finite_float(),
        default=None,
        help="rotation beta [deg] (default 120)",
    )
    p.add_argument(
        "--isotropic",
        action="store_true",
        help="use the isotropic wrist (alpha = 109.47, beta = 90 deg; max w)",
    )
    p.add_argument(
        "--joints",
        type=int,
        choices=(4, 6),
        default=4,
        help="4 (7.11) or 6 ((7.19), equally fault tolerant to two failures)",
    )
    add_output_args(p, json_keys=DESIGN_JSON_KEYS)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin design wrist``."""
    given = [o for o, v in (("--alpha", args.alpha), ("--beta", args.beta)) if v is not None]
    if given and (args.isotropic or args.joints == 6):
        fixed = "--isotropic" if args.isotropic else "--joints 6"
        raise FtpinError(f"{' and '.join(given)} cannot be combined with {fixed}, which fixes them")
    if args.isotropic and args.joints == 6:
        raise FtpinError("--isotropic picks the angles of the 4-joint wrist; not with --joints 6")
    check_outputs(args)
    alpha = 120.0 if args.alpha is None else args.alpha
    beta = 120.0 if args.beta is None else args.beta
    design, extra = wrist_design(
        alpha, beta, degrees=True, joints=args.joints, isotropic=args.isotropic
    )
    return emit_design(design, args, extra)
