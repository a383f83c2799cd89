"""``ftpin map`` and ``ftpin analyze --samples/--q-file``: outputs, exit codes, no partial files.

Numbers are checked against the planar 3R's closed-form null vector (6.12).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ftpin.cli.main import main
from ftpin.robots import planar_3r_urdf


@pytest.fixture()
def urdf(tmp_path: Path) -> Path:
    p = tmp_path / "r3.urdf"
    p.write_text(planar_3r_urdf())
    return p


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


BASE = ("--tip", "tool", "--task", "vx,vy", "--joints", "joint2", "joint3")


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
    code, _, err = run(
        capsys, "map", urdf, *BASE, "--grid", "5", "--index", "manipulability", "--png", png
    )
    assert code == 2 and "--force" in err and "Traceback" not in err
    assert png.read_bytes() == b"mine"
    code, _, err = run(
        capsys,
        "map",
        urdf,
        *BASE,
        "--grid",
        "5",
        "--index",
        "manipulability",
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
    argv = ["map", urdf, "--tip", "tool", "--task", "vx,vy", "--png", tmp_path / "x.png"]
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
        *BASE,
        "--grid",
        "5",
        "--index",
        "manipulability",
        "--png",
        png,
        "--npz",
        npz,
    )
    assert code == 130 and "interrupted" in err
    assert list(tmp_path.iterdir()) == [urdf]


def test_analyze_samples_json(urdf, capsys):
    code, out, err = run(
        capsys,
        "analyze",
        urdf,
        "--tip",
        "tool",
        "--task",
        "vx,vy",
        "--samples",
        "300",
        "--failures",
        "1",
        "--json",
        "--no-progress",
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["count"] == 300 and d["seed"] == 0
    assert d["indices"]["worst_relative:1"]["max"] <= d["bounds"]["1"] + 1e-12
    assert set(d["fraction_intolerant"]) == {"1"}


def test_analyze_q_file_and_histogram(urdf, tmp_path, capsys):
    qf = tmp_path / "q.csv"
    qf.write_text(
        "# theta1, theta2, theta3 [rad]\n0, 0.5235987755982988, -1.0471975511965976\n"
        "0.1 0.7 0.3\n\n0.2,1.1,-0.4\n"
    )
    hist = tmp_path / "h.png"
    code, out, err = run(
        capsys,
        "analyze",
        urdf,
        "--tip",
        "tool",
        "--task",
        "vx,vy",
        "--q-file",
        qf,
        "--failures",
        "1",
        "--histogram",
        hist,
    )
    assert code == 0, err
    assert "3 configurations" in out and hist.read_bytes()[:4] == b"\x89PNG"
    # (0, 30, -60) is the one fault-intolerant configuration of the three (6.15)
    assert "fault-intolerant: 33.3 %" in out
    np.save(tmp_path / "q.npy", np.array([[0.0, 0.3, 0.2], [0.1, 0.2, 0.3]]))
    code, out, _ = run(
        capsys,
        "analyze",
        urdf,
        "--tip",
        "tool",
        "--task",
        "vx,vy",
        "--q-file",
        tmp_path / "q.npy",
        "--json",
    )
    assert code == 0 and json.loads(out)["count"] == 2


@pytest.mark.parametrize(
    "content,message",
    [
        ("0 0 0\n0 nan 1\n", "row 1 (0-based), line 2"),
        ("0 0\n", "2 values, but the arm has 3 joints"),
        ("# nothing\n", "no configurations"),
        ("0 a 1\n", "line 1: not a list of numbers"),
    ],
)
def test_analyze_q_file_bad(urdf, tmp_path, capsys, content, message):
    qf = tmp_path / "q.txt"
    qf.write_text(content)
    code, _, err = run(capsys, "analyze", urdf, "--tip", "tool", "--task", "vx,vy", "--q-file", qf)
    assert code == 2 and message in err and "Traceback" not in err


def test_analyze_samples_bad(urdf, tmp_path, capsys):
    for argv, message in (
        (("--samples", "0"), "positive"),
        (("--samples", "-3"), "positive"),
        (("--samples", "10", "--q-file", tmp_path / "q.txt"), "not both"),
        (("--samples", "10", "--q", "0", "0", "0"), "cannot be combined"),
        (("--histogram", tmp_path / "h.png"), "needs --samples"),
        (("--q-file", tmp_path / "missing.txt"), "no such file"),
        (("--samples", "10", "--histogram", tmp_path / "h.jpg"), ".png or .svg"),
    ):
        code, _, err = run(capsys, "analyze", urdf, "--tip", "tool", "--task", "vx,vy", *argv)
        assert code == 2, (argv, err)
        assert message in err and "Traceback" not in err


def test_interrupted_sample_leaves_no_histogram(urdf, tmp_path, capsys, monkeypatch):
    import ftpin.analysis.stats as stats

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(stats, "iter_batch", boom)
    hist = tmp_path / "h.png"
    code, _, _err = run(
        capsys,
        "analyze",
        urdf,
        "--tip",
        "tool",
        "--task",
        "vx,vy",
        "--samples",
        "50",
        "--histogram",
        hist,
    )
    assert code == 130 and not hist.exists()
    assert list(tmp_path.iterdir()) == [urdf]
