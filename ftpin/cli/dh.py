"""``ftpin dh``: a DH table file (csv/json/yaml) -> URDF + SRDF."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path
from typing import Any

from ftpin import DHTable
from ftpin.cli.common import print_json
from ftpin.io.tables import read_table
from ftpin.io.urdf.emit import DEFAULT_DENSITY, from_dh, srdf_from_dh, write_documents

__all__ = ["add_emit_args", "emit_and_report", "register", "run"]


def add_emit_args(p: argparse.ArgumentParser) -> None:
    """Options shared by the commands that emit a URDF (``-o``, ``--force``, ``--json``, ...)."""
    p.add_argument(
        "-o",
        "--output",
        metavar="URDF",
        default=None,
        help="write the URDF here and the SRDF (group_state 'nominal') next to it as "
        "<stem>.srdf; without it nothing is written",
    )
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.add_argument(
        "--json",
        action="store_true",
        help="print {convention, angle_unit, rows (rad, m), q_nominal, urdf, srdf, task, "
        "...} as JSON",
    )
    p.add_argument("--name", default=None, help="robot name (default: the table's)")
    p.add_argument(
        "--density",
        type=float,
        default=DEFAULT_DENSITY,
        metavar="KG_M3",
        help=f"density of the link primitives when the table has no masses "
        f"(default {DEFAULT_DENSITY:g} kg/m^3)",
    )
    p.add_argument(
        "--link-radius",
        type=float,
        default=None,
        metavar="M",
        help="radius of the link rods [m] (default 4%% of the largest length)",
    )


def emit_and_report(
    table: DHTable,
    args: argparse.Namespace,
    *,
    task: str = "spatial",
    extra: dict[str, Any] | None = None,
) -> int:
    """Emit ``table`` as the options ask and print the result (text or JSON)."""
    kwargs: dict[str, Any] = {"density": args.density, "link_radius": args.link_radius}
    if args.name:
        kwargs["name"] = args.name
    urdf_xml = from_dh(table, **kwargs)
    srdf_xml = srdf_from_dh(table, name=args.name or None, task=task)
    paths: tuple[Path, Path | None] | None = None
    if args.output is not None:
        paths = write_documents(args.output, urdf_xml, srdf_xml, force=args.force)
    if args.json:
        out: dict[str, Any] = {
            "convention": table.convention,
            "angle_unit": "rad",
            "name": args.name or table.name,
            "rows": table.rows(),
            "q_nominal": [float(x) for x in table.q_nominal],
            "base": [list(r) for r in table.base],
            "tool": [list(r) for r in table.tool],
            "task": task,
            "jacobian": table.jacobian().tolist(),
            "urdf": urdf_xml,
            "srdf": srdf_xml,
            "urdf_path": str(paths[0]) if paths else None,
            "srdf_path": str(paths[1]) if paths and paths[1] else None,
        }
        out.update(extra or {})
        print_json(out)
        return 0
    print(table)
    if paths is not None:
        print(f"wrote {paths[0]}" + (f" and {paths[1]}" if paths[1] else ""))
    else:
        print("(nothing written; pass -o ARM.urdf to write the URDF and SRDF)")
    return 0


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
    p.add_argument("table", help="DH table file (.csv, .json, .yaml)")
    add_emit_args(p)
    p.add_argument(
        "--normalize-lengths",
        action="store_true",
        help="accept rows with a < 0 by rewriting them into the equivalent a >= 0 form",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin dh``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            table = read_table(args.table, normalize_lengths=args.normalize_lengths)
            return emit_and_report(table, args)
        finally:
            for w in caught:
                print(f"ftpin: warning: {w.message}", file=sys.stderr)
