"""``ftpin design equal-ft``: equally fault-tolerant arms where they exist, else why not."""

from __future__ import annotations

import argparse
from typing import Any

from ftpin import DesignError, Task
from ftpin.cli import options
from ftpin.cli.common import (
    DESIGN_JSON_KEYS,
    add_design_args,
    add_output_args,
    add_restarts_arg,
    add_seed_arg,
    check_outputs,
    emit_design,
    print_result,
)
from ftpin.design import equal_ft_design, equal_ft_existence, equal_ft_summary

__all__ = ["register", "run"]


def register(dsub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin design equal-ft``."""
    p = dsub.add_parser(
        "equal-ft",
        help="equally fault-tolerant arm for a task dimension, or why none exists",
        description="Design an m-dimensional task arm whose every relative manipulability "
        "for f failures equals the bound sqrt(C(r,f)/C(n,f)) (the dissertation, ch. 5; "
        "docs/theory.md §4), or explain why no such Jacobian exists. Known designs: m=3 n=6 "
        "(the dissertation's pentagon), m=5 n=10 "
        "(Paley conference matrix, task vx,vy,vz,wx,wy), m=6 n=16 (Clebsch graph: no "
        "all-revolute arm found; realised with 4 prismatic + 12 revolute joints).",
    )
    add_design_args(
        p,
        n_required=False,
        n_help="number of joints (default: the smallest n that works)",
        kind_help="position, orientation, spatial or planar (sets the task)",
        task_help="task rows, e.g. vx,vy,vz,wx,wy",
    )
    p.add_argument(
        "--moments",
        choices=("unit", "zero"),
        default="unit",
        help="orientation designs: axes 1 m from the tool point (unit) or through "
        "it (zero, a spherical wrist)",
    )
    p.add_argument(
        "--joint-types",
        type=options.nonempty("auto, revolute, or one letter R/P per joint"),
        default="auto",
        metavar="auto|revolute|RP..",
        help="auto (default: revolute, else revolute + prismatic), revolute, or one letter "
        "R/P per joint",
    )
    add_seed_arg(p, help="random seed of the realisation search (default 0)")
    add_restarts_arg(
        p, default=10, help="starts of the realisation search per joint-type pattern (default 10)"
    )
    add_output_args(p, json_keys=DESIGN_JSON_KEYS)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin design equal-ft``."""
    check_outputs(args)
    m, n, f = args.m, args.n, args.failures
    if args.task is not None and args.kind is not None:
        raise DesignError("give either --task or --kind, not both")
    kinds = ("position", "orientation", "spatial", "planar")
    if args.kind is not None and args.kind.strip().lower() not in kinds:
        raise DesignError(f"unknown kind {args.kind!r}; valid kinds: {', '.join(kinds)}")
    if args.task is not None or args.kind is not None:  # also when no design exists
        t = Task.parse(args.task if args.task is not None else args.kind.strip().lower())
        if len(t.rows) != m:
            rows = ", ".join(t.rows)
            raise DesignError(f"task {t.name!r} has {len(t.rows)} rows ({rows}) but --m is {m}")
    if n is None:
        summary = equal_ft_summary(m, f)
        if not summary.exists:
            if args.output is not None:
                raise DesignError(
                    summary.reason + " Nothing to write; use 'ftpin design "
                    "optimize' for the best worst case."
                )
            return _answer(
                summary.to_dict() | {"n": None, "reason": summary.reason}, args, summary.text()
            )
    else:
        ex = equal_ft_existence(m, n, f)
        if not ex.exists:
            if args.output is not None:
                raise DesignError(
                    ex.reason + " Nothing to write; use 'ftpin design optimize' "
                    "for the best worst case."
                )
            return _answer(ex.to_dict(), args, ex.text())
    design = equal_ft_design(
        m,
        n,
        f,
        task=args.task,
        kind=args.kind,
        moments=args.moments,
        joint_types=args.joint_types,
        seed=args.seed,
        restarts=args.restarts,
    )
    return emit_design(design, args)


def _answer(data: dict[str, Any], args: argparse.Namespace, text: str) -> int:
    base = {
        "exists": data.get("exists"),
        "reason": data.get("reason"),
        "m": args.m,
        "n": data.get("n"),
        "f": args.failures,
        "task": None,
        "jacobian": None,
        "value": None,
        "bound": data.get("bound"),
        "q_nominal": None,
        "urdf": None,
        "srdf": None,
    }
    return print_result(args, base | {"existence": data}, text)
