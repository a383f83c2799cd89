"""``ftpin design equal-ft | wrist | optimize | family``: output keys, files, bad input."""

from __future__ import annotations

import json
from math import sqrt

import numpy as np
import pytest

from ftpin.cli.main import main
from ftpin.design.realize import measure_urdf

KEYS = {
    "exists",
    "reason",
    "m",
    "n",
    "f",
    "task",
    "jacobian",
    "value",
    "bound",
    "q_nominal",
    "urdf",
    "srdf",
}


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_equal_ft_m3_position(tmp_path, capsys):
    out = tmp_path / "arm.urdf"
    d = _json(
        capsys, ["design", "equal-ft", "--m", "3", "--kind", "position", "-o", str(out), "--json"]
    )
    assert KEYS <= d.keys()
    assert d["exists"] is True and (d["m"], d["n"], d["f"]) == (3, 6, 2)
    assert d["task"] == ["vx", "vy", "vz"]
    assert d["urdf"] == str(out) and (tmp_path / "arm.srdf").exists()
    assert np.allclose(measure_urdf(out, "position", 2), 1 / sqrt(5), atol=1e-6)
    # refuses to overwrite, exit 2 and a one-line message
    assert main(["design", "equal-ft", "--m", "3", "-o", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["design", "equal-ft", "--m", "3", "-o", str(out), "--force"]) == 0


def test_equal_ft_m4_says_none(capsys):
    d = _json(capsys, ["design", "equal-ft", "--m", "4", "--json"])
    assert d["exists"] is False and "conference" in d["reason"]
    assert KEYS <= d.keys()
    assert main(["design", "equal-ft", "--m", "4"]) == 0
    assert "No 4 x n Jacobian" in capsys.readouterr().out


def test_equal_ft_m4_with_output_is_an_error(tmp_path, capsys):
    assert main(["design", "equal-ft", "--m", "4", "-o", str(tmp_path / "a.urdf")]) == 2
    assert "optimize" in capsys.readouterr().err
    assert not (tmp_path / "a.urdf").exists()


def test_equal_ft_m5(tmp_path, capsys):
    out = tmp_path / "arm10.urdf"
    d = _json(capsys, ["design", "equal-ft", "--m", "5", "-o", str(out), "--json"])
    assert d["n"] == 10 and d["task"] == ["vx", "vy", "vz", "wx", "wy"]
    assert np.allclose(measure_urdf(out, d["task"], 2), sqrt(10 / 45), atol=1e-6)
    assert np.array(d["jacobian"]).shape == (6, 10)


def test_wrist(tmp_path, capsys):
    out = tmp_path / "wrist.urdf"
    d = _json(
        capsys, ["design", "wrist", "--alpha", "120", "--beta", "120", "-o", str(out), "--json"]
    )
    assert KEYS <= d.keys()
    assert d["singular_values"] == pytest.approx([1.5, 1.0, sqrt(3) / 2])
    assert d["value"] == pytest.approx(0.5)
    assert np.allclose(measure_urdf(out, "orientation", 1), 0.5, atol=1e-9)
    assert main(["design", "wrist", "--alpha", "180"]) == 2
    assert "singular" in capsys.readouterr().err


def test_optimize(tmp_path, capsys):
    out = tmp_path / "arm8.urdf"
    d = _json(
        capsys,
        [
            "design",
            "optimize",
            "--m",
            "6",
            "--n",
            "8",
            "--failures",
            "2",
            "--restarts",
            "1",
            "-o",
            str(out),
            "--json",
        ],
    )
    assert KEYS <= d.keys()
    assert d["value"] <= d["bound"] == pytest.approx(sqrt(1 / 28))
    assert float(np.min(measure_urdf(out, "spatial", 2))) == pytest.approx(d["value"], abs=1e-6)
    assert main(["design", "optimize", "--m", "3", "--n", "5", "--failures", "3"]) == 2
    assert "fewer joints than task dimensions" in capsys.readouterr().err


def test_family_from_design_json(tmp_path, capsys):
    d = _json(capsys, ["design", "equal-ft", "--m", "3", "--json"])
    path = tmp_path / "arm.json"
    path.write_text(json.dumps(d))
    fam = _json(capsys, ["design", "family", str(path), "--json"])
    assert fam["variants"] == 46080 and fam["permutations"] == 720
    assert main(["design", "family", str(path)]) == 0
    assert "distinct structures" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        ["design", "equal-ft", "--m", "0"],
        ["design", "equal-ft", "--m", "3", "--n", "3"],
        ["design", "equal-ft", "--m", "3", "--n", "6", "-f", "4"],
        ["design", "equal-ft", "--m", "3", "--kind", "elbow"],
        ["design", "wrist", "--beta", "0"],
        ["design", "optimize", "--m", "2", "--n", "2"],
        ["design", "family", "missing.json"],
    ],
)
def test_bad_input_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("ftpin: error:") and "Traceback" not in err


def test_equal_ft_m6_clebsch_mixed_arm(tmp_path, capsys):
    out = tmp_path / "c16.urdf"
    d = _json(
        capsys, ["design", "equal-ft", "--m", "6", "--restarts", "2", "-o", str(out), "--json"]
    )
    assert d["exists"] is True and d["n"] == 16 and d["realized"] is True
    assert np.allclose(measure_urdf(out, "spatial", 2), sqrt(45 / 120), atol=1e-6)
    d = _json(
        capsys,
        [
            "design",
            "equal-ft",
            "--m",
            "6",
            "--restarts",
            "1",
            "--joint-types",
            "revolute",
            "--json",
        ],
    )
    assert d["exists"] is True and d["realized"] is False and d["urdf"] is None
    assert (
        main(
            [
                "design",
                "equal-ft",
                "--m",
                "6",
                "--restarts",
                "1",
                "--joint-types",
                "revolute",
                "-o",
                str(tmp_path / "r.urdf"),
            ]
        )
        == 2
    )
    assert "not realised" in capsys.readouterr().err


def test_family_from_urdf_and_isotropic_wrist(tmp_path, capsys):
    out = tmp_path / "w.urdf"
    d = _json(capsys, ["design", "wrist", "--isotropic", "-o", str(out), "--json"])
    assert d["manipulability"] == pytest.approx(8 * sqrt(3) / 9, abs=1e-12)
    assert d["singular_values"] == pytest.approx([2 / sqrt(3)] * 3)
    fam = _json(capsys, ["design", "family", str(out), "--json"])
    assert fam["n"] == 4 and fam["variants"] == 24 * 16
