"""``ftpin analyze --gravity / --rates`` (docs/theory.md §9): the holding torques, margins and
arrest of each failure, and the tool velocity jump of each locked set.

Independent sources: the closed forms of the planar 3R of uniform rods (holding torques
m g l (2.5 c1 + 1.5 c12 + 0.5 c123), ...; the tool velocity of joint j's rate, the tool's
position relative to joint j turned by 90°), Pinocchio's RNEA and frame Jacobian called
directly on the Panda, and a brute force over the vertices of the torque box for the arrest
interval.
"""

from __future__ import annotations

from itertools import product
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from cli_helpers import run, run_json, write_planar_3r

import ftpin

G = 9.81
Q3 = (0.3, -1.1, 0.7)  # [rad]


def planar_holding(q: tuple[float, ...], m: float = 10.0, length: float = 1.0) -> np.ndarray:
    """g(q) of three uniform rods of mass m, length l, under gravity -y (in the plane)."""
    c1, c12, c123 = np.cos(q[0]), np.cos(q[0] + q[1]), np.cos(sum(q))
    return m * G * length * np.array([2.5 * c1 + 1.5 * c12 + 0.5 * c123, 1.5 * c12 + 0.5 * c123,
                                      0.5 * c123])  # fmt: skip


def planar_points(q: tuple[float, ...]) -> np.ndarray:
    """Joint 1, 2, 3 and the tool in the plane [m] (links of 1 m)."""
    a = np.cumsum(q)
    pts = [np.zeros(2)]
    for k in range(3):
        pts.append(pts[-1] + np.array([np.cos(a[k]), np.sin(a[k])]))
    return np.array(pts)


def test_holding_torques_and_margins_of_the_planar_3r_closed_form(capsys, tmp_path: Path) -> None:
    p = write_planar_3r(tmp_path)
    q = [str(v) for v in Q3]
    out = run_json(capsys, ["analyze", str(p), "--tip", "tool", "--task", "vx,vy", "--q", *q,
                            "-f", "1", "--gravity", "0,-9.81,0", "--json"])  # fmt: skip
    g = out["gravity"]
    tau = planar_holding(Q3)
    np.testing.assert_allclose(g["torque"], tau, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(g["margin"], 100 - np.abs(tau), rtol=1e-12)
    rows = {(tuple(r["locked"]), tuple(r["free"])): r for r in g["failures"]}
    mu = 1 - np.abs(tau) / 100
    assert rows[((), ())]["holding_margin"] == pytest.approx(mu.min(), rel=1e-12)
    for k in range(3):
        r = rows[((f"joint{k + 1}",), ())]
        assert r["holding_margin"] == pytest.approx(np.delete(mu, k).min(), rel=1e-12)
        assert r["holds"] == bool(np.delete(mu, k).min() >= 0)
    assert rows[((), ())]["holds"] is bool(mu.min() >= 0) is False  # joint 1 cannot hold


def test_arrest_interval_is_the_torque_box_brute_force(capsys, tmp_path: Path) -> None:
    """q̈_F = (H⁻¹ (τ − g))_F at rest with τ_F = 0: the extremes over the box |τ_j| <= 100 of
    the healthy joints are at its vertices."""
    p = write_planar_3r(tmp_path)
    q = [str(v) for v in Q3]
    out = run_json(capsys, ["analyze", str(p), "--tip", "tool", "--task", "vx,vy", "--q", *q,
                            "-f", "1", "--gravity", "0,-9.81,0", "--json"])  # fmt: skip
    arm = ftpin.Arm.from_urdf(p.read_text(), tip="tool")
    H = pin.crba(arm.model, arm.model.createData(), np.array(Q3))
    H = np.triu(H) + np.triu(H, 1).T
    tau_g = planar_holding(Q3)
    for r in out["gravity"]["failures"]:
        if len(r["free"]) != 1:
            continue
        f = int(r["free"][0][-1]) - 1
        healthy = [j for j in range(3) if j != f]
        acc = []
        for signs in product((-1.0, 1.0), repeat=2):
            tau = np.zeros(3)
            tau[healthy] = 100 * np.array(signs)
            acc.append(np.linalg.solve(H, tau - tau_g)[f])
        assert r["lower"][0] == pytest.approx(min(acc), rel=1e-10)
        assert r["upper"][0] == pytest.approx(max(acc), rel=1e-10)
        assert r["arrestable"][0] == (min(acc) < 0 < max(acc))


def test_velocity_jump_of_the_planar_3r_closed_form(capsys, tmp_path: Path) -> None:
    p = write_planar_3r(tmp_path)
    q, qd = [str(v) for v in Q3], np.array([0.4, -1.5, 2.0])
    out = run_json(capsys, ["analyze", str(p), "--tip", "tool", "--task", "vx,vy", "--q", *q,
                            "-f", "2", "--rates", *map(str, qd), "--json"])  # fmt: skip
    pts = planar_points(Q3)
    col = [np.array([-(pts[3] - pts[j])[1], (pts[3] - pts[j])[0]]) for j in range(3)]
    sizes = {}
    for r in out["velocity_jump"]["sets"]:
        S = [int(j[-1]) - 1 for j in r["locked"]]
        v = sum(col[j] * qd[j] for j in S)
        np.testing.assert_allclose(r["jump"][:2], v, atol=1e-12)
        np.testing.assert_allclose(r["jump"][2:5], 0, atol=1e-12)
        assert r["jump"][5] == pytest.approx(qd[S].sum(), abs=1e-12)
        sizes[tuple(r["locked"])] = np.linalg.norm(v)
    assert len(sizes) == 3 + 3
    assert tuple(out["velocity_jump"]["worst_linear"]) == max(sizes, key=sizes.get)


def test_panda_against_rnea_and_the_frame_jacobian(capsys, panda) -> None:
    q = panda.sample(1, seed=8)[0]
    qd = np.linspace(-1, 1, 7)
    out = run_json(capsys, ["analyze", "panda", "--q", *map(str, q), "-f", "1", "--gravity",
                            "--rates", *map(str, qd), "--json"])  # fmt: skip
    model = panda.model.copy()
    data = model.createData()
    P = panda.to_pinocchio(q)
    tau = pin.rnea(model, data, P, np.zeros(model.nv), np.zeros(model.nv))
    cols = panda.velocity_columns
    np.testing.assert_allclose(out["gravity"]["torque"], tau[cols], rtol=1e-10, atol=1e-10)
    assert out["gravity"]["vector"] == [0, 0, -9.81]
    J = pin.computeFrameJacobian(model, data, P, panda.tip_id, pin.LOCAL_WORLD_ALIGNED)[:, cols]
    for r in out["velocity_jump"]["sets"]:
        (j,) = panda.joint_indices(r["locked"])
        np.testing.assert_allclose(r["jump"], J[:, j] * qd[j], atol=1e-12)


def test_text_output_names_each_failure(capsys, tmp_path: Path) -> None:
    p = write_planar_3r(tmp_path)
    code, out, _ = run(capsys, "analyze", p, "--tip", "tool", "--task", "vx,vy", "--q", *Q3,
                       "-f", "1", "--gravity", "0,-9.81,0", "--rates", 1, 1, 1)  # fmt: skip
    assert code == 0
    assert "holding torque" in out and "locked joint2" in out and "free joint3" in out
    assert "tool velocity jump" in out and "worst:" in out


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--gravity", "0,0,nan"], ["gravity", "3 finite numbers"]),
        (["--gravity", "0,-9.81"], ["gravity", "3 finite numbers"]),
        (["--gravity", "a,b,c"], ["gravity", "3 finite numbers"]),
        (["--rates", "1", "2"], ["--rates", "joint1, joint2, joint3", "got 2"]),
        (["--rates", "1", "x", "2"], ["--rates", "not all numbers"]),
        (["--rates", "1", "inf", "2"], ["--rates", "finite"]),
        (["--samples", "10", "--gravity"], ["--gravity", "one configuration"]),
        (["--samples", "10", "--rates", "1", "1", "1"], ["--rates", "one configuration"]),
    ],
)
def test_bad_gravity_and_rates_are_one_line_exit_2(capsys, tmp_path: Path, argv, words) -> None:
    p = write_planar_3r(tmp_path)
    code, out, err = run(capsys, "analyze", p, "--tip", "tool", "--task", "vx,vy", *argv)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    for w in words:
        assert w in err, (w, err)


def test_gravity_needs_inertia(capsys, tmp_path: Path) -> None:
    p = write_planar_3r(tmp_path, with_inertia=False)
    code, _, err = run(capsys, "analyze", p, "--tip", "tool", "--task", "vx,vy", "--gravity")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "inertia" in err, err


# --------------------------------------------------------------------------- maps
def test_map_of_holding_margin_and_torque_is_the_closed_form(capsys, tmp_path: Path) -> None:
    p = write_planar_3r(tmp_path)
    npz = tmp_path / "h.npz"
    code, out, err = run(capsys, "map", p, "--tip", "tool", "--task", "vx,vy", "--joints",
                         "joint1", "joint2", "--index", "holding_margin:joint1", "--grid", "5",
                         "4", "--gravity", "0,-9.81,0", "--npz", npz, "--q", *Q3)  # fmt: skip
    assert code == 0, err
    assert "holding margin under gravity, joint1" in out
    d = np.load(npz)
    for i, y in enumerate(d["y"]):
        for j, x in enumerate(d["x"]):
            tau = planar_holding((x, y, Q3[2]))
            want = np.min(1 - np.abs(tau[1:]) / 100)  # joint1's brake holds its share
            assert d["values"][i, j] == pytest.approx(want, rel=1e-12, abs=1e-14)
    arm = ftpin.Arm.from_urdf(p.read_text(), tip="tool")
    cmap = ftpin.configuration_map(arm, "holding_torque:joint2", ["joint2", "joint3"], grid=3,
                                   q=Q3, gravity=(0, -9.81, 0))  # fmt: skip
    for i, y in enumerate(cmap.y):
        for j, x in enumerate(cmap.x):
            want = planar_holding((Q3[0], x, y))[1]
            assert cmap.values[i, j] == pytest.approx(want, rel=1e-12, abs=1e-12)
    assert cmap.unit == "N m" and d["values_unit"] == "1"
    # gravity along the joint axes: nothing to hold, the margin is 1 everywhere
    flat = ftpin.configuration_map(arm, "holding_margin", ["joint2", "joint3"], grid=3, q=Q3)
    np.testing.assert_allclose(flat.values, 1.0, atol=1e-12)


def test_map_of_arrest_margin_is_the_torque_box_brute_force(tmp_path: Path) -> None:
    arm = ftpin.Arm.from_urdf(write_planar_3r(tmp_path).read_text(), tip="tool")
    cmap = ftpin.configuration_map(arm, "arrest_margin:joint3", ["joint1", "joint2"], grid=3,
                                   q=Q3, gravity=(0, -9.81, 0))  # fmt: skip
    data = arm.model.createData()
    for i, y in enumerate(cmap.y):
        for j, x in enumerate(cmap.x):
            q = np.array([x, y, Q3[2]])
            H = pin.crba(arm.model, data, q)
            H = np.triu(H) + np.triu(H, 1).T
            acc = [np.linalg.solve(H, np.array([a, b, 0.0]) - planar_holding(tuple(q)))[2]
                   for a, b in product((-100.0, 100.0), repeat=2)]  # fmt: skip
            assert cmap.values[i, j] == pytest.approx(min(-min(acc), max(acc)), rel=1e-10)
    assert cmap.unit == "rad/s^2"


def test_map_physics_refusals(capsys, tmp_path: Path) -> None:
    p = write_planar_3r(tmp_path)
    arm = ftpin.Arm.from_urdf(p.read_text(), tip="tool")
    with pytest.raises(ftpin.FtpinError, match="gravity changes only the physics indices"):
        ftpin.configuration_map(arm, "manipulability", ["joint1", "joint2"], gravity=(0, 0, -1))
    with pytest.raises(ftpin.PhysicsError, match="3 finite numbers"):
        ftpin.configuration_map(arm, "holding_margin", ["joint1", "joint2"], gravity=(0, 0, np.nan))
    with pytest.raises(ftpin.FtpinError, match="names one joint"):
        ftpin.configuration_map(arm, "holding_torque:joint1+joint2", ["joint1", "joint2"])
    with pytest.raises(ftpin.FtpinError, match="not to 'holding_margin'"):
        ftpin.configuration_map(arm, "holding_margin", ["joint1", "joint2"], weighted="effort")
    npz = tmp_path / "m.npz"
    argv = ["--joints", "joint1", "joint2", "--index", "holding_margin", "--npz", npz]
    code, _, err = run(capsys, "map", p, "--tip", "tool", "--gravity", "0,nan,0", *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1 and not npz.exists(), err


# --------------------------------------------------------------------------- trajectories
def _quadratic(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """q(t) = a + b t + c t² and its exact rate b + 2 c t [rad, rad/s]."""
    a, b, c = np.array([0.2, -0.9, 0.6]), np.array([0.3, 0.1, -0.4]), np.array([-0.2, 0.25, 0.3])
    return a + np.outer(t, b) + np.outer(t**2, c), b + 2 * np.outer(t, c)


def test_trajectory_rates_are_exact_for_a_quadratic_motion_on_uneven_times() -> None:
    arm = ftpin.Arm.from_example("planar3r")
    t = np.array([0.0, 0.1, 0.35, 0.4, 0.8, 1.3, 1.35, 2.0])
    Q, V = _quadratic(t)
    traj = ftpin.motion.Trajectory.of(arm, Q, t)
    np.testing.assert_allclose(traj.rates, V, atol=1e-12)
    two = ftpin.motion.Trajectory.of(arm, Q[:2], t[:2])  # first order: the chord
    np.testing.assert_allclose(two.rates, np.tile((Q[1] - Q[0]) / t[1], (2, 1)), atol=1e-12)


def test_trajectory_check_jump_is_the_closed_form_at_every_instant(capsys, tmp_path) -> None:
    arm = ftpin.Arm.from_example("planar3r")
    t = np.linspace(0.0, 1.0, 12) ** 1.5  # uneven
    Q, V = _quadratic(t)
    path = tmp_path / "tr.csv"
    ftpin.motion.Trajectory.of(arm, Q, t).save(path)
    out = run_json(capsys, ["trajectory", "check", "planar3r", str(path), "--jump", "--json",
                            "--instants", "6"])  # fmt: skip
    inst = out["instants"]
    jumps = out["velocity_jump"]
    best = (-1.0, None, None)
    for r in jumps["sets"]:
        (j,) = [int(x[-1]) - 1 for x in r["locked"]]
        want = []
        for k in inst:
            pts = planar_points(tuple(Q[k]))
            d = pts[3] - pts[j]
            want.append(np.hypot(d[0], d[1]) * abs(V[k, j]))
        np.testing.assert_allclose(r["linear"], want, rtol=1e-10)
        np.testing.assert_allclose(r["angular"], np.abs(V[inst, j]), rtol=1e-10)
        assert r["worst_linear_instant"] == inst[int(np.argmax(want))]
        if max(want) > best[0]:
            best = (max(want), r["locked"], inst[int(np.argmax(want))])
    assert jumps["worst"] == {
        "locked": best[1],
        "instant": best[2],
        "linear": pytest.approx(best[0]),
    }
    code, text, _ = run(capsys, "trajectory", "check", "planar3r", path, "--jump", "--instants", 4)
    assert code == 0 and "tool velocity jump" in text and "worst: joint" in text


# --------------------------------------------------------------------------- views
def test_view_gravity_animates_the_free_fall_and_shows_the_holding_torques(tmp_path) -> None:
    """From rest the free fall is q(t) = q0 + q̈0 t²/2 + O(t⁴) (the jerk is 0 at rest: at
    30 fps the t⁴ term is 0.9 % of the first frame, at 240 fps 1.4e-4 of it), with
    q̈0 = H⁻¹ (τ − g) = −H⁻¹[:, F] g_F when the healthy joints keep τ = g: the first frame
    against that, with H from Pinocchio's CRBA and g from the closed form."""
    from ftpin.viz import FailureScene

    arm = ftpin.Arm.from_urdf(write_planar_3r(tmp_path).read_text(), tip="tool")
    q0 = np.array(Q3)
    scene = FailureScene(arm, q0, locked=["joint1"], free=["joint3"], task="vx,vy",
                         gravity=(0, -9.81, 0), swing_duration=0.1, fps=240)  # fmt: skip
    H = pin.crba(arm.model, arm.model.createData(), q0)
    H = np.triu(H) + np.triu(H, 1).T
    g = planar_holding(Q3)
    R = [1, 2]  # joint1 braked: the arm of joints 2, 3
    qdd = np.zeros(3)
    qdd[R] = -np.linalg.solve(H[np.ix_(R, R)], np.array([0.0, g[2]]))
    k = round(scene.swing_start * scene.fps) + 1
    t = 1 / scene.fps
    np.testing.assert_allclose(scene.animation_q[k] - q0, 0.5 * qdd * t**2, rtol=3e-4, atol=1e-15)
    assert scene.animation_q[k][0] == q0[0]  # the brake holds joint 1
    text = str(scene.summary)
    assert "free fall under gravity (0, -9.81, 0)" in text
    for name, tau in zip(arm.joint_names, g, strict=True):
        assert f"{name} {tau:.3g}/100" in text
    mu = np.min(1 - np.abs(g[1:]) / 100)
    assert f"mu = min over the healthy joints of 1 - |tau|/tau_max = {mu:.3g}" in text


def test_cli_view_gravity(capsys, tmp_path) -> None:
    p = write_planar_3r(tmp_path)
    out = tmp_path / "v.html"
    code, text, err = run(capsys, "view", p, "--tip", "tool", "--task", "vx,vy", "--free",
                          "joint3", "--gravity", "0,-9.81,0", "--swing-time", "0.3", "--q", *Q3,
                          "--html", out)  # fmt: skip
    assert code == 0 and out.is_file(), err
    assert "free fall under gravity" in text and "holding margin mu" in text
    code, _, err = run(capsys, "view", p, "--tip", "tool", "--free", "joint3", "--gravity",
                       "0,inf,0", "--html", tmp_path / "w.html")  # fmt: skip
    assert code == 2 and len(err.strip().splitlines()) == 1 and "gravity" in err
    assert not (tmp_path / "w.html").exists()
