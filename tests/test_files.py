"""Bounded input (regular files only, at most the limit read) and safe output (no overwrite
unasked, no partial file, the mode a plain open() would give)."""

from __future__ import annotations

import os
import signal
import stat
from pathlib import Path

import pytest

import ftpin.limits as limits
from ftpin.errors import FtpinError, OutputExistsError, UrdfError
from ftpin.io.files import (
    as_path,
    one_line,
    read_bytes,
    read_text,
    shown_path,
    write_bytes_atomic,
    write_text_atomic,
)
from ftpin.limits import LimitError


def test_refuses_existing_file_and_keeps_it(tmp_path):
    p = tmp_path / "out.txt"
    p.write_text("mine")
    with pytest.raises(OutputExistsError, match=r"out\.txt"):
        write_text_atomic(p, "theirs")
    assert p.read_text() == "mine"
    write_text_atomic(p, "theirs", force=True)
    assert p.read_text() == "theirs"


def test_mode_follows_umask_and_replaced_file(tmp_path):
    umask = os.umask(0o022)
    try:
        p = write_text_atomic(tmp_path / "new.txt", "x")
        assert stat.S_IMODE(p.stat().st_mode) == 0o644
    finally:
        os.umask(umask)
    q = tmp_path / "kept.txt"
    q.write_text("old")
    q.chmod(0o600)
    write_text_atomic(q, "new", force=True)
    assert stat.S_IMODE(q.stat().st_mode) == 0o600


def test_failed_write_leaves_nothing(tmp_path, monkeypatch):
    p = tmp_path / "half.bin"

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        write_bytes_atomic(p, b"data")
    assert not p.exists() and list(tmp_path.iterdir()) == []


def test_bad_destinations(tmp_path):
    with pytest.raises(FtpinError, match="does not exist"):
        write_text_atomic(tmp_path / "nope" / "f.txt", "x")
    with pytest.raises(FtpinError, match="directory"):
        write_text_atomic(tmp_path, "x")


# ------------------------------------------------------------------------------ bounded input


@pytest.fixture
def alarm():
    """Fail instead of hanging: a read that blocks (a FIFO opened for reading) is interrupted."""

    def timeout(signum, frame):
        raise TimeoutError("the read blocked")

    old = signal.signal(signal.SIGALRM, timeout)
    signal.alarm(10)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


def test_read_bytes_reads_a_regular_file(tmp_path):
    p = tmp_path / "a.urdf"
    p.write_bytes(b"<robot/>")
    assert read_bytes(p, "URDF", "MAX_URDF_BYTES") == b"<robot/>"
    assert read_text(p, "URDF", "MAX_URDF_BYTES") == "<robot/>"


def test_fifo_is_refused_without_blocking(tmp_path, alarm):
    fifo = tmp_path / "pipe.urdf"
    os.mkfifo(fifo)
    for reader in (read_bytes, read_text):
        with pytest.raises(UrdfError, match=r"is not a file: it is a FIFO \(named pipe\)") as e:
            reader(fifo, "URDF", "MAX_URDF_BYTES", error=lambda m: UrdfError(m, source="x"))
        assert str(fifo) in str(e.value)


@pytest.mark.parametrize(
    "device,kind", [("/dev/zero", "a character device"), ("/dev/null", "a character device")]
)
def test_devices_are_refused(device, kind, alarm):
    if not os.path.exists(device):
        pytest.skip(f"no {device}")
    with pytest.raises(FtpinError, match=f"is not a file: it is {kind}") as e:
        read_bytes(device, "DH table", "MAX_TABLE_FILE_BYTES")
    assert device in str(e.value)


def test_directory_and_missing_file(tmp_path):
    with pytest.raises(FtpinError, match="is not a file: it is a directory") as e:
        read_bytes(tmp_path, "SRDF", "MAX_SRDF_BYTES")
    assert str(tmp_path) in str(e.value) and "SRDF" in str(e.value)
    missing = tmp_path / "gone.csv"
    with pytest.raises(FtpinError, match=r"not found.*does not exist") as e:
        read_bytes(missing, "DH table", "MAX_TABLE_FILE_BYTES")
    assert str(missing) in str(e.value)


def test_file_over_the_limit_is_refused_before_reading(tmp_path, monkeypatch):
    p = tmp_path / "big.json"
    p.write_bytes(b"x" * 101)
    monkeypatch.setattr(limits, "MAX_JACOBIAN_FILE_BYTES", 100)
    opened = []
    real_open = Path.open
    monkeypatch.setattr(
        Path, "open", lambda self, *a, **k: opened.append(self) or real_open(self, *a, **k)
    )
    with pytest.raises(LimitError) as e:
        read_bytes(p, "Jacobian", "MAX_JACOBIAN_FILE_BYTES")
    message = str(e.value)
    assert str(p) in message and "101 bytes" in message and "limit of 100 bytes" in message
    assert "ftpin.limits.MAX_JACOBIAN_FILE_BYTES" in message  # how to raise it
    assert e.value.limit == "MAX_JACOBIAN_FILE_BYTES" and e.value.value == 101
    assert opened == []  # refused from the stat, never opened
    p.write_bytes(b"x" * 100)  # exactly the limit is fine
    assert len(read_bytes(p, "Jacobian", "MAX_JACOBIAN_FILE_BYTES")) == 100


def test_growing_file_reads_at_most_limit_plus_one(tmp_path, monkeypatch):
    """A file whose size the stat under-reports (it grows, or is a /proc file) is still cut
    off after limit + 1 bytes."""
    p = tmp_path / "grows.csv"
    p.write_bytes(b"y" * 1000)
    monkeypatch.setattr(limits, "MAX_TABLE_FILE_BYTES", 10)
    real_stat = Path.stat

    class Small:
        def __init__(self, st):
            self.st_mode = st.st_mode
            self.st_size = 5

    monkeypatch.setattr(Path, "stat", lambda self, **k: Small(real_stat(self, **k)))
    with pytest.raises(LimitError, match="11 bytes, over the limit of 10 bytes"):
        read_bytes(p, "DH table", "MAX_TABLE_FILE_BYTES")


def test_read_text_not_utf8_names_the_file(tmp_path):
    p = tmp_path / "latin.csv"
    p.write_bytes("é".encode("latin-1"))
    with pytest.raises(FtpinError, match="not UTF-8") as e:
        read_text(p, "DH table", "MAX_TABLE_FILE_BYTES")
    assert str(p) in str(e.value)


@pytest.mark.parametrize(
    "text,limit,expected",
    [
        ("a\n  b\tc", 300, "a b c"),
        ("one\ntwo\nthree", 300, "one two three"),
        ("x" * 1000, 100, "x" * 70 + "... (1000 characters)"),
    ],
)
def test_one_line(text, limit, expected):
    out = one_line(text, limit)
    assert out == expected and "\n" not in out and len(out) <= limit


@pytest.mark.parametrize(
    "path,expected",
    [
        ("arm.urdf", "arm.urdf"),
        (Path("/a b/c.csv"), "/a b/c.csv"),
        ("a\nb", "a\\nb"),
        ("x\x00y", "x\\x00y"),
        ("p" * 500, "p" * 170 + "... (500 characters)"),
    ],
)
def test_shown_path(path, expected):
    assert shown_path(path) == expected


@pytest.mark.parametrize("bad", [5, None, b"arm.csv", 2.5, ["a.csv"]])
def test_wrong_path_types_are_ftpin_errors(bad):
    """Path(5) raised a bare TypeError from every reader."""
    from ftpin.errors import ConfigurationError
    from ftpin.io import read_configurations, read_jacobian, read_table
    from ftpin.io.files import check_writable
    from ftpin.io.srdf import find_srdf_for

    kind = type(bad).__name__
    for call, error, what in (
        (lambda: read_table(bad), FtpinError, "DH table"),
        (lambda: read_jacobian(bad), FtpinError, "Jacobian"),
        (lambda: read_configurations(bad, 3), ConfigurationError, "configurations"),
        (lambda: check_writable(bad), FtpinError, "output"),
        (lambda: find_srdf_for(bad), UrdfError, "URDF"),
        (lambda: read_bytes(bad, "URDF", "MAX_URDF_BYTES"), FtpinError, "URDF"),
    ):
        with pytest.raises(error) as e:
            call()
        assert f"{what} path must be a str or os.PathLike, got {kind}" in str(e.value)


def test_as_path():
    assert as_path("a/b.csv", "DH table") == Path("a/b.csv")
    assert as_path(Path("x"), "DH table") == Path("x")
    for empty in ("", "   "):
        with pytest.raises(FtpinError, match="DH table path is empty"):
            as_path(empty, "DH table")
