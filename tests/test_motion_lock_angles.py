"""Safe lock angles against closed forms: the unit planar 3R, whose arm after one lock is a
2R reaching an annulus (and after two a 1R reaching a circle); on the Panda every
configuration found is checked by Pinocchio's forward kinematics."""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest
from cli_helpers import run

import ftpin
from ftpin.limits import LimitError
from ftpin.motion import ToolPath, Trajectory, safe_lock_angles, task_points
from ftpin.motion.lock_angles import OUT_OF_REACH, REACHED, SAFE, UNSAFE
from ftpin.robots import planar_3r_urdf


@pytest.fixture(scope="module")
def r3() -> ftpin.Arm:
    """The unit planar 3R with full-circle (continuous) joints."""
    return ftpin.Arm.from_urdf(
        planar_3r_urdf().replace('type="revolute"', 'type="continuous"'), tip="tool"
    )


def _margin(z: np.ndarray, k: int, th: float) -> np.ndarray:
    """Signed distance of the points z inside the annulus of joint k locked at th (unit links:
    joint 1 centre e^{i th}, radii 0..2; joints 2, 3 centre 0, radii |a - 1|..a + 1 with
    a = |1 + e^{i th}|)."""
    if k == 0:
        d, inner, outer = np.abs(z - np.exp(1j * th)), 0.0, 2.0
    else:
        a = abs(1 + np.exp(1j * th))
        d, inner, outer = np.abs(z), abs(a - 1), a + 1
    return np.minimum(d - inner, outer - d)


def test_planar_3r_safe_exactly_where_every_point_is_inside_its_annulus(r3):
    s = np.linspace(0, 1, 24)
    P = np.column_stack([1.5 + 0.4 * np.cos(2.5 * s), 0.2 + 0.9 * s, np.zeros(s.size)])
    res = safe_lock_angles(r3, P, task="vx,vy", failures=2)
    assert res.failure_sets[:3] == (("joint1",), ("joint2",), ("joint3",))
    z = P[:, 0] + 1j * P[:, 1]
    compared = 0
    for k in range(3):
        assert res.angles[k].shape == (72, 1)  # 5 degree steps over the full circle
        for th, status, code in zip(res.angles[k][:, 0], res.status[k], res.reach[k], strict=True):
            m = _margin(z, k, th)
            clear = np.abs(m) > 1e-3  # off a boundary, where the closed form is unambiguous
            assert np.all(code[clear] == np.where(m[clear] > 0, REACHED, OUT_OF_REACH))
            if np.all(clear):
                compared += 1
                assert status == (SAFE if m.min() > 0 else UNSAFE), (k, th, m.min())
    assert compared > 200
    counts = [np.bincount(res.status[k], minlength=3) for k in range(3)]
    assert all(c[SAFE] > 5 and c[UNSAFE] > 5 for c in counts)
    # the safe intervals are the maximal runs of safe angles, safe by the closed form at
    # both ends and not one step beyond
    step = 2 * math.pi / 72
    for k in range(3):
        runs = res.intervals(k)
        assert runs
        for lo, hi in runs:
            assert _margin(z, k, lo).min() > 0 and _margin(z, k, hi).min() > 0
            assert _margin(z, k, lo - step).min() < 0 and _margin(z, k, hi + step).min() < 0
    # two locks leave one joint, whose tool point runs on a circle: no pair is safe
    assert all(not np.any(st == SAFE) for st in res.status[3:]) and len(res.status) == 6
    # every configuration found reaches its point with the joint at its lock angle
    for k in range(3):
        j, x = np.nonzero(res.reach[k] == REACHED)
        q = res.configurations[k][j, x]
        assert np.all(q[:, k] == res.angles[k][j, 0])
        tips = np.array([r3.tip_placement(v).translation[:2] for v in q[::17]])
        assert np.abs(tips - P[x[::17], :2]).max() <= 1e-6


def test_panda_path_configurations_are_pinocchio_solutions():
    arm = ftpin.Arm.from_example("panda")
    s = np.linspace(0, 1, 12)[:, None]
    Q = arm.q_ref + s * np.array([0.5, 0.3, -0.4, 0.5, 0.3, 0.4, 0.2])
    path = ToolPath.traced(arm, Trajectory.of(arm, Q, s[:, 0]), "position")
    res = safe_lock_angles(arm, path, step=math.radians(20))
    model, data = arm.model, arm.model.createData()
    for i, (k,) in enumerate(tuple(arm.joint_names.index(j) for j in F) for F in res.failure_sets):
        j, x = np.nonzero(res.reach[i] == REACHED)
        assert j.size > 0
        q = res.configurations[i][j, x]
        assert np.all(q[:, k] == res.angles[i][j, 0])
        assert np.all((q >= arm.lower - 1e-12) & (q <= arm.upper + 1e-12))
        for v, p in zip(q[::7], path.positions[x[::7]], strict=True):
            pin.forwardKinematics(model, data, arm.to_pinocchio(v))
            tip = pin.updateFramePlacement(model, data, arm.tip_id).translation
            assert np.linalg.norm(tip - p) <= 1e-6
    # joint 7's axis passes through the tool point: locking it anywhere leaves the path
    # reachable (the path is the arm's own), so every angle of it is safe
    assert np.all(res.status[6] == SAFE)
    # locked at its start value, a joint leaves the start of the path reachable
    assert np.all(res.share(0) > 0)


def test_points_from_files_and_boxes(r3, tmp_path):
    box = task_points(r3, "0.5:1.5,0:1", resolution=0.5)
    assert box.positions.shape == (9, 3) and box.task.rows == ("vx", "vy")
    assert task_points(r3, "0:1,0:2,0:0").task.rows == ("vx", "vy", "vz")
    t = np.linspace(0, 1, 5)
    traj = Trajectory.of(r3, np.column_stack([t, 0.5 + t, -t]), t)
    traj.save(tmp_path / "traj.csv")
    traced = task_points(r3, tmp_path / "traj.csv")
    assert np.allclose(traced.positions, ToolPath.traced(r3, traj, "vx,vy").positions)
    (tmp_path / "path.csv").write_text("t,x,y\n0,1.5,0\n1,1.5,0.5\n")
    assert task_points(r3, tmp_path / "path.csv").positions[:, :2].tolist() == [
        [1.5, 0.0],
        [1.5, 0.5],
    ]
    for bad, word in (("0:1", "give x0:x1,y0:y1"), ("1:0,0:1", "lo <= hi"), ("a:b,0:1", "x0:x1")):
        with pytest.raises(ftpin.FtpinError, match=word):
            task_points(r3, bad)
    with pytest.raises(ftpin.FtpinError, match="positive length"):
        task_points(r3, "0:1,0:1", resolution=-1.0)
    with pytest.raises(LimitError, match="MAX_LOCK_TESTS"):
        task_points(r3, "0:100,0:100", resolution=0.01)
    with pytest.raises(ftpin.FailureSetError, match="1 or 2"):
        safe_lock_angles(r3, box, failures=3)
    with pytest.raises(ftpin.FtpinError, match="positional rows"):
        safe_lock_angles(r3, box.positions, task="vx,wz")
    with pytest.raises(LimitError, match="MAX_LOCK_TESTS"):
        safe_lock_angles(r3, np.zeros((20_000, 3)), failures=2)
    for bad, word in (({"step": 0.0}, "step"), ({"step": True}, "step"), ({"tol": -1}, "tol")):
        with pytest.raises(ftpin.FtpinError, match=word):
            safe_lock_angles(r3, box, **bad)
    with pytest.raises(ftpin.FtpinError, match="seed"):
        safe_lock_angles(r3, box, seed=-1)


def test_cli_table_json_png_workspace_file_and_one_line_errors(capsys, tmp_path):
    limits = "joint1=-20:20,joint2=-100:100,joint3=-110:110"
    code, out, err = run(
        capsys, "workspace", "planar3r", "--limits", limits, "--resolution", "0.2",
        "--npz", tmp_path / "ws.npz", "--no-progress",
    )  # fmt: skip
    assert code == 0, err
    code, out, err = run(
        capsys, "workspace", "planar3r", "--safe-lock-angles", tmp_path / "ws.npz", "--json",
        "--png", tmp_path / "sla.png", "-o", tmp_path / "sla.json",
    )  # fmt: skip
    assert code == 0, err
    data = json.loads(out)
    assert data == json.loads((tmp_path / "sla.json").read_text())
    assert data["failure_sets"] == ["joint1", "joint2", "joint3"] and data["points"] > 10
    assert (tmp_path / "sla.png").read_bytes()[:4] == b"\x89PNG"
    # the FTW's cells are tolerant to every lock angle within the artificial limits, so
    # those angles are safe (up to the cells' centres and the grid's resolution)
    j1 = data["sets"]["joint1"]
    inside = [s for a, s in zip(j1["angles"], j1["status"], strict=True) if abs(a[0]) < 0.3]
    assert inside and set(inside) == {"safe"}
    code, out, err = run(capsys, "workspace", "planar3r", "--safe-lock-angles", "0.5:1.5,0:1")
    assert code == 0 and "joint2: safe" in out
    for args, word in (
        (["--safe-lock-angles", "1:0,0:1"], "lo <= hi"),
        (["--safe-lock-angles", tmp_path / "none.csv"], "not found"),
        (["--safe-lock-angles", "0:1,0:1", "--limits", "joint1=-1:1"], "takes no --limits"),
        (["--safe-lock-angles", "0:1,0:1", "--png", tmp_path / "sla.png"], "exists"),
    ):
        code, out, err = run(capsys, "workspace", "planar3r", *args)
        assert code == 2 and out == "" and word in err and err.count("\n") == 1, (args, err)
    code, out, err = run(
        capsys, "workspace", "optimize", "planar3r", "--safe-lock-angles", "0:1,0:1"
    )
    assert code == 2 and "takes no optimize" in err and err.count("\n") == 1


def test_prismatic_lock_values_are_shown_in_metres_where_the_closed_form_puts_them(tmp_path):
    """A slider (0..1 m along x) carrying a unit 2R: locked at s, the 2R reaches the disc of
    radius 2 about (s, 0), so the points are all reachable exactly for s > 2.4 - sqrt(4 - 0.3^2)."""
    import matplotlib.image

    urdf = planar_3r_urdf().replace('type="revolute"', 'type="continuous"')
    urdf = urdf.replace(
        '<joint name="joint1" type="continuous"><parent link="base_link"/><child link="link1"/>'
        '<origin xyz="0.0 0 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-3.141592653589793" upper="3.141592653589793"',
        '<joint name="joint1" type="prismatic"><parent link="base_link"/><child link="link1"/>'
        '<origin xyz="0.0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1"',
    ).replace(
        '<origin xyz="1.0 0 0"/><axis xyz="0 0 1"/>', '<origin xyz="0 0 0"/><axis xyz="0 0 1"/>', 1
    )
    arm = ftpin.Arm.from_urdf(urdf, tip="tool")
    assert arm.joint_types[0] == "prismatic"
    res = safe_lock_angles(arm, [[2.2, 0.0, 0.0], [2.4, 0.3, 0.0]], task="vx,vy")
    (first, last), *rest = res.intervals(0)
    s = res.angles[0][:, 0]
    assert not rest and last == pytest.approx(1.0)
    assert 2.4 - math.sqrt(4 - 0.09) <= first <= 2.4 - math.sqrt(4 - 0.09) + (s[1] - s[0]) + 1e-9
    line = next(x for x in res.summary().splitlines() if x.strip().startswith("joint1:"))
    assert f"{first:.4g}:{last:.4g} m" in line, line  # metres, not degrees of a length
    res.plot(tmp_path / "locks.png")
    assert matplotlib.image.imread(tmp_path / "locks.png").ndim == 3
