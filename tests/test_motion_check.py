"""check_trajectory against closed forms: the unit planar 3R, whose arm after one lock is a 2R
reaching an annulus, and 2R arms, whose continuation after a lock is unique."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import run

import ftpin
from ftpin.limits import LimitError
from ftpin.motion import (
    STATUSES,
    ToolPath,
    Tracker,
    Trajectory,
    check_trajectory,
)
from ftpin.robots import planar_3r_urdf

SURV, NOT, UND = range(3)


def _continuous(urdf: str) -> ftpin.Arm:
    return ftpin.Arm.from_urdf(urdf.replace('type="revolute"', 'type="continuous"'), tip="tool")


@pytest.fixture(scope="module")
def r3() -> ftpin.Arm:
    """The unit planar 3R with full-circle (continuous) joints."""
    return _continuous(planar_3r_urdf())


@pytest.fixture(scope="module")
def r2() -> ftpin.Arm:
    """A unit planar 2R with full-circle joints."""
    urdf = planar_3r_urdf().replace("link3", "linkX")
    i, j = urdf.index('<joint name="joint3"'), urdf.index('<joint name="tool_joint"')
    urdf = urdf[:i] + urdf[j:].replace('parent link="linkX"', 'parent link="link2"')
    urdf = urdf.replace('<origin xyz="3.0 0 0"/></joint><link name="tool"/>', "")
    return ftpin.Arm.from_urdf(urdf.replace('type="revolute"', 'type="continuous"'), tip="tool")


def _motion(samples: int = 48) -> tuple[np.ndarray, np.ndarray]:
    s = np.linspace(0.0, 1.0, samples)
    Q = np.column_stack(
        [1.2 * s, 0.5 + 1.1 * np.sin(3.0 * s), -1.3 + 1.7 * s + 0.4 * np.sin(5 * s)]
    )
    return s * 2.0, Q


def _annulus_margin(Q: np.ndarray, k: int, i: int) -> float:
    """Signed distance of the 3R tool points after sample i inside the open annulus of joint k
    locked at Q[i, k] (positive: all inside), from the closed form with unit links."""
    z = np.exp(1j * np.cumsum(Q[i + 1 :], axis=1)).sum(axis=1)
    th = Q[i, k]
    if k == 0:
        d = np.abs(z - np.exp(1j * th))
        inner, outer = 0.0, 2.0
    else:
        a = abs(1 + np.exp(1j * th))
        d = np.abs(z)
        inner, outer = abs(a - 1), a + 1
    return float(np.min(np.minimum(d - inner, outer - d)))


def test_planar_3r_survives_exactly_inside_the_annuli(r3):
    t, Q = _motion()
    res = check_trajectory(r3, Q, t, task="vx,vy")
    assert res.failure_sets == (("joint1",), ("joint2",), ("joint3",))
    compared = 0
    for k in range(3):
        for j, i in enumerate(res.instants[:-1]):
            margin = _annulus_margin(Q, k, int(i))
            if abs(margin) < 1e-3:
                continue  # on a boundary: the closed form itself is ambiguous
            compared += 1
            assert res.status[k, j] == (SURV if margin > 0 else NOT), (k, i, margin)
            if margin > 0:
                assert res.max_error[k, j] <= 1e-6
    assert compared >= 130
    counts = np.bincount(res.status.ravel(), minlength=3)
    assert counts[SURV] > 20 and counts[NOT] > 20 and counts[UND] == 0


def test_planar_3r_tracker_alone_agrees_with_the_annuli(r3):
    # without the workspace proof: the unique continuation of the 2R left after a lock is
    # followed exactly while the path stays inside the annulus, and not beyond
    t, Q = _motion(32)
    traj = Trajectory.of(r3, Q, t)
    tracker = Tracker(r3, ToolPath.traced(r3, traj, "vx,vy"))
    for k in range(3):
        free = np.arange(3) != k
        for i in range(0, 31, 3):
            margin = _annulus_margin(Q, k, i)
            if abs(margin) < 1e-3:
                continue
            c = tracker.track(Q[i], i, free)
            assert tracker.non_redundant(Q[i], free)
            assert c.tracked == (margin > 0), (k, i, margin, c.detail)
            assert np.all(c.q[:, k] == Q[i, k])  # the locked joint never moves


@pytest.mark.parametrize("name", ["r3", "panda"])
def test_a_continuation_does_not_depend_on_the_rows_tracked_with_it(name, r3):
    # the check tracks many (set, instant) rows at once and splits them into chunks by the
    # worker count: each row must come out bitwise the same as when tracked alone
    if name == "r3":
        arm, (t, Q), task = r3, _motion(32), "vx,vy"
    else:
        arm, task = ftpin.Arm.from_example("panda"), "position"
        t = np.linspace(0.0, 1.0, 40)
        Q = arm.q_ref + np.sin(np.pi * t[:, None] * np.arange(1, 8) / 3) * 0.6
        Q = np.clip(Q, arm.lower + 0.01, arm.upper - 0.01)
    tracker = Tracker(arm, ToolPath.traced(arm, Trajectory.of(arm, Q, t), task))
    rows = [(k, i) for k in range(arm.n) for i in (0, 5, 13, 22)]
    free = np.ones((len(rows), arm.n), dtype=bool)
    for r, (k, _) in enumerate(rows):
        free[r, k] = False
    starts = [i for _, i in rows]
    together = tracker.track_many(Q[starts], starts, free, reference=Q)
    alone = [
        tracker.track_many(Q[[i]], [i], free[[r]], reference=Q)[0] for r, i in enumerate(starts)
    ]
    assert {c.tracked for c in together} == {True, False}  # both kinds of rows compared
    for a, b in zip(together, alone, strict=True):
        assert np.array_equal(a.q, b.q) and a.tracked == b.tracked and a.detail == b.detail
        assert (a.max_error, a.deviation) == (b.max_error, b.deviation)
        if a.tracked:  # the deviation is that of the configurations kept
            assert a.deviation == np.max(np.abs(a.q - Q[a.start :]))


def test_2r_locked_joint_follows_the_unique_continuation(r2):
    # only joint 2 moves: locking joint 1 leaves the same motion (deviation 0); locking
    # joint 2 leaves joint 1, which keeps |p| fixed while the path changes it: never survivable
    S = 20
    Q = np.column_stack([np.full(S, 0.4), np.linspace(0.3, 2.0, S)])
    res = check_trajectory(r2, Q, np.arange(S, dtype=float), task="vx,vy")
    assert np.all(res.status[0] == SURV)
    assert np.nanmax(res.deviation[0]) < 1e-8
    assert np.all(res.status[1, :-1] == NOT) and res.status[1, -1] == SURV
    assert all("unique continuation" in r for r in res.reasons[1][:-1])


def test_2r_on_one_task_row_against_its_closed_form(r2):
    # task vx: x = cos q1 + cos(q1 + q2). Joint 1 locked at th: x - cos th = cos(th + q2) must
    # stay in (-1, 1); joint 2 locked at th: x = a cos(q1 + phi), a = |1 + e^{i th}|, |x| < a
    S = 40
    s = np.linspace(0, 1, S)
    Q = np.column_stack([0.3 + 2.2 * s, 1.9 - 1.6 * s + 0.3 * np.sin(7 * s)])
    res = check_trajectory(r2, Q, 3 * s, task="vx")
    x = np.cos(Q[:, 0]) + np.cos(Q[:, 0] + Q[:, 1])
    compared = 0
    for j, i in enumerate(res.instants[:-1]):
        later = x[i + 1 :]
        m1 = np.min(1 - np.abs(later - np.cos(Q[i, 0])))
        a = abs(1 + np.exp(1j * Q[i, 1]))
        m2 = np.min(a - np.abs(later))
        for k, margin in ((0, m1), (1, m2)):
            if abs(margin) > 1e-3:
                compared += 1
                assert res.status[k, j] == (SURV if margin > 0 else NOT), (k, i, margin)
    assert compared > 60
    assert SURV in res.status and NOT in res.status and UND not in res.status


def test_a_redundant_arm_is_survivable_or_undecided_never_proven_by_the_tracker():
    panda = ftpin.Arm.from_example("panda")
    S = 12
    s = np.linspace(0, 1, S)[:, None]
    Q = panda.q_ref + s * np.array([0.3, 0.2, -0.2, 0.3, 0.2, 0.3, 0.1])
    res = check_trajectory(panda, Q, s[:, 0], task="position", instants=4)
    assert res.status.shape == (7, 4)
    assert np.all(res.status == SURV)  # six joints left for three rows: plenty
    assert np.nanmax(res.max_error) <= 1e-6


def test_same_result_on_two_dask_workers(r3):
    t, Q = _motion(24)
    here = check_trajectory(r3, Q, t, task="vx,vy", failures=2)
    there = check_trajectory(r3, Q, t, task="vx,vy", failures=2, workers=2, progress=False)
    assert here.failure_sets == there.failure_sets and len(here.failure_sets) == 6
    assert np.array_equal(here.status, there.status)
    assert np.array_equal(here.max_error, there.max_error, equal_nan=True)
    assert here.reasons == there.reasons
    # two locked joints leave one for a 2-D path: only the last instant survives
    assert np.all(here.status[3:, :-1] == NOT)


def test_bounds_and_bad_options(r3):
    t, Q = _motion(10)
    with pytest.raises(ftpin.FailureSetError, match=r"1\.\.2"):
        check_trajectory(r3, Q, t, failures=3)
    with pytest.raises(ftpin.FtpinError, match=r"instants must be an integer in 1\.\.10"):
        check_trajectory(r3, Q, t, instants=11)
    with pytest.raises(ftpin.FtpinError, match="tol must be a positive"):
        check_trajectory(r3, Q, t, tol=-1.0)
    S = 4000  # 3 sets x 4000 instants x 2000 samples on average > MAX_CHECK_STEPS
    Qs = np.tile([0.1, 0.5, 0.5], (S, 1))
    with pytest.raises(LimitError, match="MAX_CHECK_STEPS"):
        check_trajectory(r3, Qs, np.arange(S, dtype=float))


def _write(path, arm, t, Q):
    Trajectory.of(arm, Q, t).save(path)
    return path


def test_cli_check_json_png_and_one_line_errors(capsys, tmp_path):
    arm = ftpin.Arm.from_example("planar3r")
    t, Q = _motion(16)
    traj = _write(tmp_path / "tr.csv", arm, t, Q * 0.5)
    code, out, err = run(
        capsys, "trajectory", "check", "planar3r", traj, "--json", "--png", tmp_path / "h.png"
    )
    assert code == 0, err
    data = json.loads(out)
    assert {"instants", "failure_sets", "status", "max_error"} <= set(data)
    assert data["failure_sets"] == ["joint1", "joint2", "joint3"]
    assert all(len(v) == 16 and set(v) <= set(STATUSES) for v in data["status"].values())
    assert (tmp_path / "h.png").read_bytes()[:4] == b"\x89PNG"
    code, _, err = run(capsys, "trajectory", "check", "planar3r", traj, "--png", tmp_path / "h.png")
    assert code == 2 and "exists" in err
    bad = {
        "header": "t,joint1,jointX,joint3\n0,0,0,0\n1,0,0,0\n",
        "time": "t,joint1,joint2,joint3\n0,0,0,0\n0,0,0,0\n",
        "nan": "t,joint1,joint2,joint3\n0,0,0,0\n1,nan,0,0\n",
        "limits": "t,joint1,joint2,joint3\n0,4,0,0\n1,0,0,0\n",
    }
    words = {
        "header": "unknown joint 'jointX'",
        "time": "not increasing",
        "nan": "has nan",
        "limits": "starts outside the limits of 'joint1'",
    }
    for name, text in bad.items():
        (tmp_path / f"{name}.csv").write_text(text)
        code, out, err = run(capsys, "trajectory", "check", "planar3r", tmp_path / f"{name}.csv")
        assert code == 2 and out == "" and words[name] in err, (name, err)
        assert err.count("\n") == 1 and "Traceback" not in err
    S = ftpin.limits.MAX_TRAJECTORY_SAMPLES + 1
    (tmp_path / "long.csv").write_text(
        "t,joint1,joint2,joint3\n" + "".join(f"{k},0,0,0\n" for k in range(S))
    )
    code, _, err = run(capsys, "trajectory", "check", "planar3r", tmp_path / "long.csv")
    assert code == 2 and "MAX_TRAJECTORY_SAMPLES" in err and err.count("\n") == 1
    code, _, err = run(capsys, "trajectory", "check", "planar3r", traj, "--png", tmp_path / "h.jpg")
    assert code == 2 and "must end in .png" in err


def test_cli_check_holds_a_joint_like_a_urdf_with_that_joint_fixed(capsys, tmp_path):
    """``--hold joint1=0.3`` (the arm files' options, as on every command) gives what the same
    URDF with joint1 made a fixed joint rotated by 0.3 rad gives."""
    urdf = planar_3r_urdf().replace('type="revolute"', 'type="continuous"')
    (tmp_path / "arm3.urdf").write_text(urdf)
    head = '<joint name="joint1" type="continuous">'
    i = urdf.index(head)
    j = urdf.index("</joint>", i) + len("</joint>")
    fixed = (
        '<joint name="joint1" type="fixed"><parent link="base_link"/><child link="link1"/>'
        '<origin xyz="0.0 0 0" rpy="0 0 0.3"/></joint>'
    )
    arm2 = ftpin.Arm.from_urdf(urdf[:i] + fixed + urdf[j:], tip="tool")
    assert arm2.joint_names == ("joint2", "joint3")
    s = np.linspace(0.0, 1.0, 12)
    Q = np.column_stack([0.5 + 0.8 * s, -1.0 + 1.5 * s])
    traj = _write(tmp_path / "tr.csv", arm2, 2.0 * s, Q)
    expected = check_trajectory(arm2, Q, 2.0 * s)
    code, out, err = run(
        capsys, "trajectory", "check", tmp_path / "arm3.urdf", traj, "--tip", "tool",
        "--hold", "joint1=0.3", "--json",
    )  # fmt: skip
    assert code == 0, err
    data = json.loads(out)
    assert data["failure_sets"] == ["joint2", "joint3"]
    assert data["status"] == expected.to_dict()["status"]
