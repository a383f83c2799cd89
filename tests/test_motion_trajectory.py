"""Trajectory and tool-path intake: the three file forms round-trip exactly, and every
malformed input is refused with one line naming the sample, the line or the joint at fault."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ftpin
from ftpin.limits import LimitError
from ftpin.motion import ToolPath, Trajectory, TrajectoryError, read_path, read_trajectory


@pytest.fixture(scope="module")
def planar() -> ftpin.Arm:
    return ftpin.Arm.from_example("planar3r")


def _trajectory(arm: ftpin.Arm, samples: int = 6) -> Trajectory:
    t = np.linspace(0.0, 2.0, samples)
    Q = np.tile(arm.q_ref, (samples, 1)) + np.outer(np.linspace(0, 1, samples), [0.3, -0.2, 0.1])
    return Trajectory.of(arm, Q, t)


def test_csv_npy_npz_round_trip_exactly(planar, tmp_path):
    tr = _trajectory(planar)
    tr.save(tmp_path / "a.csv")
    back = read_trajectory(tmp_path / "a.csv", planar)
    assert np.array_equal(back.q, tr.q) and np.array_equal(back.t, tr.t)  # 17 digits
    np.save(tmp_path / "a.npy", np.column_stack([tr.t, tr.q]))
    assert np.array_equal(read_trajectory(tmp_path / "a.npy", planar).q, tr.q)
    np.savez(tmp_path / "a.npz", t=tr.t, q=tr.q, joint_names=np.array(planar.joint_names))
    assert np.array_equal(read_trajectory(tmp_path / "a.npz", planar).q, tr.q)


def test_csv_columns_in_any_order(planar, tmp_path):
    tr = _trajectory(planar)
    lines = ["t,joint3,joint1,joint2"] + [
        f"{t:.17g},{q[2]:.17g},{q[0]:.17g},{q[1]:.17g}" for t, q in zip(tr.t, tr.q, strict=True)
    ]
    (tmp_path / "b.csv").write_text("# a comment\n" + "\n".join(lines) + "\n")
    assert np.array_equal(read_trajectory(tmp_path / "b.csv", planar).q, tr.q)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("t,joint1,jointX,joint3\n0,0,0,0\n1,0,0,0\n", ["unknown joint 'jointX'", "joint2"]),
        ("t,joint1,joint2\n0,0,0\n1,0,0\n", ["no column for joint3"]),
        ("t,joint1,joint1,joint2,joint3\n0,0,0,0,0\n1,0,0,0,0\n", ["'joint1' appears twice"]),
        ("joint1,joint2,joint3,t\n0,0,0,0\n1,0,0,0\n", ["must start with t"]),
        ("t,joint1,joint2,joint3\n0,0,0,0\n1,0,nan,0\n", ["line 3 (sample 1)", "'joint2'"]),
        ("t,joint1,joint2,joint3\n0,0,0,0\n1,0,0,0\n1,0,0,0\n", ["not increasing at line 4"]),
        ("t,joint1,joint2,joint3\n0,0,0,0\n1,0,x,0\n", ["line 3", "'x' is not a number"]),
        ("t,joint1,joint2,joint3\n0,0,0,0\n1,0,0\n", ["line 3 has 3 values"]),
        ("t,joint1,joint2,joint3\n0,0,0,0\n", ["1 sample"]),
        ("t,joint1,joint2,joint3\n", ["no samples"]),
    ],
)
def test_bad_csv_is_named(planar, tmp_path, text, words):
    (tmp_path / "bad.csv").write_text(text)
    with pytest.raises(TrajectoryError) as err:
        read_trajectory(tmp_path / "bad.csv", planar)
    message = str(err.value)
    assert "\n" not in message and message.startswith(str(tmp_path / "bad.csv"))
    for w in words:
        assert w in message


def test_start_outside_the_limits_is_refused_and_later_samples_warned(tmp_path):
    arm = ftpin.Arm.from_example("panda")
    Q = np.tile(arm.q_ref, (3, 1))
    Q[0, 3] = 0.5  # panda_joint4's range is [-3.0718, -0.0698]
    with pytest.raises(TrajectoryError, match=r"starts outside the limits of 'panda_joint4'"):
        Trajectory.of(arm, Q, [0, 1, 2])
    Q[0, 3], Q[2, 3] = arm.q_ref[3], 0.5
    with pytest.warns(ftpin.FtpinWarning, match=r"sample 2 is outside the limits"):
        Trajectory.of(arm, Q, [0, 1, 2])


def test_bounds_are_enforced_before_work(planar, tmp_path):
    S = ftpin.limits.MAX_TRAJECTORY_SAMPLES + 1
    with pytest.raises(LimitError, match="MAX_TRAJECTORY_SAMPLES"):
        Trajectory.of(planar, np.zeros((S, 3)), np.arange(S, dtype=float))
    body = "\n".join(f"{k},0,0,0" for k in range(S))
    (tmp_path / "long.csv").write_text("t,joint1,joint2,joint3\n" + body + "\n")
    with pytest.raises(LimitError, match="MAX_TRAJECTORY_SAMPLES"):
        read_trajectory(tmp_path / "long.csv", planar)
    with pytest.raises(LimitError, match="MAX_TRAJECTORY_DURATION"):
        Trajectory.of(planar, np.zeros((2, 3)), [0.0, 1e6])


@pytest.mark.parametrize(
    ("arrays", "words"),
    [
        ({"t": np.arange(3.0)}, ["no array 'q'"]),
        ({"t": np.arange(3.0), "q": np.zeros((3, 2))}, ["need (S,) and (S, 3)"]),
        (
            {"t": np.arange(2.0), "q": np.zeros((2, 3)), "joint_names": np.array(["a", "b", "c"])},
            ["joint_names a, b, c are not the joints"],
        ),
    ],
)
def test_bad_npz_is_named(planar, tmp_path, arrays, words):
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(TrajectoryError) as err:
        read_trajectory(tmp_path / "bad.npz", planar)
    for w in words:
        assert w in str(err.value)


def test_bad_npy_and_suffix(planar, tmp_path):
    np.save(tmp_path / "a.npy", np.zeros((4, 3)))
    with pytest.raises(TrajectoryError, match=r"\(S, 4\): the time"):
        read_trajectory(tmp_path / "a.npy", planar)
    (tmp_path / "a.txt").write_text("t,joint1\n")
    with pytest.raises(TrajectoryError, match=r"unknown trajectory format '\.txt'"):
        read_trajectory(tmp_path / "a.txt", planar)
    with pytest.raises(TrajectoryError, match="not found"):
        read_trajectory(tmp_path / "missing.csv", planar)


def test_traced_path_is_pinocchio_forward_kinematics(planar):
    tr = _trajectory(planar)
    path = ToolPath.traced(planar, tr, "vx,vy")
    for k in range(tr.samples):
        q = tr.q[k]
        a = np.cumsum(q)  # unit links, joints about z: p = sum e^{i(q1+..+qk)}
        z = np.exp(1j * a).sum()
        assert np.allclose(path.positions[k][:2], [z.real, z.imag], atol=1e-12)
    p, R = path.target(0, 0.5)
    assert np.allclose(p, (path.positions[0] + path.positions[1]) / 2)
    angle = np.arctan2(R[1, 0], R[0, 0])
    assert angle == pytest.approx(tr.q[:2].sum(axis=1).mean(), abs=1e-12)
    assert path.progress()[0] == 0.0 and path.progress()[-1] == 1.0


def test_read_path_of_points(tmp_path):
    (tmp_path / "p.csv").write_text("t,x,y\n0,1,0\n1,1.5,0\n3,1.5,0.5\n")
    path = read_path(tmp_path / "p.csv")
    assert path.task.rows == ("vx", "vy")
    assert np.array_equal(path.positions[:, :2], [[1, 0], [1.5, 0], [1.5, 0.5]])
    assert np.allclose(path.progress(), [0, 0.5, 1])
    (tmp_path / "q.csv").write_text("t,x,w\n0,1,0\n1,1.5,0\n")
    with pytest.raises(TrajectoryError, match="two or three of x, y, z"):
        read_path(tmp_path / "q.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (tmp_path / "r.csv").write_text("t,z,x\n0,1,0\n2,1.5,0\n")
        assert read_path(tmp_path / "r.csv").task.rows == ("vz", "vx")
