"""The ``ftpin analyze`` and ``ftpin robots`` commands: output and bad input (exit 2)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from _robots import planar_3r_urdf

import ftpin
from ftpin.cli.main import main


@pytest.fixture()
def r3_file(tmp_path):
    p = tmp_path / "r3.urdf"
    p.write_text(planar_3r_urdf())
    return p


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_analyze_json_matches_api(capsys, r3_file, seed):
    code, out, _ = run(
        capsys,
        "analyze",
        str(r3_file),
        "--tip",
        "tool",
        "--q-deg",
        "0",
        "30",
        "-60",
        "--task",
        "vx,vy",
        "--failures",
        "1",
        "--json",
    )
    assert code == 0
    d = json.loads(out)
    np.testing.assert_allclose(d["jacobian"], seed["planar3r"]["J_6_14"], atol=1e-12)
    rho3 = next(f for f in d["failures"] if f["locked"] == ["joint3"])
    assert rho3["relative_manipulability"] == 0.0 and rho3["fault_intolerant"] is True
    assert d["worst_case"]["1"]["joints"] == ["joint3"]


def test_analyze_table_marks_fault_intolerant_joint(capsys, r3_file):
    code, out, _ = run(
        capsys, "analyze", str(r3_file), "--q-deg", "0", "30", "-60", "--task", "vx,vy"
    )
    assert code == 0
    line = [ln for ln in out.splitlines() if " joint3 " in f" {ln} " and ln.startswith("!")]
    assert line, out


def test_analyze_panda_scenario(capsys):
    code, out, _ = run(
        capsys, "analyze", "panda", "--lock", "panda_joint4", "--free", "panda_joint6", "--json"
    )
    assert code == 0
    d = json.loads(out)
    arm = ftpin.Arm.from_example("panda")
    J, H = arm.jacobian(arm.q_ref), arm.inertia(arm.q_ref)
    expect = float(ftpin.indices.dynamic_mixed(J, H, [3], [5]))
    assert d["scenario"]["dynamic_mixed"] == pytest.approx(expect)
    assert d["robot"] == "panda" and d["n"] == 7


def test_robots_lists_panda(capsys):
    code, out, _ = run(capsys, "robots", "--json")
    assert code == 0
    names = [r["name"] for r in json.loads(out)]
    assert "panda" in names and all(r["installed"] for r in json.loads(out))


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["analyze", "nosuch_robot"], "known arms: panda"),
        (["analyze", "missing_file.urdf"], "missing_file.urdf"),
        (["analyze", "panda", "--tip", "nope"], "panda_hand_tcp"),
        (["analyze", "panda", "--lock", "elbow"], "panda_joint1"),
        (["analyze", "panda", "--lock", "panda_joint2", "--free", "panda_joint2"], "both"),
        (["analyze", "panda", "--q", "0", "1"], "7 joints"),
        (["analyze", "panda", "--q", "0", "1", "nan", "0", "0", "0", "0"], "NaN"),
        (["analyze", "panda", "--q", "0", "x", "0", "0", "0", "0", "0"], "not a number"),
        (["analyze", "panda", "--failures", "8"], "1..7"),
        (["analyze", "panda", "--failures", "0"], "1..7"),
        (["analyze", "panda", "--task", "vx,omega"], "omega"),
    ],
)
def test_bad_input_exits_2_with_message(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert needle in err and "Traceback" not in err
    assert out == ""


def test_bad_urdf_file_exits_2(capsys, tmp_path):
    p = tmp_path / "broken.urdf"
    p.write_text(planar_3r_urdf().replace("</robot>", ""))
    code, _, err = run(capsys, "analyze", str(p))
    assert code == 2 and "broken.urdf" in err


def test_massless_dynamic_request_exits_2(capsys, tmp_path):
    p = tmp_path / "massless.urdf"
    p.write_text(planar_3r_urdf(with_inertia=False))
    args = ["analyze", str(p), "--q-deg", "0", "30", "-60", "--task", "vx,vy"]
    # kinematic analysis of a massless arm works and says dynamics are unavailable
    code, out, _ = run(capsys, *args)
    assert code == 0 and "dynamic indices unavailable" in out
    # a free-swinging scenario asks for dynamic indices: refused, naming the robot
    code, out, err = run(capsys, *args, "--free", "joint3")
    assert code == 2 and "dynamic indices are unavailable" in err and "planar3r" in err


def test_outside_limits_warns_but_runs(capsys, r3_file):
    code, _, err = run(
        capsys, "analyze", str(r3_file), "--q-deg", "0", "200", "0", "--task", "vx,vy"
    )
    assert code == 0 and "warning" in err and "joint2" in err


def test_console_script_no_traceback():
    proc = subprocess.run(
        [sys.executable, "-m", "ftpin", "analyze", "nosuch"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "unknown robot" in proc.stderr


def test_designed_arm_is_analysed_for_its_task_at_its_nominal_configuration(capsys, tmp_path):
    # the seed's optimal 4-DOF wrist (7.16): every single-failure index 1/2 (SPEC §6)
    J = np.array(
        [
            [0, 0, 0.75, -0.75],
            [0, -np.sqrt(3) / 2, 0.649519052838329, 0.21650635094610965],
            [1, -0.5, 0.125, -0.625],
        ]
    )
    table, q_nominal = ftpin.design.dh_from_jacobian(J, kind="orientation")
    urdf, _ = ftpin.urdf.write(table, tmp_path / "wrist.urdf", task="orientation")
    arm = ftpin.Arm.from_urdf(urdf)
    assert arm.default_task == "orientation"
    np.testing.assert_allclose(arm.q_ref, q_nominal, atol=1e-12)
    code, out, _ = run(capsys, "analyze", str(urdf), "--json")
    d = json.loads(out)
    assert code == 0 and d["task"] == "orientation"
    np.testing.assert_allclose(d["jacobian"], J, atol=1e-9)
    singles = [f["relative_manipulability"] for f in d["failures"] if len(f["locked"]) == 1]
    np.testing.assert_allclose(singles, 0.5, atol=1e-9)
