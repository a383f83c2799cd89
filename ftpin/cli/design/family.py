"""``ftpin design family``: distinct structures among a design's column permutations/flips."""

from __future__ import annotations

import argparse
from pathlib import Path

from ftpin import Arm, DesignError
from ftpin.cli import options
from ftpin.cli.common import add_seed_arg, print_json
from ftpin.design import complete_jacobian, structure_family
from ftpin.io import read_jacobian

__all__ = ["register", "run"]


def register(dsub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin design family``."""
    p = dsub.add_parser(
        "family",
        help="group column permutations and sign flips of a design into manipulator structures",
        description='Read a design Jacobian (.json nested list or {"jacobian": ...} such as '
        "the --json output of the design commands, .npy, .csv) or a URDF (its spatial Jacobian "
        "at the nominal configuration): 6 x n joint lines, or 3 x n with --kind. Every column "
        "permutation and sign flip is grouped by its DH link parameters (|alpha|, a) up to "
        "the sign-flip rule (the dissertation, sec. 5.4; docs/theory.md §5).",
    )
    p.add_argument(
        "jacobian",
        type=options.nonempty("a Jacobian file or a URDF"),
        help="design Jacobian file (.json, .npy, .csv) or a .urdf",
    )
    p.add_argument(
        "--kind",
        choices=("spatial", "position", "orientation"),
        default=None,
        help="what the rows of a 3 x n design are (completed with the default "
        "complement of 'ftpin design from-jacobian')",
    )
    p.add_argument(
        "--decimals",
        type=options.integer(),
        default=6,
        help="compare parameters rounded to this many decimals (default 6)",
    )
    p.add_argument(
        "--limit",
        type=options.count("MAX_FAMILY_GROUPS", unit="structures"),
        default=10,
        help="return (and print) at most this many structures, the most frequent (default 10)",
    )
    p.add_argument(
        "--method",
        choices=("auto", "enumerate", "sample"),
        default="auto",
        help="enumerate every permutation (up to 9! of them) or sample them; auto (default): "
        "enumerate when n! <= 9!, else sample",
    )
    p.add_argument(
        "--samples",
        type=options.count("MAX_FAMILY_SAMPLES", unit="permutations"),
        default=None,
        help="permutations to sample when sampling (default: the API's default)",
    )
    add_seed_arg(
        p, help="random seed of the sample (default 0; the same seed gives the same structures)"
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin design family``."""
    path = Path(args.jacobian)
    if path.suffix.lower() == ".urdf":
        arm = Arm.from_urdf(path)
        J = arm.jacobian(arm.q_ref)  # the arm's joint lines at its nominal configuration
    else:
        J = read_jacobian(path)
    if args.kind in ("position", "orientation"):
        if J.shape[0] != 3:
            raise DesignError(f"--kind {args.kind} needs a 3 x n design; got {J.shape}")
        J = complete_jacobian(J, args.kind, complement="unit")
    elif J.shape[0] == 3:
        raise DesignError("a 3 x n design needs --kind position or --kind orientation")
    if args.decimals < 0 or args.decimals > 12:
        raise DesignError(f"--decimals must be 0..12; got {args.decimals}")
    result = structure_family(
        J,
        decimals=args.decimals,
        limit=args.limit,
        method=args.method,
        samples=args.samples,
        seed=args.seed,
    )
    if args.json:
        print_json(result.to_dict())
    else:
        print(result.text(limit=args.limit))
    return 0
