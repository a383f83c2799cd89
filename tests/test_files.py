"""Safe output: no overwrite unasked, no partial file, the mode a plain open() would give."""

from __future__ import annotations

import os
import stat

import pytest

from ftpin.errors import FtpinError, OutputExistsError
from ftpin.io.files import write_bytes_atomic, write_text_atomic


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
