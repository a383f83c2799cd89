"""Joint configurations as users write them: configuration files and configurations in degrees.

* :func:`read_configurations` reads ``(N, n)`` configurations from a ``.npy`` file or a text/CSV
  file with one configuration per line (values [rad | m], ``#`` starts a comment).
* :func:`configuration_from_degrees` turns a configuration typed in degrees into radians for
  the angular joints; prismatic joints are lengths [m] and are left as they are.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ftpin.errors import ConfigurationError

__all__ = ["configuration_from_degrees", "read_configurations"]


def read_configurations(path: str | os.PathLike[str], n: int) -> np.ndarray:
    """Configurations ``(N, n)`` [rad | m] from a .npy file or a text/CSV file (one per line).

    Text files hold one configuration per line, its ``n`` values separated by commas,
    semicolons or white space; ``#`` starts a comment and blank lines are skipped.

    Args:
        path: The file (``.npy``, or any other suffix for text).
        n: Number of joint values per configuration.

    Returns:
        The configurations, float, shape ``(N, n)`` with ``N >= 1``.

    Raises:
        ConfigurationError: Missing, unreadable or not a regular file (a FIFO, a device, a
            folder), wrong number of columns, no rows, or a row with NaN/inf (named by its
            row and line).
    """
    p = Path(path)
    if not p.exists():
        raise ConfigurationError(f"{path}: no such file")
    if not p.is_file():  # a FIFO would block, a device (/dev/zero) would never end
        raise ConfigurationError(f"{path}: not a regular file; give a .npy, .csv or text file")
    lines: list[int] = []
    try:
        if p.suffix.lower() == ".npy":
            Q = np.load(p, allow_pickle=False)
            lines = list(range(1, len(Q) + 1)) if np.ndim(Q) == 2 else []
        else:
            Q, lines = _read_text(p, n)
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        if isinstance(exc, ConfigurationError):
            raise
        raise ConfigurationError(f"{path}: cannot read it: {exc}") from None
    Q = np.asarray(Q, dtype=float)
    if Q.ndim != 2 or Q.shape[1] != n:
        raise ConfigurationError(f"{path}: array of shape {Q.shape}; need (N, {n})")
    if Q.shape[0] == 0:
        raise ConfigurationError(f"{path}: no configurations (N = 0)")
    bad = np.nonzero(~np.all(np.isfinite(Q), axis=1))[0]
    if bad.size:
        k = int(bad[0])
        where = f", line {lines[k]}" if k < len(lines) else ""
        raise ConfigurationError(
            f"{path}: configuration row {k} (0-based){where} contains NaN or "
            f"infinite values; every row must be {n} finite joint values"
        )
    return Q


def _read_text(p: Path, n: int) -> tuple[np.ndarray, list[int]]:
    rows: list[list[float]] = []
    lines: list[int] = []
    with open(p, encoding="utf-8") as fh:
        for lineno, raw in enumerate(fh, start=1):
            text = raw.split("#", 1)[0].strip()
            if not text:
                continue
            cells = [c for c in text.replace(",", " ").replace(";", " ").split() if c]
            try:
                rows.append([float(c) for c in cells])
            except ValueError:
                raise ConfigurationError(
                    f"{p}, line {lineno}: not a list of numbers: {text[:60]!r}"
                ) from None
            if len(rows[-1]) != n:
                raise ConfigurationError(
                    f"{p}, line {lineno}: {len(rows[-1])} values, but the arm has {n} joints"
                )
            lines.append(lineno)
    return np.array(rows, dtype=float).reshape(-1, n), lines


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
