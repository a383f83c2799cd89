"""Shared argument checks: numbers as arrays, integers in a range or under a documented limit.

These sit at the bottom of the layers (they import only :mod:`ftpin.errors` and numpy) so that
every module can refuse a bad argument with one message. Each takes the error class to raise,
so a design routine raises :class:`~ftpin.errors.DesignError` and an analysis routine its own
subclass of :class:`~ftpin.errors.FtpinError`.
"""

from __future__ import annotations

import math
import reprlib

import numpy as np
from numpy.typing import NDArray

from ftpin import limits
from ftpin.errors import DesignError, FtpinError

__all__ = [
    "check_int",
    "check_robot_name",
    "float_array",
    "is_real",
    "permutation_and_signs",
    "positive_float",
]


def float_array(
    value: object, what: str, *, error: type[FtpinError] = DesignError
) -> NDArray[np.float64]:
    """``value`` as a float array.

    Args:
        value: Anything :func:`numpy.asarray` turns into a regular array of real numbers.
        what: What the value is, for the message (e.g. ``"the Jacobian"``).
        error: The :class:`~ftpin.errors.FtpinError` subclass to raise.

    Raises:
        error: ``value`` is not a regular array of real numbers (ragged, strings, complex
            numbers with a non-zero imaginary part, ...).
    """
    try:
        arr = np.asarray(value)
        if np.iscomplexobj(arr):
            if np.any(np.imag(arr) != 0):
                raise TypeError("complex")
            arr = np.real(arr)
        return np.asarray(arr, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise error(
            f"{what} must be numbers (a regular array of real numbers); got {value!r:.120}"
        ) from None


def is_real(value: object) -> bool:
    """A real number (bool excluded): a Python or numpy int or float."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def positive_float(
    value: object, what: str, *, zero: bool = False, error: type[FtpinError] = DesignError
) -> float:
    """``value`` as a float, checked to be finite and > 0 (>= 0 with ``zero=True``).

    Raises:
        error: ``value`` is not a real number, not finite, or not positive.
    """
    if is_real(value):
        v = float(value)  # type: ignore[arg-type]
        if math.isfinite(v) and (v > 0 or (zero and v == 0)):
            return v
    kind = "a non-negative" if zero else "a positive"
    raise error(f"{what} must be {kind} finite number, got {value!r:.80}")


def check_int(
    value: object,
    what: str,
    minimum: int,
    *,
    maximum: int | None = None,
    limit: str | None = None,
    unit: str = "",
    error: type[FtpinError] = DesignError,
) -> int:
    """``value`` as a Python int, checked to lie in [minimum, maximum].

    Booleans are refused (``True`` is not a count); numpy integers are accepted.

    Args:
        value: The value to check.
        what: What the value is, for the message (e.g. ``"number of joints n"``).
        minimum: Smallest valid value.
        maximum: Largest valid value, or None for no bound here.
        limit: Name of a documented bound in :mod:`ftpin.limits` (e.g. ``"MAX_RESTARTS"``);
            a larger value raises :class:`ftpin.limits.LimitError` naming it.
        unit: Unit of the value for the limit's message (e.g. ``"starts"``).
        error: The :class:`~ftpin.errors.FtpinError` subclass to raise.

    Raises:
        error: ``value`` is not an integer or lies outside [minimum, maximum].
        ftpin.limits.LimitError: ``value`` exceeds ``ftpin.limits.<limit>``.
    """
    valid = f"an integer >= {minimum}" if maximum is None else f"an integer {minimum}..{maximum}"
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise error(f"{what} must be {valid}; got {value!r:.80}")
    v = int(value)
    if v < minimum or (maximum is not None and v > maximum):
        raise error(f"{what} must be {valid}; got {_shown(v)}")
    if limit is not None and v > getattr(limits, limit):
        raise limits.limit_error(what, _shown(v), limit, unit=unit)
    return v


def permutation_and_signs(
    perm: object,
    signs: object,
    n: int,
    *,
    what: str = "perm",
    error: type[FtpinError] = DesignError,
) -> tuple[NDArray[np.int_], NDArray[np.float64]]:
    """``perm`` and ``signs`` of a column permutation with sign flips of n joints, as arrays.

    Args:
        perm: A permutation of 0..n-1.
        signs: n values, each +1 or -1; ``None`` means all +1.
        n: Number of joints (columns of a Jacobian, rows of its null space).
        what: The permutation's name, for the message.
        error: The :class:`~ftpin.errors.FtpinError` subclass to raise.

    Returns:
        ``(p, s)``: the permutation as an integer array and the signs as a float array.

    Raises:
        error: ``perm`` is not a permutation of 0..n-1, or ``signs`` not n values of +-1.
    """
    p = np.asarray(perm, dtype=object)
    try:
        ok = p.shape == (n,) and sorted(p.tolist()) == list(range(n))
    except TypeError:  # entries that do not compare with integers
        ok = False
    if not ok:
        raise error(f"{what} must be a permutation of 0..{n - 1}; got {reprlib.repr(perm)}")
    try:
        s = np.ones(n) if signs is None else np.asarray(signs, dtype=float)
    except (TypeError, ValueError):
        s = np.zeros(0)
    if s.shape != (n,) or not np.all(np.abs(s) == 1):
        raise error(f"signs must be {n} values, each +1 or -1; got {reprlib.repr(signs)}")
    return p.astype(int), s


def _shown(v: int) -> str:
    """``v`` for a message: its digits, or its size when it has more than 30 digits (Python
    refuses to print integers of over 4300 digits)."""
    if abs(v) < 10**30:
        return str(v)
    return f"an integer of about {int(abs(v).bit_length() * 0.30103) + 1} digits"


def check_robot_name(name: object) -> str:
    """``name`` checked to be usable as a robot name in the emitted URDF and SRDF.

    Raises:
        DesignError: Not a string, empty, or holding one of ``< > & " '`` or a character XML
            cannot hold (a control character, a lone surrogate, U+FFFE or U+FFFF).
        LimitError: Longer than :data:`ftpin.limits.MAX_NAME_CHARS` (the URDF reader's bound).
    """
    if not isinstance(name, str):
        raise DesignError(
            f"robot name must be a string; got {name!r} of type {type(name).__name__}"
        )
    if len(name) > limits.MAX_NAME_CHARS:
        raise limits.limit_error(
            "the robot name's length", len(name), "MAX_NAME_CHARS", unit="characters"
        )
    bad = [c for c in name if ord(c) < 32 or ord(c) == 127 or 0xD800 <= ord(c) < 0xE000]
    bad += [c for c in name if c in "<>&\"'\ufffe\uffff"]
    if not name or bad:
        raise DesignError(
            f"robot name {name!r} must be non-empty and contain none of < > & \" ' and no "
            f"control characters"
        )
    return name
