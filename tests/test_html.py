"""ftpin.viz.html: the packed commands decode to what went in; the page fetches nothing;
a Chromium that hangs (after its screenshot, or before) is stopped (a stand-in executable).
"""

from __future__ import annotations

import base64
import gzip
import math
import struct
import sys
import time
from pathlib import Path

import psutil
import pytest
import umsgpack

from ftpin.errors import FtpinError
from ftpin.viz.html import CONTENT_SECURITY_POLICY, pack_commands, screenshot_html, static_html


def _unpack(s: str) -> list[dict]:
    """The inverse of the page's JavaScript: base64 -> gunzip -> length-prefixed msgpack."""
    buf = gzip.decompress(base64.b64decode(s))
    out, k = [], 0
    while k + 4 <= len(buf):
        (n,) = struct.unpack(">I", buf[k : k + 4])
        out.append(umsgpack.unpackb(buf[k + 4 : k + 4 + n]))
        k += 4 + n
    assert k == len(buf)
    return out


def test_pack_commands_round_trip_and_compresses_repetitive_meshes():
    mesh = "<COLLADA>" + "<p>0 1 2 3</p>" * 20_000 + "</COLLADA>"
    commands = [
        {"type": "set_object", "path": "/meshcat/a", "object": {"data": mesh}},
        {"type": "set_transform", "path": "/meshcat/a", "matrix": [1.0, 0.0, 2.5] * 5 + [1.0]},
        {"type": "delete", "path": "/meshcat/b"},
    ]
    packed = pack_commands(commands)
    assert _unpack(packed) == commands
    assert len(packed) < len(mesh) / 5  # gzip on the verbose XML


def test_static_page_has_the_policy_escapes_the_title_and_frames_the_box():
    page = static_html(
        [{"type": "delete", "path": "/x"}],
        title="<arm & co>",
        frame_box=([[0, 0, 0], [1, 1, 1]], [1.0, 0.0, 0.0]),
    )
    assert f'content="{CONTENT_SECURITY_POLICY}"' in page
    assert "default-src 'none'" in CONTENT_SECURITY_POLICY  # nothing is fetched
    assert "<title>&lt;arm &amp; co&gt;</title>" in page
    assert "ftpinBox = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]" in page
    assert (
        "http://" not in page.split("<script>")[0] and "https://" not in page.split("<script>")[0]
    )


def _fake_chromium(tmp_path: Path, body: str) -> Path:
    """An executable standing in for Chromium: ``body`` runs with ``shot`` (the
    ``--screenshot=`` path) and ``pid_file`` defined."""
    exe = tmp_path / "fake-chromium"
    exe.write_text(
        f"#!{sys.executable}\n"
        "import os, sys, time\n"
        "shot = next(a.split('=', 1)[1] for a in sys.argv if a.startswith('--screenshot='))\n"
        f"pid_file = {str(tmp_path / 'pid')!r}\n"
        "open(pid_file, 'w').write(str(os.getpid()))\n" + body
    )
    exe.chmod(0o755)
    return exe


_PNG = b"\x89PNG\r\n\x1a\n" + b"\x00" * 20 + b"\x00\x00\x00\x00IEND\xaeB`\x82"


def test_a_chromium_that_hangs_after_its_screenshot_is_stopped_and_the_png_kept(
    tmp_path: Path,
) -> None:
    exe = _fake_chromium(tmp_path, f"open(shot, 'wb').write({_PNG!r})\ntime.sleep(300)\n")
    page = tmp_path / "p.html"
    page.write_text("<html></html>")
    t0 = time.monotonic()
    out = screenshot_html(page, tmp_path / "s.png", chromium=str(exe), timeout=60)
    assert time.monotonic() - t0 < 30  # the grace after the screenshot, not the timeout
    assert out.read_bytes() == _PNG
    pid = int((tmp_path / "pid").read_text())
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


def test_a_chromium_that_writes_nothing_times_out_and_is_stopped(tmp_path: Path) -> None:
    exe = _fake_chromium(tmp_path, "print('stuck', file=sys.stderr, flush=True)\ntime.sleep(300)\n")
    page = tmp_path / "p.html"
    page.write_text("<html></html>")
    with pytest.raises(FtpinError, match=r"did not finish within 1 s; its last output:\nstuck"):
        screenshot_html(page, tmp_path / "s.png", chromium=str(exe), timeout=1)
    assert not (tmp_path / "s.png").exists()
    pid = int((tmp_path / "pid").read_text())
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"width": 0}, "width must be a positive integer"),  # Chromium was started anyway
        ({"height": 2.5}, "height must be a positive integer"),
        ({"width": 10**6}, "MAX_SCREENSHOT_PIXELS"),
        ({"budget_ms": -1}, "budget_ms must be an integer >= 0"),
        ({"timeout": math.nan}, "timeout must be a positive number"),
        ({"timeout": 0}, "timeout must be a positive number"),
    ],
)
def test_screenshot_refuses_bad_sizes_and_times_before_chromium_runs(
    tmp_path: Path, kwargs: dict, match: str
) -> None:
    exe = _fake_chromium(tmp_path, "raise SystemExit('started')\n")
    page = tmp_path / "p.html"
    page.write_text("<html></html>")
    with pytest.raises(FtpinError, match=match):
        screenshot_html(page, tmp_path / "s.png", chromium=str(exe), **kwargs)
    assert not (tmp_path / "pid").exists() and not (tmp_path / "s.png").exists()


def test_screenshot_of_a_missing_page_is_refused(tmp_path: Path) -> None:
    # Chromium rendered an error page for it and the message blamed Chromium
    exe = _fake_chromium(tmp_path, "raise SystemExit('started')\n")
    with pytest.raises(FtpinError, match="not a file"):
        screenshot_html(tmp_path / "missing.html", tmp_path / "s.png", chromium=str(exe))
    with pytest.raises(FtpinError, match="not a file"):
        screenshot_html(tmp_path, tmp_path / "s.png", chromium=str(exe))  # a folder
    assert not (tmp_path / "pid").exists()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"commands": "x"}, "commands must be a list"),  # a page of nothing was written
        ({"commands": None}, "commands must be a list"),  # was a TypeError
        ({"height": "1px; } </style><script>alert(1)</script>"}, "CSS length"),  # into <style>
        ({"camera_target": [0.0, 0.0]}, "camera_target must be 3 finite"),  # was a ValueError
        ({"camera_target": [math.nan, 0, 0]}, "camera_target must be 3 finite"),  # JS 'nan'
        ({"frame_box": ([[math.nan, 0, 0]], [0, 0, 1])}, "frame corners"),
        ({"frame_box": ([[0, 0, 0]], [0, 1])}, "frame direction"),
        ({"frame_box": ("ab", [0, 0, 1])}, "frame corners"),
    ],
)
def test_static_html_refuses_bad_arguments(kwargs: dict, match: str) -> None:
    args = {"commands": [], **kwargs}
    with pytest.raises(FtpinError, match=match):
        static_html(args.pop("commands"), **args)


def test_static_html_accepts_the_lengths_and_points_it_documents() -> None:
    box = ([0, 0, 0], [0, 0, 1])
    page = static_html([], height="520px", camera_target=(1, 2, 3), frame_box=box)
    assert "height: 520px;" in page and "viewer.controls.target.set(1.0, 3.0, -2.0)" in page
