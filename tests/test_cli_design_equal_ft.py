"""``ftpin design equal-ft`` (ftpin/cli/design.py): output keys, files, bad input.

Values are measured on the emitted URDF in Pinocchio against the bounds sqrt(C(r,f)/C(n,f)).
"""

from __future__ import annotations

from math import sqrt

import numpy as np
import pytest
from cli_helpers import DESIGN_KEYS, run, run_json

from ftpin.cli.main import main
from ftpin.design import measure_urdf


def test_equal_ft_m3_position(tmp_path, capsys):
    out = tmp_path / "arm.urdf"
    d = run_json(
        capsys, ["design", "equal-ft", "--m", "3", "--kind", "position", "-o", str(out), "--json"]
    )
    assert DESIGN_KEYS <= d.keys()
    assert d["exists"] is True and (d["m"], d["n"], d["f"]) == (3, 6, 2)
    assert d["task"] == ["vx", "vy", "vz"]
    assert d["urdf"] == str(out) and (tmp_path / "arm.srdf").exists()
    assert np.allclose(measure_urdf(out, "position", 2), 1 / sqrt(5), atol=1e-6)
    # refuses to overwrite, exit 2 and a one-line message
    assert main(["design", "equal-ft", "--m", "3", "-o", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["design", "equal-ft", "--m", "3", "-o", str(out), "--force"]) == 0


def test_equal_ft_m4_says_none(capsys):
    d = run_json(capsys, ["design", "equal-ft", "--m", "4", "--json"])
    assert d["exists"] is False and "conference" in d["reason"]
    assert DESIGN_KEYS <= d.keys()
    assert main(["design", "equal-ft", "--m", "4"]) == 0
    assert "No 4 x n Jacobian" in capsys.readouterr().out


def test_equal_ft_m4_with_output_is_an_error(tmp_path, capsys):
    assert main(["design", "equal-ft", "--m", "4", "-o", str(tmp_path / "a.urdf")]) == 2
    assert "optimize" in capsys.readouterr().err
    assert not (tmp_path / "a.urdf").exists()


def test_equal_ft_m5(tmp_path, capsys):
    out = tmp_path / "arm10.urdf"
    d = run_json(capsys, ["design", "equal-ft", "--m", "5", "-o", str(out), "--json"])
    assert d["n"] == 10 and d["task"] == ["vx", "vy", "vz", "wx", "wy"]
    assert np.allclose(measure_urdf(out, d["task"], 2), sqrt(10 / 45), atol=1e-6)
    assert np.array(d["jacobian"]).shape == (6, 10)


def test_equal_ft_m6_clebsch_mixed_arm(tmp_path, capsys):
    out = tmp_path / "c16.urdf"
    d = run_json(
        capsys, ["design", "equal-ft", "--m", "6", "--restarts", "2", "-o", str(out), "--json"]
    )
    assert d["exists"] is True and d["n"] == 16 and d["realized"] is True
    assert np.allclose(measure_urdf(out, "spatial", 2), sqrt(45 / 120), atol=1e-6)
    revolute = ["design", "equal-ft", "--m", "6", "--restarts", "1", "--joint-types", "revolute"]
    d = run_json(capsys, [*revolute, "--json"])
    assert d["exists"] is True and d["realized"] is False and d["urdf"] is None
    assert main([*revolute, "-o", str(tmp_path / "r.urdf")]) == 2
    assert "not realised" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        # no 2 x n design exists for f = 2, so the kind was never looked at and the answer
        # was for m = 2 while the kind asked for 3 task rows
        (["--m", "2", "--kind", "orientation"], "task 'orientation' has 3 rows (wx, wy, wz)"),
        (["--m", "2", "--task", "vx,vy,vz"], "has 3 rows (vx, vy, vz) but m = 2"),
        (["--m", "2", "--task", "vx,vy", "--kind", "planar"], "either a task or a kind"),
        (["--m", "2", "--kind", "elbow"], "unknown kind 'elbow'"),
    ],
)
def test_a_task_that_contradicts_m_is_refused_even_when_no_design_exists(
    capsys, argv, message
) -> None:
    code, _, err = run(capsys, "design", "equal-ft", *argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_existence_is_answered_beyond_m_6_but_no_arm_is_built(capsys) -> None:
    # an arm has at most 6 task rows, but "why is there no equal 8 x n design" has an answer:
    # r must divide m^2 (m - 1) = 8^2 * 7 = 448 (5.7); where a design exists ((7, 28), the
    # triangular graph T(8)) the m bound refuses to build it
    d = run_json(capsys, ["design", "equal-ft", "--m", "8", "--json"])
    assert d["exists"] is False and d["m"] == 8 and "= 448 (5.7)" in d["reason"]
    d = run_json(capsys, ["design", "equal-ft", "--m", "7", "--n", "9", "--json"])
    assert d["exists"] is False and d["existence"]["r"] == 2
    code, _, err = run(capsys, "design", "equal-ft", "--m", "7")
    assert code == 2 and "task dimension m must be an integer 1..6; got 7" in err
