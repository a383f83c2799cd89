"""``ftpin robots``: the example-robot-data arms that can be analysed by name."""

from __future__ import annotations

import argparse

from ftpin import BUILTIN_ROBOTS, EXAMPLE_ROBOTS
from ftpin.cli.common import print_json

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
    rows: list[dict[str, str | bool]] = [
        {
            "name": r.name,
            "tip": r.tip,
            "description": r.description,
            "urdf": str(r.urdf_path),
            "installed": r.urdf_path.is_file(),
        }
        for r in EXAMPLE_ROBOTS.values()
    ]
    rows += [
        {
            "name": b.name,
            "tip": b.tip,
            "description": b.description,
            "urdf": "(built in)",
            "installed": True,
        }
        for b in BUILTIN_ROBOTS.values()
    ]
    if args.json:
        print_json(rows)
        return 0
    width = max(len(str(r["name"])) for r in rows)
    for r in rows:
        flag = "" if r["installed"] else "  (not installed)"
        print(f"{r['name']:<{width}}  {r['description']}  [tip {r['tip']}]{flag}")
    return 0
