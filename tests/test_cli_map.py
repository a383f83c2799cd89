"""``ftpin map`` (ftpin/cli/map.py): outputs, exit codes, no partial files.

Numbers are checked against the planar 3R's closed-form null vector (6.12).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _robots import planar_3r_closed_form
from cli_helpers import PLANAR_AT_TOOL, run, write_planar_3r


@pytest.fixture()
def urdf(tmp_path: Path) -> Path:
    return write_planar_3r(tmp_path)


BASE = (*PLANAR_AT_TOOL, "--joints", "joint2", "joint3")
MANIPULABILITY_5 = (*BASE, "--grid", "5", "--index", "manipulability")


def test_map_writes_png_svg_npz_with_closed_form_values(urdf, tmp_path, capsys):
    png, npz = tmp_path / "map.png", tmp_path / "map.npz"
    code, out, err = run(
        capsys,
        "map",
        urdf,
        *BASE,
        "--grid",
        "19",
        "--index",
        "worst_relative",
        "--png",
        png,
        "--svg",
        "--npz",
        npz,
    )
    assert code == 0, err
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert b"<svg" in (tmp_path / "map.svg").read_bytes()[:500]
    with np.load(npz) as z:
        x, y, v = z["x"], z["y"], z["values"]
    assert v.shape == (19, 19)
    i, j = 3, 11
    t2, t3 = x[j], y[i]
    nJ = np.array([np.sin(t3), -np.sin(t3) - np.sin(t2 + t3), np.sin(t2) + np.sin(t2 + t3)])
    assert v[i, j] == pytest.approx(np.abs(nJ).min() / np.linalg.norm(nJ), abs=1e-10)
    assert "min 0" in out and f"wrote {png}" in out


def test_map_surface_and_ranges(urdf, tmp_path, capsys):
    png = tmp_path / "s.png"
    code, out, err = run(
        capsys,
        "map",
        urdf,
        *BASE,
        "--grid",
        "9",
        "7",
        "--index",
        "dynamic_free:joint3",
        "--surface",
        "--png",
        png,
        "--x-range",
        "-90",
        "90",
        "--y-range",
        "0",
        "60",
        "--no-progress",
    )
    assert code == 0, err
    assert "9 x 7 grid" in out and png.exists()


def test_map_never_overwrites_unasked(urdf, tmp_path, capsys):
    png = tmp_path / "m.png"
    png.write_bytes(b"mine")
    code, _, err = run(capsys, "map", urdf, *MANIPULABILITY_5, "--png", png)
    assert code == 2 and "--force" in err and "Traceback" not in err
    assert png.read_bytes() == b"mine"
    code, _, err = run(
        capsys,
        "map",
        urdf,
        *MANIPULABILITY_5,
        "--png",
        png,
        "--force",
    )
    assert code == 0, err
    assert png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    "change,message",
    [
        ({"--grid": ["1"]}, "at least 2"),
        ({"--grid": ["5000"]}, "would take about"),
        ({"--grid": ["3", "4", "5"]}, "one or two"),
        ({"--index": ["manipulabilty"]}, "valid indices"),
        ({"--index": ["dynamic_free:elbow"]}, "joint1, joint2, joint3"),
        ({"--joints": ["joint2", "elbow"]}, "joint1, joint2, joint3"),
    ],
)
def test_map_bad_input_exits_2(urdf, tmp_path, capsys, change, message):
    opts = {"--joints": ["joint2", "joint3"], "--index": ["manipulability"], "--grid": ["5"]}
    opts.update(change)
    argv = ["map", urdf, *PLANAR_AT_TOOL, "--png", tmp_path / "x.png"]
    for k, v in opts.items():
        argv += [k, *v]
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "x.png").exists()


def test_map_needs_an_output(urdf, capsys):
    code, _, err = run(capsys, "map", urdf, *BASE, "--index", "manipulability")
    assert code == 2 and "nothing to write" in err


def test_interrupt_leaves_no_partial_file(urdf, tmp_path, capsys, monkeypatch):
    import ftpin.analysis.maps as maps

    def boom(*a, **k):  # Ctrl-C in the middle of the computation
        raise KeyboardInterrupt

    monkeypatch.setattr(maps, "fill_matrices", boom)
    png, npz = tmp_path / "m.png", tmp_path / "m.npz"
    code, _, err = run(
        capsys,
        "map",
        urdf,
        *MANIPULABILITY_5,
        "--png",
        png,
        "--npz",
        npz,
    )
    assert code == 130 and "interrupted" in err
    assert list(tmp_path.iterdir()) == [urdf]


def test_map_prints_prismatic_joints_in_metres(tmp_path, capsys):
    from _robots import random_arm_urdf

    p = tmp_path / "rpr.urdf"
    p.write_text(random_arm_urdf(3, seed=5, prismatic=(1,)))
    npz = tmp_path / "m.npz"
    code, out, err = run(
        capsys,
        "map",
        p,
        *PLANAR_AT_TOOL,
        "--joints",
        "j1",
        "j2",
        "--index",
        "manipulability",
        "--grid",
        "7",
        "--npz",
        npz,
    )
    assert code == 0, err
    with np.load(npz) as z:
        x, y, v = z["x"], z["y"], z["values"]
    i, j = np.unravel_index(np.argmax(v), v.shape)
    line = next(ln for ln in out.splitlines() if ln.startswith("max "))
    # j1 revolute: degrees; j2 prismatic: metres, as the grid holds them
    assert f"j1={np.degrees(x[j]):.4g} deg" in line and f"j2={y[i]:.4g} m" in line
    assert -0.5 <= y[i] <= 0.5  # within the prismatic limits [m], not degrees


def test_map_says_when_it_is_identically_zero(tmp_path, capsys):
    """With joint 1 locked, the planar 3R's reduced manipulability is w(J without column 1) =
    l2 l3 |sin theta3| (from (6.10)): 0 on a grid whose theta3 values are 0 and 180 deg only.
    The map says it is identically 0."""
    npz = tmp_path / "g.npz"
    code, out, err = run(
        capsys,
        "map",
        "planar3r",
        "--joints",
        "joint2",
        "joint3",
        "--index",
        "reduced:joint1",
        "--grid",
        "5",
        "2",
        "--y-range",
        "0",
        "180",
        "--npz",
        npz,
    )
    assert code == 0, err
    with np.load(npz) as z:
        assert np.allclose(z["values"], 0.0, atol=1e-12)
        note = str(z["note"])
    assert note and f"note: {note}" in out and "identically 0" in note


def test_map_says_where_the_plot_is_clipped(urdf, tmp_path, capsys):
    """The 95th percentile and the maximum of the condition number computed from the planar
    3R's Jacobian by hand (tests/_robots.py) and numpy's SVD are the numbers the text states."""
    png, npz = tmp_path / "c.png", tmp_path / "c.npz"
    args = ("map", urdf, *BASE, "--grid", "31", "--index", "condition_number")
    code, out, err = run(capsys, *args, "--png", png, "--npz", npz)
    assert code == 0, err
    with np.load(npz) as z:
        T2, T3 = np.meshgrid(z["x"], z["y"])
    pairs = zip(T2.flat, T3.flat, strict=True)
    J = np.array([planar_3r_closed_form(np.array([0.0, a, b]))[1] for a, b in pairs])
    s = np.linalg.svd(J, compute_uv=False)
    ok = s[..., 1] > 1e-9 * s[..., 0]
    cond = s[..., 0][ok] / s[..., 1][ok]
    top, high = np.quantile(cond, 0.95), cond.max()
    assert out.splitlines()[0].startswith("planar3r: condition number [1] over joint2 x joint3")
    assert f"plot: colour scale clipped at {top:.4g}, the 95th percentile; max {high:.4g}" in out
    code, out, err = run(capsys, *args, "--npz", tmp_path / "only.npz")
    assert code == 0 and "clipped" not in out  # no plot, nothing clipped
