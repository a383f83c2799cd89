"""``ftpin analyze`` (ftpin/cli/analyze.py): one configuration, --samples/--q-file, bad input.

Numbers are checked against the dissertation's planar 3R figures, the planar 3R's closed-form
null vector (6.12) and the API.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import PLANAR_AT_TOOL, run, write_planar_3r

import ftpin
from ftpin.robots import planar_3r_urdf


@pytest.fixture()
def urdf(tmp_path: Path) -> Path:
    return write_planar_3r(tmp_path)


def test_analyze_json_matches_api(capsys, urdf, dissertation):
    code, out, _ = run(
        capsys,
        "analyze",
        str(urdf),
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
    np.testing.assert_allclose(d["jacobian"], dissertation["planar3r"]["J_6_14"], atol=1e-12)
    rho3 = next(f for f in d["failures"] if f["locked"] == ["joint3"])
    assert rho3["relative_manipulability"] == 0.0 and rho3["fault_intolerant"] is True
    assert d["worst_case"]["1"]["joints"] == ["joint3"]


def test_analyze_table_marks_fault_intolerant_joint(capsys, urdf):
    code, out, _ = run(capsys, "analyze", str(urdf), "--q-deg", "0", "30", "-60", "--task", "vx,vy")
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


def test_outside_limits_warns_but_runs(capsys, urdf):
    code, _, err = run(capsys, "analyze", str(urdf), "--q-deg", "0", "200", "0", "--task", "vx,vy")
    assert code == 0 and "warning" in err and "joint2" in err


def test_designed_arm_is_analysed_for_its_task_at_its_nominal_configuration(capsys, tmp_path):
    # the dissertation's optimal 4-DOF wrist (7.16): every single-failure index 1/2
    # (docs/theory.md §6)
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


def test_analyze_samples_json(urdf, capsys):
    code, out, err = run(
        capsys,
        "analyze",
        urdf,
        *PLANAR_AT_TOOL,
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
        *PLANAR_AT_TOOL,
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
        *PLANAR_AT_TOOL,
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
    code, _, err = run(capsys, "analyze", urdf, *PLANAR_AT_TOOL, "--q-file", qf)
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
        code, _, err = run(capsys, "analyze", urdf, *PLANAR_AT_TOOL, *argv)
        assert code == 2, (argv, err)
        assert message in err and "Traceback" not in err


def test_interrupted_sample_leaves_no_histogram(urdf, tmp_path, capsys, monkeypatch):
    import sys

    stats = sys.modules["ftpin.analysis.analyze"]  # (the package's analyze is the function)

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(stats, "analyze_chunk", boom)
    hist = tmp_path / "h.png"
    code, _, _err = run(
        capsys,
        "analyze",
        urdf,
        *PLANAR_AT_TOOL,
        "--samples",
        "50",
        "--histogram",
        hist,
    )
    assert code == 130 and not hist.exists()
    assert list(tmp_path.iterdir()) == [urdf]


def test_no_redundancy_hints_at_a_smaller_task(capsys):
    # UR5, spatial task: n = m = 6, r = 0, every joint '!' (4.37: the bound is 0)
    code, out, err = run(capsys, "analyze", "ur5")
    assert code == 0
    marked = [ln for ln in out.splitlines() if ln.startswith("! ") and "_joint" in ln]
    assert len(marked) >= 6
    hint = [ln for ln in err.splitlines() if ln.startswith("ftpin: hint:")]
    assert len(hint) == 1 and "r = n - m = 0" in hint[0] and "--task position" in hint[0]
    # the suggested task leaves redundancy r = 3: no hint, no joint marked
    code, out, err = run(capsys, "analyze", "ur5", "--task", "position")
    assert code == 0 and "hint" not in err


def test_singular_reference_names_the_configuration_options(capsys, tmp_path):
    urdf = write_planar_3r(tmp_path)
    (tmp_path / "r3.srdf").write_text(
        '<robot name="planar3r"><group name="arm"><chain base_link="base_link" '
        'tip_link="tool"/></group><group_state name="stretched" group="arm">'
        '<joint name="joint1" value="0"/><joint name="joint2" value="0"/>'
        '<joint name="joint3" value="0"/></group_state></robot>'
    )
    # stretched out, the planar 3R's J (6.10) has rank 1 for (vx, vy): singular
    code, out, err = run(capsys, "analyze", urdf, *PLANAR_AT_TOOL, "--json")
    assert code == 0 and json.loads(out)["singular"] is True
    assert "singular" in err and "--q " in err and "--q-deg" in err
    code, _, err = run(capsys, "analyze", urdf, *PLANAR_AT_TOOL, "--q-deg", "0", "30", "-60")
    assert code == 0 and "hint" not in err


def test_q_file_must_be_a_regular_file(urdf, tmp_path, capsys):
    import os

    fifo = tmp_path / "q.fifo"
    os.mkfifo(fifo)  # reading it would block forever
    for path in (fifo, "/dev/zero", tmp_path):
        code, out, err = run(capsys, "analyze", urdf, *PLANAR_AT_TOOL, "--q-file", path)
        assert code == 2 and out == "" and "give a regular file" in err, (path, err)


def test_placeholder_inertia_is_said(tmp_path, capsys):
    """Masses 1000 x below the planar 3R's (10 kg rods) are placeholders; the real ones, the
    Panda's and an emitted design's tube links are not (ftpin.io.urdf.placeholder_inertia)."""
    from _robots import scale_inertia

    from ftpin.cli.main import main

    light = tmp_path / "light.urdf"
    light.write_text(scale_inertia(ftpin.robots.planar_3r_urdf(), 1e-3))
    designed = tmp_path / "arm6.urdf"
    assert main(["design", "equal-ft", "--m", "3", "--kind", "position", "-o", str(designed)]) == 0
    capsys.readouterr()
    argv = ["analyze", str(light), *PLANAR_AT_TOOL, "--q-deg", "0", "30", "-60"]
    code, _, err = run(capsys, *argv)
    assert code == 0 and "look like placeholders" in err and "joint1" in err
    code, _, err = run(capsys, *argv, "--no-dynamics")
    assert code == 0 and "placeholder" not in err
    for robot in ("panda", "planar3r", str(designed)):
        code, _, err = run(capsys, "analyze", robot)
        assert code == 0 and "placeholder" not in err, (robot, err)


def test_options_that_would_be_ignored_are_refused(urdf, tmp_path, capsys):
    # each of these ran and ignored the option without a word
    for argv, message in (
        (("--seed", "3"), "--seed needs --samples N"),
        (("--q-file", tmp_path / "q.txt", "--seed", "3"), "--seed needs --samples N"),
        (("--samples", "10", "--hist-index", "manipulability"), "needs --histogram FILE"),
        (("--hist-index", "manipulability"), "needs --histogram FILE"),
    ):
        code, _, err = run(capsys, "analyze", urdf, *PLANAR_AT_TOOL, *argv)
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1, (argv, err)


def test_a_bad_hist_index_is_refused_before_the_run(urdf, tmp_path, capsys, monkeypatch):
    # it was refused by plot_histogram, after all N configurations had been analysed
    import ftpin.cli.analyze as cli_analyze

    def no_run(*args, **kwargs):
        raise AssertionError("the statistics ran")

    monkeypatch.setattr(cli_analyze, "sample_statistics", no_run)
    hist = tmp_path / "h.png"
    for index, dynamics in (
        ("nope", ()),
        ("worst_relative:2", ()),  # the planar task leaves r = 1: f = 1 only
        ("min_dynamic_free:1", ("--no-dynamics",)),
    ):
        argv = ("--samples", "1000", "--histogram", hist, "--hist-index", index, *dynamics)
        code, _, err = run(capsys, "analyze", urdf, *PLANAR_AT_TOOL, *argv)
        assert code == 2 and "is not a summary index of this run" in err, (index, err)
        assert "worst_relative:1" in err and not hist.exists()
    monkeypatch.undo()
    code, out, err = run(
        capsys, "analyze", urdf, *PLANAR_AT_TOOL, "--samples", "50", "--no-progress",
        "--histogram", hist, "--hist-index", "min_dynamic_free:1", "--json",
    )  # fmt: skip
    assert code == 0 and json.loads(out)["seed"] == 0 and hist.is_file(), err


def test_samples_text_and_json_break_the_shares_down_per_joint(capsys):
    """The Panda's free-swinging share, 100 %, is joint 7's (its axis passes through the tool
    point): the text and the JSON name it, with the numbers of the API's run of the same seed
    (tests/test_statistics.py counts them again configuration by configuration)."""
    argv = ("analyze", "panda", "--samples", "30", "--seed", "4", "--no-progress")
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    code, js, err = run(capsys, *argv, "--json")
    assert code == 0, err
    d = json.loads(js)
    st = ftpin.sample_statistics(ftpin.Arm.from_example("panda"), 30, seed=4, progress=False)
    by_set = st.free_intolerant_by_set[1]
    assert d["free_intolerant_by_set"]["1"] == {"+".join(s): v for s, v in by_set.items()}
    assert d["intolerant_by_set"]["1"] == {
        "+".join(s): v for s, v in st.intolerant_by_set[1].items()
    }
    assert d["free_intolerant_by_set"]["1"]["panda_joint7"] == 1.0
    line = next(ln for ln in out.splitlines() if "1-joint free-swinging" in ln)
    assert line.startswith(
        "some 1-joint free-swinging failure fault-intolerant: 100 % (panda_joint7: 100 %, "
    )
