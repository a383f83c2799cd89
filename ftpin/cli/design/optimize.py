"""``ftpin design optimize``: best worst-case fault tolerance where no equal design exists."""

from __future__ import annotations

import argparse

from ftpin.cli.common import (
    DESIGN_JSON_KEYS,
    add_design_args,
    add_output_args,
    add_restarts_arg,
    add_seed_arg,
    check_outputs,
    emit_design,
)
from ftpin.design import optimize_design

__all__ = ["register", "run"]


def register(dsub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin design optimize``."""
    p = dsub.add_parser(
        "optimize",
        help="maximise the worst-case relative manipulability (Grassmannian search)",
        description="Maximise min over all f-joint failure sets of the relative "
        "manipulability, over the null spaces of m x n Jacobians (seeded restarts, smooth "
        "soft-min then a minimax polish), report it next to the bound sqrt(C(r,f)/C(n,f)) and "
        "realise the result as an arm.",
    )
    add_design_args(
        p,
        n_required=True,
        n_help="number of joints",
        kind_help="position, orientation, spatial or planar",
        task_help="task rows, e.g. vx,vy,wz",
    )
    add_seed_arg(p, help="random seed (default 0)")
    add_restarts_arg(p, default=8, help="optimisation starts (default 8)")
    add_output_args(p, json_keys=DESIGN_JSON_KEYS)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin design optimize``."""
    check_outputs(args)
    design = optimize_design(
        args.m,
        args.n,
        args.failures,
        task=args.task,
        kind=args.kind,
        seed=args.seed,
        restarts=args.restarts,
    )
    return emit_design(design, args)
