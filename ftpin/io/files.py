"""Files: bounded input (regular files only, never more than a limit read) and safe output
(never overwrite unasked, never leave half a file)."""

from __future__ import annotations

import io
import os
import stat
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

import ftpin.limits as limits
from ftpin.errors import FtpinError, OutputExistsError
from ftpin.limits import limit_error

__all__ = [
    "as_path",
    "check_writable",
    "one_line",
    "read_bytes",
    "read_text",
    "shown_path",
    "write_bytes_atomic",
    "write_figure",
    "write_npz",
    "write_text_atomic",
]

_FILE_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def as_path(path: object, what: str, *, error: Callable[[str], FtpinError] = FtpinError) -> Path:
    """``path`` as a :class:`~pathlib.Path`, refusing what is not a ``str`` or ``os.PathLike``.

    Args:
        path: The path given by the caller.
        what: What the path is for, in the message (``"DH table"``, ``"output"``).
        error: Builds the error from its message.

    Raises:
        FtpinError: (from ``error``) ``path`` is not a ``str`` or ``os.PathLike`` (e.g. an
            int, ``None`` or ``bytes``), or is empty.
    """
    if isinstance(path, (str, os.PathLike)) and not isinstance(path, bytes):
        text = os.fspath(path)
        if isinstance(text, str) and text.strip():
            return Path(text)
        raise error(f"{what} path is empty; give a file name")
    raise error(f"{what} path must be a str or os.PathLike, got {type(path).__name__}")


def one_line(text: str, max_chars: int = 300) -> str:
    """``text`` on one line (runs of whitespace become one space), shortened to ``max_chars``.

    A shortened text ends in ``"... (N characters)"`` giving the original length.
    """
    flat = " ".join(str(text).split())
    if len(flat) <= max_chars:
        return flat
    return f"{flat[: max(max_chars - 30, 10)]}... ({len(flat)} characters)"


def shown_path(path: str | os.PathLike[str], max_chars: int = 200) -> str:
    """``path`` as messages show it: as is when short and printable, else escaped (``\\n``,
    ``\\x00``) and shortened to ``max_chars`` (a long non-XML string taken for a path)."""
    text = os.fspath(path)
    if isinstance(text, bytes):
        text = text.decode("utf-8", "replace")
    if len(text) <= max_chars and text.isprintable():
        return text
    return one_line(repr(text)[1:-1], max_chars)


def read_bytes(
    path: str | os.PathLike[str],
    what: str,
    limit: str,
    *,
    error: Callable[[str], FtpinError] = FtpinError,
) -> bytes:
    """The bytes of a regular file of at most ``ftpin.limits.<limit>`` bytes.

    The path is stat-ed before it is opened: a FIFO, device, socket or directory is refused
    without being opened (a FIFO would block, ``/dev/zero`` never ends), and at most the limit
    plus one byte is read, so a file that grows after the stat is refused too.

    Args:
        path: The file.
        what: What the file is, for messages (``"URDF"``, ``"DH table"``).
        limit: Name of the byte limit in :mod:`ftpin.limits`, e.g. ``"MAX_URDF_BYTES"``.
        error: Builds the error for a missing, non-regular or unreadable file from its
            message (e.g. a :class:`ftpin.errors.UrdfError` carrying the source).

    Raises:
        FtpinError: (from ``error``) the file does not exist, is not a regular file, or
            cannot be read.
        LimitError: the file is larger than the limit.
    """
    p = as_path(path, what, error=error)
    shown = shown_path(p)
    bound = int(getattr(limits, limit))
    try:
        st = p.stat()
    except FileNotFoundError:
        raise error(f"{what} file not found: {shown} does not exist (no such file)") from None
    except (OSError, ValueError) as exc:  # ValueError: an embedded null byte
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise error(f"cannot read {what} file {shown}: {reason}") from None
    if not stat.S_ISREG(st.st_mode):
        kind = next((name for test, name in _FILE_KINDS if test(st.st_mode)), "not regular")
        raise error(f"{what} path {shown} is not a file: it is {kind}; give a regular file")
    if st.st_size > bound:
        raise _too_big(shown, what, st.st_size, limit)
    try:
        with p.open("rb") as fh:
            data = fh.read(bound + 1)
    except OSError as exc:
        raise error(f"cannot read {what} file {shown}: {exc.strerror or exc}") from None
    if len(data) > bound:
        raise _too_big(shown, what, len(data), limit)
    return data


def _too_big(shown: str, what: str, size: int, limit: str) -> FtpinError:
    return limit_error(
        f"{what} file {shown}",
        size,
        limit,
        unit="bytes",
        hint=f"raise ftpin.limits.{limit} to read larger files",
    )


def read_text(
    path: str | os.PathLike[str],
    what: str,
    limit: str,
    *,
    error: Callable[[str], FtpinError] = FtpinError,
) -> str:
    """The UTF-8 text of a regular file of at most ``ftpin.limits.<limit>`` bytes.

    Raises:
        FtpinError: As :func:`read_bytes`, or (from ``error``) the file is not UTF-8.
        LimitError: As :func:`read_bytes`.
    """
    data = read_bytes(path, what, limit, error=error)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(
            f"{what} file {shown_path(path)} is not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from None


def check_writable(path: str | os.PathLike[str], *, force: bool = False) -> Path:
    """Check that ``path`` may be written, before any expensive work is done.

    Raises:
        OutputExistsError: ``path`` exists and ``force`` is false.
        FtpinError: ``path`` is not a path, is a directory, or its folder is missing or not
            writable.
    """
    p = as_path(path, "output")
    if p.is_dir():
        raise FtpinError(f"output path {p} is a directory; give a file name")
    if p.exists() and not force:
        raise OutputExistsError(str(p))
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise FtpinError(f"cannot write {p}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise FtpinError(f"cannot write {p}: folder {parent} is not writable")
    return p


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes, *, force: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename).

    A failed or interrupted write leaves any existing file untouched and no partial file.

    Raises:
        OutputExistsError: ``path`` exists and ``force`` is false.
        FtpinError: the folder is missing or not writable.
    """
    p = check_writable(path, force=force)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent or ".")
    try:
        # mkstemp creates 0600; give the file the mode a plain open() would (or keep the mode
        # of the file it replaces)
        os.chmod(tmp, _mode_for(p))
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        if not force and p.exists():
            raise OutputExistsError(str(p))
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return p


def write_figure(
    path: str | os.PathLike[str],
    fig: Any,
    *,
    dpi: int,
    fmt: str = "png",
    tight: bool = True,
    force: bool = False,
) -> Path:
    """Render a matplotlib figure to ``path`` (``fmt``, ``dpi``; the bounding box fitted to
    its contents when ``tight``) and write it with :func:`write_bytes_atomic`.

    Raises:
        OutputExistsError: ``path`` exists and ``force`` is false.
        FtpinError: the folder is missing or not writable.
    """
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, **({"bbox_inches": "tight"} if tight else {}))
    return write_bytes_atomic(path, buf.getvalue(), force=force)


def write_npz(
    path: str | os.PathLike[str],
    arrays: Mapping[str, Any],
    *,
    compressed: bool = True,
    force: bool = False,
) -> Path:
    """Write ``arrays`` as a numpy ``.npz`` archive (``np.savez_compressed``, or ``np.savez``
    when not ``compressed``) with :func:`write_bytes_atomic`.

    Raises:
        OutputExistsError: ``path`` exists and ``force`` is false.
        FtpinError: the folder is missing or not writable.
    """
    buf = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buf, **arrays)
    return write_bytes_atomic(path, buf.getvalue(), force=force)


def _mode_for(p: Path) -> int:
    try:
        return stat.S_IMODE(p.stat().st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def write_text_atomic(path: str | os.PathLike[str], text: str, *, force: bool = False) -> Path:
    """Text (UTF-8) version of :func:`write_bytes_atomic`."""
    return write_bytes_atomic(path, text.encode("utf-8"), force=force)
