"""Command-line option parsing: one-line usage errors and bounded option types.

:class:`Parser` is the ``argparse.ArgumentParser`` of every ftpin command: a usage error
(unknown option, missing argument, bad value) raises :class:`CommandLineError`, which
:func:`ftpin.cli.main.main` prints as one line, ``ftpin: error: ...``, with exit status 2 and
no usage block. The option types (:func:`count`, :func:`seed`, :func:`positive_float`,
:func:`finite_float`, :func:`nonempty`) check each value against its documented bound in
:mod:`ftpin.limits` while the command line is parsed, so a refused run does no work and
writes nothing.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from typing import NoReturn

from ftpin import limits
from ftpin.errors import CommandLineError

__all__ = [
    "CommandLineError",
    "Parser",
    "count",
    "finite_float",
    "integer",
    "nonempty",
    "positive_float",
    "seed",
]


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage errors raise :class:`CommandLineError` (one line)."""

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        """Parse as argparse does, then refuse values argparse lets through malformed.

        ``--option=--`` gives an option an empty list (argparse drops the ``--``), which
        would silently mean "no joints" for ``--lock``; it is refused like any other bad
        value.
        """
        for arg in args or ():
            if isinstance(arg, str) and arg.startswith("-") and arg.endswith("=--"):
                self.error(f"argument {arg[:-3]}: '--' is not a value")
        ns, rest = super().parse_known_args(args, namespace)
        for action in self._actions:
            repeatable = isinstance(action, argparse._AppendAction)
            if action.nargs is None and action.type and action.option_strings and not repeatable:
                if isinstance(getattr(ns, action.dest, None), list):
                    self.error(f"argument {action.option_strings[-1]}: expected one value")
        return ns, rest

    def error(self, message: str) -> NoReturn:
        """Raise :class:`CommandLineError` naming the command and pointing at its ``--help``."""
        text = " ".join(message.split())
        if text.startswith("argument "):  # "argument --samples: ..." -> "--samples: ..."
            text = text[len("argument ") :]
        if "ftpin.limits." not in text:
            text += f" (see `{self.prog} --help`)"
        raise CommandLineError(text, prog=self.prog)


def _number(text: str) -> float:
    if len(text) > 100:
        raise argparse.ArgumentTypeError(f"{text[:20]!r}... is not a number")
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def _integer(text: str) -> int:
    t = text.strip()
    if len(t) > 100:
        raise argparse.ArgumentTypeError(f"{t[:20]!r}... is not an integer")
    try:
        return int(t)
    except ValueError:
        pass
    value = _number(t)  # 1e6 is accepted as 1000000
    if not value.is_integer():
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer")
    return int(value)


def count(limit: str, *, minimum: int = 1, unit: str = "", hint: str = "") -> Callable[[str], int]:
    """An option type: an integer in ``minimum..ftpin.limits.<limit>``.

    Integral floats such as ``1e6`` are accepted. A value over the bound is refused with the
    :func:`ftpin.limits.limit_error` message (the limit, the value, ``hint`` on raising it).
    """
    bound = getattr(limits, limit)

    def parse(text: str) -> int:
        value = _integer(text)
        if value < minimum:
            what = "a positive integer" if minimum == 1 else "an integer"
            raise argparse.ArgumentTypeError(f"must be {what} in {minimum}..{bound}; got {text}")
        if value > bound:
            raise argparse.ArgumentTypeError(
                str(limits.limit_error("the value", value, limit, unit=unit, hint=hint))
            )
        return value

    return parse


def integer() -> Callable[[str], int]:
    """An option type: an integer (``1e3`` accepted); its range is checked where it is used."""
    return _integer


def seed() -> Callable[[str], int]:
    """An option type: a random seed, an integer in ``0..ftpin.limits.MAX_SEED``."""
    return count("MAX_SEED", minimum=0)


def finite_float() -> Callable[[str], float]:
    """An option type: a finite number."""
    return _number


def positive_float(
    limit: str | None = None, *, unit: str = "", hint: str = ""
) -> Callable[[str], float]:
    """An option type: a finite number > 0, and at most ``ftpin.limits.<limit>`` if given."""

    def parse(text: str) -> float:
        value = _number(text)
        if value <= 0:
            raise argparse.ArgumentTypeError(f"must be a number > 0; got {text}")
        if limit is not None and value > getattr(limits, limit):
            raise argparse.ArgumentTypeError(
                str(limits.limit_error("the value", f"{value:g}", limit, unit=unit, hint=hint))
            )
        return value

    return parse


def nonempty(what: str) -> Callable[[str], str]:
    """An option type: a string that is not empty or blank (``what`` says what is valid)."""

    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f"empty; give {what}")
        return text

    return parse
