"""``ftpin design ...``: the design subcommands.

Each design subcommand lives in its own module of this package and defines
``register(subparsers)`` for the ``design`` group; list it in :data:`DESIGN_COMMANDS`.
"""

from __future__ import annotations

import argparse
import importlib

__all__ = ["DESIGN_COMMANDS", "register"]

DESIGN_COMMANDS: tuple[str, ...] = (
    "ftpin.cli.design.from_jacobian",
    "ftpin.cli.design.equal_ft",
    "ftpin.cli.design.wrist",
    "ftpin.cli.design.optimize",
    "ftpin.cli.design.family",
)


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin design`` and its subcommands."""
    p = sub.add_parser(
        "design",
        help="design optimally fault-tolerant arms",
        description="Design optimally fault-tolerant arms and emit them as URDF.",
    )
    dsub = p.add_subparsers(dest="design_command", metavar="DESIGN_COMMAND")
    dsub.required = True
    for module in DESIGN_COMMANDS:
        importlib.import_module(module).register(dsub)
