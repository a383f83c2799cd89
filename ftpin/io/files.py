"""Safe file output: never overwrite unasked, never leave half a file."""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from ftpin.errors import FtpinError, OutputExistsError

__all__ = ["check_writable", "write_bytes_atomic", "write_text_atomic"]


def check_writable(path: str | os.PathLike[str], *, force: bool = False) -> Path:
    """Check that ``path`` may be written, before any expensive work is done.

    Raises:
        OutputExistsError: ``path`` exists and ``force`` is false.
        FtpinError: ``path`` is a directory, or its folder is missing or not writable.
    """
    p = Path(path)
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
