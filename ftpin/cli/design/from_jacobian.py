"""``ftpin design from-jacobian``: a design Jacobian file -> DH table -> URDF + SRDF."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ftpin import FtpinError
from ftpin.cli import options
from ftpin.cli.common import (
    TABLE_JSON_KEYS,
    add_output_args,
    add_table_args,
    check_outputs,
    emit_table,
)
from ftpin.design import KINDS, LINE_TOL, synthesize
from ftpin.io import TABLE_SUFFIXES, read_jacobian, write_table

__all__ = ["register", "run"]


def register(dsub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin design from-jacobian`` to the design group."""
    p = dsub.add_parser(
        "from-jacobian",
        help="synthesise a DH table and URDF from a design Jacobian",
        description='Read a design Jacobian (.json nested list or {"jacobian": ...}, .npy, '
        ".csv): 6 x n spatial (rows vx vy vz wx wy wz, tool point as origin), or 3 x n with "
        "--kind position|orientation. Columns are read as joint lines (Plücker coordinates); "
        "rounded input within --tol is projected onto the nearest lines. Emits a URDF whose "
        "tool Jacobian (LOCAL_WORLD_ALIGNED) at the nominal configuration is the design.",
    )
    p.add_argument(
        "jacobian",
        type=options.nonempty("a Jacobian file"),
        help="design Jacobian file (.json, .npy, .csv)",
    )
    p.add_argument(
        "--kind",
        choices=tuple(KINDS),
        default="spatial",
        help="what the rows are (default spatial: 6 rows)",
    )
    p.add_argument(
        "--complement",
        type=options.nonempty("wrist, unit or a Jacobian file"),
        default=None,
        metavar="MODE|FILE",
        help="completion of a 3 x n design: 'wrist' (orientation default: axes "
        "through the tool point), 'unit' (unit moments / default unit axes), or a "
        "Jacobian-format file with the 3 x n other block",
    )
    p.add_argument(
        "--joint-types",
        type=options.nonempty("joint types, one letter R/P per joint"),
        default=None,
        metavar="RP..",
        help="joint types, one letter per column (default: detected)",
    )
    p.add_argument(
        "--tol",
        type=options.positive_float(),
        default=LINE_TOL,
        help=f"largest accepted distance of a column from a joint line (default {LINE_TOL:g})",
    )
    p.add_argument(
        "--allow-singular",
        action="store_true",
        help="emit a rank-deficient design anyway (with a warning)",
    )
    p.add_argument(
        "--origin",
        choices=("tool", "base"),
        default="tool",
        help="world origin: the tool point at the nominal configuration (the design "
        "frame, default) or frame 0; the orientation, hence the Jacobian, is the same",
    )
    p.add_argument(
        "--save-table",
        type=options.nonempty("a file name"),
        default=None,
        metavar="FILE",
        help="also write the DH table (.csv, .json, .yaml)",
    )
    add_output_args(p, json_keys=TABLE_JSON_KEYS)
    add_table_args(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin design from-jacobian``."""
    J = read_jacobian(args.jacobian)
    complement: Any = args.complement
    named = complement is not None and complement.strip().lower() not in ("wrist", "unit")
    # refuse bad outputs before any work, so a refused run writes nothing
    if args.save_table and Path(args.save_table).suffix.lower() not in TABLE_SUFFIXES:
        raise FtpinError(
            f"--save-table {args.save_table}: unknown DH table format "
            f"{Path(args.save_table).suffix or '(no suffix)'!r}; use {', '.join(TABLE_SUFFIXES)}"
        )
    check_outputs(args, args.save_table, inputs=(args.jacobian, complement if named else None))
    if named:
        complement = read_jacobian(complement)
    s = synthesize(
        J,
        kind=args.kind,
        complement=complement,
        joint_types=args.joint_types,
        tol=args.tol,
        allow_singular=args.allow_singular,
        origin=args.origin,
        name=args.name or "ftpin_arm",
    )
    extra = {
        "projection": s.max_projection,
        "rank": s.rank,
        "singular": s.singular,
        "jacobian": s.jacobian.tolist(),
        "task_rows": list(s.task_rows),
    }
    status = emit_table(s.table, args, task=s.kind, extra=extra)
    if args.save_table:
        write_table(s.table, args.save_table, force=args.force)
    return status
