"""``--workers N`` / ``--scheduler ADDRESS``: where a subcommand's heavy sweep runs.

One helper for every subcommand with a sweep (``analyze --samples``, ``map``, ...): the two
options, and the keyword arguments (``workers=``, ``scheduler=``) that the library functions
take and hand to :func:`ftpin.execution.resolve_execution`. Without either option the sweep
runs in the ftpin process and Dask is not imported.
"""

from __future__ import annotations

import argparse
from typing import Any

from ftpin.cli import options
from ftpin.execution import ExecutionError

__all__ = ["add_execution_args", "execution_from_args", "uses_dask"]


def add_execution_args(p: argparse.ArgumentParser | Any, *, progress: bool = True) -> None:
    """Add ``--no-progress`` (with ``progress``), ``--workers N`` and ``--scheduler ADDRESS``
    to a parser (or an argument group)."""
    if progress:
        p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--workers",
        type=options.integer(),  # its range (1..cores x 4) is checked by resolve_execution
        default=None,
        metavar="N",
        help="run the chunks on a local Dask cluster of N worker processes "
        "(needs ftpin[distributed]; same numbers as in-process)",
    )
    p.add_argument(
        "--scheduler",
        type=options.nonempty("a scheduler address such as tcp://HOST:8786"),
        default=None,
        metavar="ADDRESS",
        help="run the chunks on the Dask cluster whose scheduler is at ADDRESS "
        "(tcp://HOST:PORT); its workers need ftpin installed",
    )


def uses_dask(args: argparse.Namespace) -> bool:
    """Whether ``--workers`` or ``--scheduler`` was given."""
    return (
        getattr(args, "workers", None) is not None or getattr(args, "scheduler", None) is not None
    )


def execution_from_args(args: argparse.Namespace, *, progress: bool = False) -> dict[str, Any]:
    """The keyword arguments ``workers=`` and ``scheduler=`` of the parsed options, and
    ``progress=`` (``False`` with ``--no-progress``, else ``None``: the default bar) with
    ``progress``.

    Raises:
        ExecutionError: Both options given (the rest is checked where the sweep starts).
    """
    workers = getattr(args, "workers", None)
    scheduler = getattr(args, "scheduler", None)
    if workers is not None and scheduler is not None:
        raise ExecutionError("give either --workers N or --scheduler ADDRESS, not both")
    where = {"workers": workers, "scheduler": scheduler}
    return where | ({"progress": False if args.no_progress else None} if progress else {})
