"""``ftpin dh``: a DH table file (csv/json/yaml) -> URDF + SRDF."""

from __future__ import annotations

import argparse

from ftpin.cli import options
from ftpin.cli.common import (
    TABLE_JSON_KEYS,
    add_output_args,
    add_table_args,
    check_outputs,
    emit_table,
)
from ftpin.io import read_table

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin dh``."""
    p = sub.add_parser(
        "dh",
        help="emit a DH table (csv/json/yaml) as URDF + SRDF",
        description="Read a DH table (csv: columns alpha,a,theta,d[,type,offset,mass,lower,"
        "upper], angles in degrees unless the header says alpha_rad/theta_rad; json/yaml: "
        "{angle_unit, rows, convention}) and emit it as URDF with an SRDF holding the nominal "
        "configuration (group_state 'nominal').",
    )
    p.add_argument(
        "table", type=options.nonempty("a DH table file"), help="DH table file (.csv, .json, .yaml)"
    )
    add_output_args(p, json_keys=TABLE_JSON_KEYS)
    add_table_args(p)
    p.add_argument(
        "--normalize-lengths",
        action="store_true",
        help="accept rows with a < 0 by rewriting them into the equivalent a >= 0 form",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin dh``."""
    check_outputs(args, inputs=(args.table,))
    table = read_table(args.table, normalize_lengths=args.normalize_lengths)
    return emit_table(table, args)
