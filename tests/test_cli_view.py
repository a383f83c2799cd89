"""``ftpin view`` (ftpin/cli/view.py): the HTML file, the scenario it prints, refusals.

The printed relative manipulability is checked against the planar 3R's closed-form null
vector (6.12): locking joint i leaves rho_i = |n_i| / ||n|| (r = 1).
"""

from __future__ import annotations

import math
import re

import pytest
from cli_helpers import PLANAR_AT_TOOL, run, write_planar_3r

Q_DEG = ("0", "30", "-60")


def _null_vector(t2: float, t3: float) -> list[float]:
    return [math.sin(t3), -math.sin(t3) - math.sin(t2 + t3), math.sin(t2) + math.sin(t2 + t3)]


@pytest.fixture(autouse=True)
def _no_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)


@pytest.mark.parametrize("joint", [1, 2, 3])
def test_html_view_prints_the_closed_form_index(capsys, tmp_path, joint):
    urdf = write_planar_3r(tmp_path)
    out = tmp_path / "v.html"
    code, text, err = run(
        capsys,
        "view",
        urdf,
        *PLANAR_AT_TOOL,
        "--q-deg",
        *Q_DEG,
        "--lock",
        f"joint{joint}",
        "--no-animation",
        "--html",
        out,
    )
    assert code == 0, err
    assert out.is_file() and out.read_bytes().lstrip()[:15].lower().startswith(b"<!doctype html")
    rho = float(re.search(r"relative manipulability rho = ([-0-9.e]+)", text).group(1))
    n = _null_vector(math.radians(30), math.radians(-60))
    expect = abs(n[joint - 1]) / math.hypot(*n)
    assert rho == pytest.approx(expect, abs=1e-5)


def test_worst_picks_the_fault_intolerant_joint(capsys, tmp_path):
    urdf = write_planar_3r(tmp_path)
    code, text, err = run(
        capsys,
        "view",
        urdf,
        *PLANAR_AT_TOOL,
        "--q-deg",
        *Q_DEG,
        "--worst",
        "1",
        "--no-animation",
        "--html",
        tmp_path / "w.html",
    )
    # n_3 = sin(30 deg) + sin(-30 deg) = 0: locking joint 3 is the worst, rho = 0 (6.15)
    assert code == 0, err
    assert "locked joint3" in text and "relative manipulability rho = 0" in text


def test_refusals_write_nothing(capsys, tmp_path):
    urdf = write_planar_3r(tmp_path)
    html = tmp_path / "v.html"
    base = ["view", urdf, "--tip", "tool", "--html", html]
    for extra, needle in (
        (["--worst", "1", "--lock", "joint1"], "--worst"),
        (["--lock", "elbow"], "joint1"),
        (["--swing-time", "1e6"], "MAX_SWING_TIME"),
        (["--worst", "4"], "1..3"),
    ):
        code, out, err = run(capsys, *base, *extra)
        assert code == 2 and needle in err and out == "", (extra, err)
        assert len(err.splitlines()) == 1 and not html.exists()
    html.write_text("keep")
    code, _, err = run(capsys, *base, "--lock", "joint1")
    assert code == 2 and "exists" in err and html.read_text() == "keep"


def test_html_is_never_written_over_the_urdf(capsys, tmp_path):
    # --html ARM.urdf --force replaced the arm's URDF by the page drawn from it
    urdf = write_planar_3r(tmp_path)
    before = urdf.read_text()
    code, _, err = run(
        capsys, "view", urdf, *PLANAR_AT_TOOL, "--no-animation", "--html", urdf, "--force"
    )
    assert code == 2 and "is the input file" in err
    assert urdf.read_text() == before


def test_swing_time_without_an_animation_is_refused(capsys, tmp_path):
    # --no-animation drops the free swing, so --swing-time was ignored
    page = tmp_path / "v.html"
    code, _, err = run(
        capsys, "view", "planar3r", "--no-animation", "--swing-time", "1", "--html", page
    )
    assert code == 2 and "not with --no-animation" in err and not page.exists()
