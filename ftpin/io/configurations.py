"""Joint configurations as users write them: configuration files (one row of ``n`` joint
values [rad | m] each, :func:`read_configurations`) and configurations typed in degrees
(:func:`configuration_from_degrees`).

Formats, by suffix:

* ``.npy``: a 2-D real array ``(N, n)`` (no pickles, no strings, no complex numbers);
* ``.json``: a list of ``N`` rows of ``n`` numbers, or ``{"configurations": [...]}``;
* anything else (``.csv``, ``.txt``, ...): text, one configuration per line, the values
  separated by commas, semicolons or spaces; ``#`` starts a comment.

The file is a regular file of at most :data:`ftpin.limits.MAX_CONFIGURATIONS_FILE_BYTES`;
lines, numbers and JSON nesting are bounded as in :mod:`ftpin.io.parsers`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.checks import check_int
from ftpin.errors import ConfigurationError
from ftpin.io.files import as_path, one_line, read_bytes, read_text
from ftpin.io.parsers import check_lines, load_json, load_npy, number_cell, unwrap_member

__all__ = ["configuration_from_degrees", "read_configurations"]

_LIMIT = "MAX_CONFIGURATIONS_FILE_BYTES"


def read_configurations(path: str | os.PathLike[str], n: int) -> NDArray[np.float64]:
    """Configurations ``(N, n)`` [rad | m] from a ``.npy``, ``.json`` or text/CSV file.

    Args:
        path: The file.
        n: The number of joint values per configuration (the arm's joint count).

    Returns:
        A float array of shape ``(N, n)``, ``N >= 1``, all finite.

    Raises:
        ConfigurationError: Missing, non-regular or unreadable file, a line that is not a list
            of numbers, the wrong number of values, no rows, or a row with NaN/inf (named by
            its 0-based row and, for text, its line).
        LimitError: The file, a line, a number or the JSON nesting is over its limit.
    """
    p = as_path(path, "configurations", error=ConfigurationError)
    source = str(p)
    n = check_int(n, f"{source}: the joint count n", 1, error=ConfigurationError)
    suffix = p.suffix.lower()
    lines: list[int] = []
    if suffix == ".npy":
        data = read_bytes(p, "configurations", _LIMIT, error=ConfigurationError)
        Q = load_npy(data, source, ConfigurationError, "a configuration array")
    else:
        text = read_text(p, "configurations", _LIMIT, error=ConfigurationError)
        if suffix == ".json":
            Q = _from_json(load_json(text, source, ConfigurationError), source, n)
        else:
            Q, lines = _from_text(text, source, n)
    if Q.ndim != 2 or Q.shape[1] != n:
        raise ConfigurationError(f"{source}: array of shape {Q.shape}; need (N, {n})")
    if Q.shape[0] == 0:
        raise ConfigurationError(f"{source}: no configurations (N = 0)")
    bad = np.nonzero(~np.all(np.isfinite(Q), axis=1))[0]
    if bad.size:
        k = int(bad[0])
        where = f", line {lines[k]}" if k < len(lines) else ""
        raise ConfigurationError(
            f"{source}: configuration row {k} (0-based){where} contains NaN or "
            f"infinite values; every row must be {n} finite joint values"
        )
    return Q


def _from_text(text: str, source: str, n: int) -> tuple[NDArray[np.float64], list[int]]:
    """Rows of a text/CSV file and the 1-based line of each row."""
    rows: list[list[float]] = []
    lines: list[int] = []
    for lineno, raw in enumerate(check_lines(text, source), start=1):
        content = raw.split("#", 1)[0].strip()
        if not content:
            continue
        cells = content.replace(",", " ").replace(";", " ").split()

        def bad(_message: str, lineno: int = lineno, content: str = content) -> ConfigurationError:
            return ConfigurationError(
                f"{source}, line {lineno}: not a list of numbers: {one_line(content, 60)!r}"
            )

        row = [number_cell(c, f"{source}, line {lineno}", bad) for c in cells]
        if len(row) != n:
            raise ConfigurationError(
                f"{source}, line {lineno}: {len(row)} values, but the arm has {n} joints"
            )
        rows.append(row)
        lines.append(lineno)
    return np.array(rows, dtype=float).reshape(-1, n), lines


def _from_json(data: Any, source: str, n: int) -> NDArray[np.float64]:
    """The ``(N, n)`` array of a JSON list of rows (or ``{"configurations": rows}``)."""
    data = unwrap_member(data, "configurations", "the rows", source, ConfigurationError)
    if not isinstance(data, list) or not all(isinstance(r, list) for r in data):
        raise ConfigurationError(
            f"{source}: the configurations are a list of rows, each a list of {n} numbers"
        )
    for k, row in enumerate(data):
        if len(row) != n:
            raise ConfigurationError(
                f"{source}: row {k} (0-based) has {len(row)} values, but the arm has {n} joints"
            )
        for j, v in enumerate(row):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ConfigurationError(
                    f"{source}: row {k} (0-based), value {j}: {one_line(repr(v), 40)} is not "
                    "a number"
                )
    return np.array(data, dtype=float).reshape(-1, n)


def configuration_from_degrees(
    q_deg: Sequence[float] | np.ndarray, joint_types: Sequence[str]
) -> np.ndarray:
    """A configuration typed in degrees, in the units ftpin computes in [rad | m].

    Angular joints (every type but ``"prismatic"``) are converted from degrees to radians,
    ``q = q_deg * pi / 180``; prismatic joints are lengths and stay in metres.

    Args:
        q_deg: One value per joint [deg for angular joints, m for prismatic joints].
        joint_types: The joints' types (``Arm.joint_types``), same length as ``q_deg``.

    Returns:
        The configuration [rad | m], float, shape ``(n,)``.

    Raises:
        ConfigurationError: ``q_deg`` and ``joint_types`` differ in length.
    """
    q = np.asarray(q_deg, dtype=float).reshape(-1)
    if q.shape[0] != len(joint_types):
        raise ConfigurationError(
            f"the configuration has {q.shape[0]} values, but the arm has {len(joint_types)} joints"
        )
    angular = np.array([t != "prismatic" for t in joint_types], dtype=bool)
    return np.where(angular, np.radians(q), q)
