"""Joint trajectories: samples q(t_k) of an arm's joints, checked, read and written.

Files, by suffix (at most :data:`ftpin.limits.MAX_TRAJECTORY_FILE_BYTES`):

* ``.csv``: a header ``t,<joint names>`` (the arm's joints, each once, in any order), then one
  sample a line: the time [s] and the joint values [rad | m]; ``#`` lines are comments;
* ``.npy``: a real array ``(S, 1 + n)``, the time then the joints in :attr:`ftpin.Arm.joint_names`
  order;
* ``.npz``: arrays ``t`` ``(S,)`` and ``q`` ``(S, n)``, and optionally ``joint_names`` ``(n,)``
  (checked against the arm's).

Every trajectory has 2 to :data:`~ftpin.limits.MAX_TRAJECTORY_SAMPLES` samples, strictly
increasing finite times over at most :data:`~ftpin.limits.MAX_TRAJECTORY_DURATION`, finite
joint values, and starts within the joint limits (a later sample outside them is warned of).
"""

from __future__ import annotations

import io
import os
import warnings
import zipfile
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import float_array
from ftpin.errors import FtpinError, FtpinWarning, short_list
from ftpin.io.files import as_path, read_bytes, read_text, shown_path, write_text_atomic
from ftpin.io.parsers import csv_rows, load_npy, number_cell
from ftpin.limits import (
    MAX_TRAJECTORY_DURATION,
    MAX_TRAJECTORY_FILE_BYTES,
    MAX_TRAJECTORY_SAMPLES,
    limit_error,
)
from ftpin.motion.errors import TrajectoryError

__all__ = [
    "LIMIT_SLACK",
    "TRAJECTORY_SUFFIXES",
    "Trajectory",
    "check_times",
    "read_csv_columns",
    "read_trajectory",
]

FloatArray = NDArray[np.float64]

TRAJECTORY_SUFFIXES: tuple[str, ...] = (".csv", ".npy", ".npz")
"""The trajectory file formats (see the module docstring)."""

LIMIT_SLACK = 1e-9
"""A joint value counts as within its limits up to this much outside them [rad | m]."""

_FILE_LIMIT = "MAX_TRAJECTORY_FILE_BYTES"


@dataclass(frozen=True)
class Trajectory:
    """Samples of a joint motion: ``q[k]`` at time ``t[k]``.

    Build one with :meth:`of` (checked against an arm) or :func:`read_trajectory`.

    Attributes:
        t: Sample times, shape ``(S,)``, strictly increasing [s].
        q: Joint values, shape ``(S, n)``, columns in :attr:`joint_names` order [rad | m].
        joint_names: The arm's joints.
    """

    t: FloatArray
    q: FloatArray
    joint_names: tuple[str, ...]

    @classmethod
    def of(
        cls, arm: Arm, q: ArrayLike, t: ArrayLike, *, source: str = "the trajectory"
    ) -> Trajectory:
        """The trajectory ``q`` (S, n) at times ``t`` (S,) of ``arm``, checked.

        Raises:
            TrajectoryError: Wrong shapes, fewer than 2 samples, NaN or infinite values,
                times not strictly increasing, a start outside the joint limits (each
                named by its sample and joint).
            LimitError: More samples than :data:`ftpin.limits.MAX_TRAJECTORY_SAMPLES`, or a
                duration over :data:`ftpin.limits.MAX_TRAJECTORY_DURATION`.

        Warns:
            FtpinWarning: A later sample outside the joint limits.
        """
        if not isinstance(arm, Arm):
            raise FtpinError(f"the arm must be an ftpin.Arm; got {type(arm).__name__}")

        def bad(message: str, row: int | None = None, joint: str = "") -> TrajectoryError:
            return TrajectoryError(message, source=source, row=row, joint=joint)

        Q = float_array(q, "the joint values", error=TrajectoryError)
        if Q.ndim != 2 or Q.shape[1] != arm.n:
            raise bad(
                f"joint values of shape {Q.shape}; need (S, {arm.n}), one column per joint of "
                f"{arm.name!r} ({short_list(arm.joint_names)})"
            )
        T = check_times(t, Q.shape[0], source)
        rows, cols = np.nonzero(~np.isfinite(Q))
        if rows.size:
            k, j = int(rows[0]), int(cols[0])
            raise bad(
                f"sample {k} has {Q[k, j]} for joint {arm.joint_names[j]!r}", k, arm.joint_names[j]
            )
        out = (Q < arm.lower - LIMIT_SLACK) | (Q > arm.upper + LIMIT_SLACK)
        if np.any(out[0]):
            j = int(np.flatnonzero(out[0])[0])
            name = arm.joint_names[j]
            raise bad(
                f"the trajectory starts outside the limits of {name!r}: {Q[0, j]:.6g} not in "
                f"[{arm.lower[j]:.6g}, {arm.upper[j]:.6g}]",
                0,
                name,
            )
        if np.any(out):
            k, j = (int(v[0]) for v in np.nonzero(out))
            warnings.warn(
                f"{source}: sample {k} is outside the limits of {arm.joint_names[j]!r} "
                f"({Q[k, j]:.6g} not in [{arm.lower[j]:.6g}, {arm.upper[j]:.6g}])",
                FtpinWarning,
                stacklevel=2,
            )
        Q = Q.copy()
        T.setflags(write=False)
        Q.setflags(write=False)
        return cls(T, Q, arm.joint_names)

    @property
    def samples(self) -> int:
        """The number of samples S."""
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        """t_last - t_first [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def rates(self) -> FloatArray:
        """Joint rates q̇ at the samples, ``(S, n)`` [rad/s | m/s], by finite differences:
        second-order central differences on the (possibly uneven) times inside, second-order
        one-sided ones at the ends (``numpy.gradient``, ``edge_order=2``; first order for
        two samples). Exact for motions quadratic in time."""
        return np.gradient(self.q, self.t, axis=0, edge_order=2 if self.samples > 2 else 1)

    def to_csv(self) -> str:
        """The trajectory as the CSV :func:`read_trajectory` reads (17 significant digits: the
        float64 values round-trip exactly)."""
        lines = [",".join(("t", *self.joint_names))]
        lines += [
            ",".join(f"{v:.17g}" for v in (tk, *qk)) for tk, qk in zip(self.t, self.q, strict=True)
        ]
        return "\n".join(lines) + "\n"

    def save(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """Write :meth:`to_csv` to ``path`` (atomically; an existing file only with ``force``).

        Raises:
            OutputExistsError: ``path`` exists and ``force`` is false.
        """
        write_text_atomic(path, self.to_csv(), force=force)


def check_times(
    t: ArrayLike, samples: int, source: str, lines: list[int] | None = None
) -> FloatArray:
    """Sample times ``(S,)`` [s] checked: S = ``samples`` in 2..MAX_TRAJECTORY_SAMPLES, finite,
    strictly increasing, over at most MAX_TRAJECTORY_DURATION; ``lines`` (the 1-based line of
    each sample in a CSV) name the line at fault.

    Raises:
        TrajectoryError: A wrong shape, too few samples, NaN, or a time not after the previous.
        LimitError: Too many samples, or too long a duration.
    """
    if samples > MAX_TRAJECTORY_SAMPLES:
        raise limit_error(
            f"the sample count of {source}",
            f"{samples:,}",
            "MAX_TRAJECTORY_SAMPLES",
            hint="resample it more coarsely",
        )
    T = float_array(t, "the sample times", error=TrajectoryError).copy()
    if T.shape != (samples,):
        raise TrajectoryError(
            f"{T.shape} times for {samples} samples; give one time a sample", source=source
        )
    if samples < 2:
        raise TrajectoryError(f"{samples} sample; a trajectory has at least 2", source=source)
    bad = np.flatnonzero(~np.isfinite(T))
    if bad.size:
        k = int(bad[0])
        raise TrajectoryError(f"sample {k} has time {T[k]}", source=source, row=k, joint="t")
    back = np.flatnonzero(np.diff(T) <= 0)
    if back.size:
        k = int(back[0]) + 1
        where = f"line {lines[k]} (sample {k})" if lines else f"sample {k}"
        raise TrajectoryError(
            f"time is not increasing at {where}: t = {T[k]:.9g} s after {T[k - 1]:.9g} s "
            "(times must increase strictly)",
            source=source,
            row=k,
            joint="t",
        )
    if T[-1] - T[0] > MAX_TRAJECTORY_DURATION:
        raise limit_error(
            f"the duration of {source}", f"{T[-1] - T[0]:.6g}", "MAX_TRAJECTORY_DURATION", unit="s"
        )
    return T


def read_csv_columns(
    path: str | os.PathLike[str], what: str
) -> tuple[tuple[str, ...], FloatArray, list[int]]:
    """The header, the values ``(S, c)`` and the 1-based line of each row of a CSV file.

    Blank lines and ``#`` comments are skipped; every row has as many numbers as the header
    has names, all finite.

    Raises:
        TrajectoryError: No header or no rows, a row of the wrong length or with a cell that
            is not a finite number (named by its line and column).
        LimitError: The file, a line or a number over its limit.
    """
    p = as_path(path, what, error=lambda m: TrajectoryError(m, source=repr(path)))
    shown = shown_path(p)

    def bad(message: str) -> TrajectoryError:
        return TrajectoryError(message, source=shown)

    text = read_text(p, what, _FILE_LIMIT, error=bad)
    rows = csv_rows(text, shown, bad)
    first = next(rows, None)
    if first is None:
        raise bad("empty file; the first line is the header")
    header = tuple(c.strip() for c in first[1])
    values: list[list[float]] = []
    lines: list[int] = []
    for lineno, cells in rows:
        if len(cells) != len(header):
            raise bad(f"line {lineno} has {len(cells)} values; the header has {len(header)}")
        values.append([number_cell(c, f"{shown}, line {lineno}", bad) for c in cells])
        lines.append(lineno)
        if len(values) > MAX_TRAJECTORY_SAMPLES:
            raise limit_error(
                f"the sample count of {shown}",
                f"over {MAX_TRAJECTORY_SAMPLES:,}",
                "MAX_TRAJECTORY_SAMPLES",
                hint="resample it more coarsely",
            )
    if not values:
        raise bad("no samples after the header")
    out = np.array(values, dtype=float)
    nan = np.argwhere(~np.isfinite(out))
    if nan.size:
        k, j = (int(v) for v in nan[0])
        raise TrajectoryError(
            f"line {lines[k]} (sample {k}) has {out[k, j]} for {header[j]!r}",
            source=shown,
            row=k,
            joint=header[j],
        )
    return header, out, lines


def read_trajectory(path: str | os.PathLike[str], arm: Arm) -> Trajectory:
    """The trajectory of ``arm`` in a ``.csv``, ``.npy`` or ``.npz`` file (module docstring).

    Raises:
        TrajectoryError: A missing or malformed file; a header naming a joint the arm does not
            have, or missing one; and every refusal of :meth:`Trajectory.of` (named by the
            sample's line in a CSV).
        LimitError: The file or its sample count over its limit.
    """
    p = as_path(path, "trajectory", error=lambda m: TrajectoryError(m, source=repr(path)))
    shown = shown_path(p)
    suffix = p.suffix.lower()
    if suffix == ".csv":
        header, values, lines = read_csv_columns(p, "trajectory")
        order = _joint_columns(header, arm, shown)
        t, Q = values[:, 0], values[:, order]
        check_times(t, t.shape[0], shown, lines)
    elif suffix in (".npy", ".npz"):
        data = read_bytes(
            p, "trajectory", _FILE_LIMIT, error=lambda m: TrajectoryError(m, source=shown)
        )
        t, Q = _from_npy(data, shown, arm) if suffix == ".npy" else _from_npz(data, shown, arm)
    else:
        raise TrajectoryError(
            f"unknown trajectory format {suffix or '(no suffix)'!r}; use one of "
            f"{', '.join(TRAJECTORY_SUFFIXES)}",
            source=shown,
        )
    return Trajectory.of(arm, Q, t, source=shown)


def _joint_columns(header: tuple[str, ...], arm: Arm, source: str) -> list[int]:
    """Columns of the CSV holding the arm's joints, in the arm's order."""
    if not header or header[0].lower() != "t":
        raise TrajectoryError(
            f"the header must start with t, then the joint names; got {short_list(header, 8)!r}",
            source=source,
        )
    names = header[1:]
    for name in names:
        if name not in arm.joint_names:
            raise TrajectoryError(
                f"unknown joint {name!r} in the header; the joints of {arm.name!r} are "
                f"{short_list(arm.joint_names)}",
                source=source,
                joint=name,
            )
        if names.count(name) > 1:
            raise TrajectoryError(
                f"joint {name!r} appears twice in the header", source=source, joint=name
            )
    missing = [j for j in arm.joint_names if j not in names]
    if missing:
        raise TrajectoryError(
            f"the header has no column for {short_list(missing)}; give every joint of {arm.name!r}",
            source=source,
            joint=missing[0],
        )
    return [1 + names.index(j) for j in arm.joint_names]


def _from_npy(data: bytes, source: str, arm: Arm) -> tuple[FloatArray, FloatArray]:
    A = load_npy(data, source, lambda m: TrajectoryError(m, source=source), "a trajectory")
    if A.ndim != 2 or A.shape[1] != 1 + arm.n:
        raise TrajectoryError(
            f"array of shape {A.shape}; a .npy trajectory is (S, {1 + arm.n}): the time, then "
            f"{short_list(arm.joint_names)}",
            source=source,
        )
    return A[:, 0], A[:, 1:]


def _from_npz(data: bytes, source: str, arm: Arm) -> tuple[FloatArray, FloatArray]:
    """Arrays ``t``, ``q`` (and ``joint_names``) of an archive, each member read bounded."""

    def bad(message: str) -> TrajectoryError:
        return TrajectoryError(message, source=source)

    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
        members = {i.filename.removesuffix(".npy"): i for i in archive.infolist()}
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise bad(f"not an .npz archive ({exc})") from None
    for key in ("t", "q"):
        if key not in members:
            raise bad(f"no array {key!r}; an .npz trajectory holds t (S,) and q (S, n)")
    arrays: dict[str, np.ndarray] = {}
    for key in ("t", "q", "joint_names"):
        if key not in members:
            continue
        try:
            with archive.open(members[key]) as fh:
                raw = fh.read(MAX_TRAJECTORY_FILE_BYTES + 1)
        except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
            raise bad(f"array {key!r} is unreadable ({exc})") from None
        if len(raw) > MAX_TRAJECTORY_FILE_BYTES:
            raise limit_error(
                f"array {key!r} of {source}, unpacked,", len(raw), _FILE_LIMIT, unit="bytes"
            )
        if key == "joint_names":
            try:
                names = np.load(io.BytesIO(raw), allow_pickle=False)
            except (ValueError, OSError, EOFError) as exc:
                raise bad(f"joint_names is not a .npy array of names ({exc})") from None
            if names.dtype.kind != "U" or tuple(str(x) for x in names) != arm.joint_names:
                raise bad(
                    f"joint_names {short_list(str(x) for x in names.ravel())} are not the "
                    f"joints of {arm.name!r} ({short_list(arm.joint_names)}) in order"
                )
            continue
        arrays[key] = load_npy(raw, f"{source} (array {key!r})", bad, "a trajectory")
    t, Q = arrays["t"], arrays["q"]
    if t.ndim != 1 or Q.shape != (t.shape[0], arm.n):
        raise bad(f"t has shape {t.shape} and q {Q.shape}; need (S,) and (S, {arm.n})")
    return t, Q
