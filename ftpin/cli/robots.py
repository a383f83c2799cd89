"""``ftpin robots``: the example-robot-data arms that can be analysed by name."""

from __future__ import annotations

import argparse
from typing import Any

from ftpin import BUILTIN_ROBOTS, EXAMPLE_ROBOTS
from ftpin.cli.common import print_result

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin robots``."""
    p = sub.add_parser(
        "robots",
        help="list the arms known by name (example-robot-data and built in)",
        description="List the example-robot-data arms ftpin can analyse by name.",
    )
    p.add_argument("--json", action="store_true", help="print as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin robots``."""
    known: list[tuple[Any, str, bool]] = [
        (r, str(r.urdf_path), r.urdf_path.is_file()) for r in EXAMPLE_ROBOTS.values()
    ]
    known += [(b, "(built in)", True) for b in BUILTIN_ROBOTS.values()]
    rows = [
        {"name": r.name, "tip": r.tip, "description": r.description}
        | {"urdf": urdf, "installed": installed}
        for r, urdf, installed in known
    ]
    width = max(len(str(r["name"])) for r in rows)
    text = "\n".join(
        f"{r['name']:<{width}}  {r['description']}  [tip {r['tip']}]"
        + ("" if r["installed"] else "  (not installed)")
        for r in rows
    )
    return print_result(args, rows, text)
