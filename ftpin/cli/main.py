"""Entry point of the ``ftpin`` command.

Each subcommand lives in its own module of :mod:`ftpin.cli` and defines
``register(subparsers)``, which adds its parser and sets ``func`` to a callable taking the
parsed arguments and returning an exit status. To add a subcommand, write the module and list
it in :data:`COMMANDS`.

Errors: any :class:`ftpin.errors.FtpinError` (bad input) is printed as one line,
``ftpin: error: ...``, and the exit status is 2, with no traceback. ``ftpin`` with no command
prints the help on stderr and exits 2 (argparse's status for a missing required subcommand).

Warnings: ftpin's warnings (:class:`ftpin.errors.FtpinWarning`, and any other warning meant
for the user, e.g. numpy's ``RuntimeWarning``) are printed here, and only here, as
``ftpin: warning: ...`` on stderr, each distinct message once per run; the subcommands do not
catch warnings themselves. Warnings for developers (deprecations) keep Python's handling.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence
from typing import TextIO

from ftpin import FtpinError, FtpinWarning, __version__
from ftpin.cli.common import NOTES
from ftpin.cli.options import Parser

__all__ = ["COMMANDS", "build_parser", "main"]

COMMANDS: tuple[str, ...] = (
    "ftpin.cli.analyze",
    "ftpin.cli.robots",
    "ftpin.cli.dh",
    "ftpin.cli.design",
    "ftpin.cli.view",
    "ftpin.cli.map",
    "ftpin.cli.workspace",
    "ftpin.cli.trajectory",
)
"""Modules that define a subcommand, in the order ``ftpin --help`` lists them."""


_FOR_DEVELOPERS = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)
"""Warning categories shown the Python way (by default they are not shown at all)."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available subcommand registered."""
    parser = Parser(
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
    NOTES.clear()
    args_list = list(sys.argv[1:] if argv is None else argv)
    if not args_list:
        parser.print_help(sys.stderr)
        return 2
    shown: set[str] = set()
    python_show = warnings.showwarning

    def show_warning(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        if issubclass(category, _FOR_DEVELOPERS):
            python_show(message, category, filename, lineno, file, line)
            return
        text = " ".join(str(message).split())
        if text not in shown:
            shown.add(text)
            print(f"ftpin: warning: {text}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("always", FtpinWarning)
        warnings.showwarning = show_warning
        return _run(parser, args_list)


def _run(parser: argparse.ArgumentParser, argv: list[str]) -> int:
    try:
        args = parser.parse_args(argv)
        status = args.func(args)
    except FtpinError as exc:
        text = " ".join(str(exc).split())  # one line, whatever the message holds
        if len(text) > 1000:
            text = text[:997] + "..."
        print(f"ftpin: error: {text}", file=sys.stderr)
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
    if not status:
        for note in NOTES:  # what ftpin chose, said once the command has succeeded
            print(note, file=sys.stderr)
    return int(status or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
