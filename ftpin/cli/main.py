"""Entry point of the ``ftpin`` command.

Each subcommand lives in its own module of :mod:`ftpin.cli` and defines
``register(subparsers)``, which adds its parser and sets ``func`` to a callable taking the
parsed arguments and returning an exit status. To add a subcommand, write the module and list
it in :data:`COMMANDS`.

Errors: any :class:`ftpin.errors.FtpinError` (bad input) is printed as one line,
``ftpin: error: ...``, and the exit status is 2, with no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence
from typing import TextIO

from ftpin.errors import FtpinError, FtpinWarning

__all__ = ["COMMANDS", "build_parser", "main"]

COMMANDS: tuple[str, ...] = (
    "ftpin.cli.analyze",
    "ftpin.cli.robots",
    "ftpin.cli.dh",
    "ftpin.cli.design",
    "ftpin.cli.view",
    "ftpin.cli.map",
    "ftpin.cli.workspace",
)
"""Modules that define a subcommand, in the order ``ftpin --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available subcommand registered."""
    from ftpin import __version__

    parser = argparse.ArgumentParser(
        prog="ftpin",
        description="Fault tolerance of robot arms to locked and free-swinging joint failures, "
        "and design of optimally fault-tolerant arms.",
    )
    parser.add_argument("--version", action="version", version=f"ftpin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in COMMANDS:
        importlib.import_module(module).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``ftpin`` command; returns the exit status (0 ok, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("always", FtpinWarning)
        warnings.showwarning = _show_warning
        return _run(args)


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    print(f"ftpin: warning: {message}", file=sys.stderr)


def _run(args: argparse.Namespace) -> int:
    try:
        status = args.func(args)
    except FtpinError as exc:
        print(f"ftpin: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ftpin: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print(
            "ftpin: error: out of memory (is the robot or the batch unreasonably large?)",
            file=sys.stderr,
        )
        return 2
    except BrokenPipeError:
        return 0
    return int(status or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
