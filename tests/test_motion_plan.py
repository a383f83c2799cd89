"""plan_trajectory: tracks the path (forward kinematics at every sample), stays within the
limits, is never below the pseudo-inverse motion from the same start, and on the planar 3R
comes within 10 % of the pointwise best over the self-motion manifold (sampled in closed form)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import run

import ftpin
from ftpin.motion import PlanningError, ToolPath, measure_values, plan_trajectory, read_trajectory
from ftpin.robots import planar_3r_urdf


@pytest.fixture(scope="module")
def r3() -> ftpin.Arm:
    return ftpin.Arm.from_urdf(
        planar_3r_urdf().replace('type="revolute"', 'type="continuous"'), tip="tool"
    )


def _points(t: np.ndarray, P: np.ndarray, task: str) -> ToolPath:
    return ToolPath(t, P, np.broadcast_to(np.eye(3), (len(t), 3, 3)).copy(), ftpin.Task.parse(task))


def _self_motion(p: np.ndarray, count: int = 2400) -> np.ndarray:
    """Configurations of the unit 3R with the tool at p: link 3's direction phi sampled, the
    2R inverse kinematics of the wrist point p - e^{i phi} on both elbow branches."""
    phi = np.linspace(-np.pi, np.pi, count, endpoint=False)
    w = p[0] + 1j * p[1] - np.exp(1j * phi)
    ok = np.abs(w) <= 2.0
    c2 = np.clip((np.abs(w) ** 2 - 2.0) / 2.0, -1.0, 1.0)
    out = []
    for sign in (1.0, -1.0):
        q2 = sign * np.arccos(c2)
        q1 = np.angle(w) - np.arctan2(np.sin(q2), 1 + np.cos(q2))
        out.append(np.column_stack([q1, q2, phi - q1 - q2])[ok])
    return np.concatenate(out)


def _best(arm, p, measure):
    Q = _self_motion(p)
    v = np.nanmin(measure_values(arm.jacobian(Q, task="vx,vy"), measure, 1), axis=1)
    k = int(np.nanargmax(v))
    return float(v[k]), Q[k]


def _tool_error(arm, traj, path) -> float:
    rows = list(path.task.indices)
    return max(
        float(np.max(np.abs(arm.tip_placement(q).translation[rows] - p[rows])))
        for q, p in zip(traj.q, path.positions, strict=True)
    )


@pytest.mark.parametrize("measure", ["relative", "sigma"])
def test_planar_3r_plan_is_near_the_pointwise_best(r3, measure):
    S = 60
    s = np.linspace(0, 1, S)
    P = np.zeros((S, 3))
    P[:, 0], P[:, 1] = 1.8 - 1.0 * s, 0.2 + 1.2 * s
    path = _points(4 * s, P, "vx,vy")
    _, q0 = _best(r3, P[0], measure)
    res = plan_trajectory(r3, path, q0, measure=measure, instants=6)
    best = np.array([_best(r3, p, measure)[0] for p in P])
    assert res.planned.worst >= 0.9 * best.min()
    assert np.all(res.planned.index >= 0.9 * best)  # pointwise too
    assert res.planned.worst >= res.baseline.worst
    assert _tool_error(r3, res.trajectory, path) <= 1e-6
    assert (
        res.baseline.trajectory is not None
        and _tool_error(r3, res.baseline.trajectory, path) <= 1e-6
    )
    if measure == "relative":  # the bound (4.37) sqrt(C(1,1)/C(3,1)) = 1/sqrt(3) is the optimum
        assert best.max() <= 1 / np.sqrt(3) + 1e-12 and best.min() > 0.99 / np.sqrt(3)


def test_panda_plan_beats_the_pseudo_inverse_within_limits(panda):
    S = 60
    s = np.linspace(0, 1, S)
    p0 = panda.tip_placement(panda.q_ref).translation
    path = _points(3 * s, p0 + np.outer(s, [0.05, 0.3, -0.15]), "position")
    for measure in ("relative", "sigma"):
        res = plan_trajectory(panda, path, measure=measure, check=False)
        assert res.planned.worst >= res.baseline.worst
        assert res.planned.index.mean() > res.baseline.index.mean()
        Q = res.trajectory.q
        assert np.all(Q >= panda.lower - 1e-9) and np.all(Q <= panda.upper + 1e-9)
        assert _tool_error(panda, res.trajectory, path) <= 1e-6
        # the index it reports is ftpin's (relative) or the locked model's sigma_min (sigma)
        J = panda.jacobian(Q[-1], task="position")
        assert res.planned.index[-1] == pytest.approx(
            np.min(measure_values(J, measure, 1)), rel=1e-9
        )


def test_unreachable_path_and_bad_options(r3):
    S = 5
    P = np.zeros((S, 3))
    P[:, 0] = np.linspace(2.5, 3.5, S)  # leaves the reach (3 m)
    path = _points(np.arange(S, dtype=float), P, "vx,vy")
    with pytest.raises(PlanningError, match="cannot follow the path"):
        plan_trajectory(r3, path, [0.0, 0.4, -0.4], check=False)
    P[:, 0] = 3.2
    with pytest.raises(PlanningError, match="first point"):
        plan_trajectory(r3, _points(np.arange(S, dtype=float), P, "vx,vy"), check=False)
    with pytest.raises(ftpin.FtpinError, match="unknown measure"):
        plan_trajectory(r3, path, measure="size")
    with pytest.raises(ftpin.FtpinError, match="rate must be a positive"):
        plan_trajectory(r3, path, rate=0.0)


def test_cli_plan_writes_a_trajectory_check_reads(capsys, tmp_path):
    arm = ftpin.Arm.from_example("planar3r")
    lines = ["t,x,y"] + [
        f"{0.1 * k:.3f},{1.9 - 0.02 * k:.4f},{0.3 + 0.02 * k:.4f}" for k in range(30)
    ]
    (tmp_path / "path.csv").write_text("\n".join(lines) + "\n")
    out = tmp_path / "planned.csv"
    code, text, err = run(
        capsys,
        "trajectory",
        "plan",
        "planar3r",
        "--path",
        tmp_path / "path.csv",
        "--start-deg",
        "0",
        "40",
        "-60",
        "--instants",
        "5",
        "-o",
        out,
        "--json",
    )
    assert code == 0, err
    data = json.loads(text)
    assert data["planned"]["worst_index"] >= data["pseudo_inverse"]["worst_index"]
    assert data["planned"]["max_error"] <= 1e-6 and data["output"] == str(out)
    traj = read_trajectory(out, arm)
    assert traj.samples == 30
    code, text, err = run(capsys, "trajectory", "check", "planar3r", out, "--instants", "3")
    assert code == 0 and "joint1" in text
    # the planned motion's own path, re-planned from its first sample
    code, text, err = run(
        capsys, "trajectory", "plan", "planar3r", "--path", out, "-o", tmp_path / "again.csv"
    )
    assert code == 0, err
    for argv, words in (
        (["-o", tmp_path / "x.txt"], "must end in .csv"),
        (["-o", out], "exists"),
        (["-o", tmp_path / "y.csv", "--task", "vx,vy"], "has its task in its header"),
        (["-o", tmp_path / "z.csv", "--start-deg", "0", "0"], "3 joints"),
    ):
        code, text, err = run(
            capsys, "trajectory", "plan", "planar3r", "--path", tmp_path / "path.csv", *argv
        )
        assert code == 2 and words in err and err.count("\n") == 1, (argv, err)
