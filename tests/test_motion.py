"""Tests of ftpin.viz.motion: self-motion with the tool held still, free-swinging joints, and
their limits. Checked against Pinocchio models built anew from the URDF, SciPy integration
of H_FF qdd = -b_F and energy conservation."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from viz_helpers import chain_urdf, full_q, generic_q, independent_tool

from ftpin.arm import Arm
from ftpin.errors import DynamicsUnavailableError, FtpinError
from ftpin.viz import FailureScene, free_swing, self_motion


def test_self_motion_holds_tool_and_locked_joints(chain: Arm) -> None:
    q = generic_q(8)
    scene = FailureScene(chain, q, locked=["joint6"])  # 7 working joints, r = 1
    sm = scene.self_motion
    assert sm is not None and sm.possible and sm.redundancy == 1
    assert len(sm.q) > 60
    model, data, fid = independent_tool(chain)
    pin.framesForwardKinematics(model, data, full_q(model, chain, q))
    T0 = data.oMf[fid].copy()
    moved = 0.0
    for qk in sm.q:
        pin.framesForwardKinematics(model, data, full_q(model, chain, qk))
        T = data.oMf[fid]
        assert np.linalg.norm(T.translation - T0.translation) < 1e-6
        assert np.linalg.norm(pin.log3(T.rotation @ T0.rotation.T)) < 1e-6
        assert qk[5] == q[5]  # the locked joint never moves, bit for bit
        moved = max(moved, float(np.linalg.norm(qk - q)))
    assert moved > 0.3  # and the others really move

    # what the page animates: the keyframes of the tool's parent joint node
    anim = scene.animation()
    assert anim is not None
    clip = next(a["clip"] for a in anim["animations"] if a["path"].endswith("j08_joint8"))
    tracks = {t["name"]: t["keys"] for t in clip["tracks"]}
    tip_in_joint = model.frames[fid].placement
    for kp, kq in zip(tracks[".position"], tracks[".quaternion"], strict=True):
        x, y, z, w = kq["value"]
        oMi = pin.SE3(pin.Quaternion(w, x, y, z).toRotationMatrix(), np.array(kp["value"]))
        T = oMi * tip_in_joint
        assert np.linalg.norm(T.translation - T0.translation) < 1e-6
        assert np.linalg.norm(pin.log3(T.rotation @ T0.rotation.T)) < 1e-6


def test_self_motion_position_task_panda(panda: Arm) -> None:
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.6])
    sm = self_motion(panda, q, ["panda_joint4"], task="position")
    assert sm.redundancy == 3
    model, data, fid = independent_tool(panda, panda.tip)
    p0 = None
    for qk in sm.q:
        pin.framesForwardKinematics(model, data, full_q(model, panda, qk))
        p = data.oMf[fid].translation.copy()
        p0 = p if p0 is None else p0
        assert np.linalg.norm(p - p0) < 1e-6
        assert qk[3] == q[3]


def test_no_self_motion_without_redundancy(panda: Arm) -> None:
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.6])
    sm = self_motion(panda, q, ["panda_joint4"])  # 6 joints, 6 rows: r = 0
    assert not sm.possible and sm.redundancy == 0 and len(sm.q) == 1
    assert "no self-motion" in sm.note


def test_free_swing_matches_independent_integration(chain: Arm) -> None:
    from scipy.integrate import solve_ivp

    q = generic_q(8)
    F = [chain.joint_index("joint2")]
    fs = free_swing(chain, q, ["joint2"], duration=0.6, fps=50)
    assert not fs.stops
    model = pin.buildModelFromXML(chain.urdf_xml)
    data = model.createData()
    cols = [model.joints[model.getJointId(j)].idx_v for j in chain.joint_names]
    f = cols[F[0]]

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        qq = q.copy()
        qq[F[0]] = x[0]
        qf = full_q(model, chain, qq)
        v = np.zeros(model.nv)
        v[f] = x[1]
        H = pin.crba(model, data, qf)
        H = np.triu(H) + np.triu(H, 1).T
        b = pin.nonLinearEffects(model, data, qf, v)
        return np.array([x[1], -b[f] / H[f, f]])  # H_FF qdd_F + b_F = 0, others held

    sol = solve_ivp(rhs, (0, fs.times[-1]), [q[F[0]], 0.0], t_eval=fs.times, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(fs.q[:, F[0]], sol.y[0], atol=1e-7)
    np.testing.assert_allclose(fs.v[:, 0], sol.y[1], atol=1e-6)
    held = [i for i in range(8) if i not in F]
    assert np.all(fs.q[:, held] == q[held])
    assert abs(fs.q[-1, F[0]] - q[F[0]]) > 0.05  # it really falls
    # energy is conserved (no damping, no stop)
    assert np.ptp(fs.energy) < 1e-7 * max(1.0, abs(fs.energy[0]))


def test_free_swing_two_joints_conserves_energy(panda: Arm) -> None:
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.6])
    # 0.3 s: joint 6 swings 1.4 rad but stays short of its limit (at 0.5 s it hits the stop,
    # which takes energy out, and the energy check would not apply)
    fs = free_swing(panda, q, ["panda_joint6", "panda_joint7"], duration=0.3)
    assert not fs.stops
    assert np.ptp(fs.q[:, 5]) > 1.0  # it really falls
    assert np.ptp(fs.energy) < 1e-6 * max(1.0, abs(fs.energy[0]))
    assert np.all(fs.q[:, :5] == q[:5])


def test_free_swing_stops_inelastically_at_the_joint_limit(panda: Arm) -> None:
    # joint 6 swings through the bottom and reaches its lower limit between two frames
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.6])
    fs = free_swing(panda, q, ["panda_joint6", "panda_joint7"], duration=0.5)
    assert fs.stops == ("panda_joint6",)
    lower = float(
        re.search(r'name="panda_joint6".*?lower="([^"]+)"', panda.urdf_xml, re.S).group(1)  # type: ignore[union-attr]
    )
    assert np.all(fs.q[:, 5] >= lower)
    k = int(np.argmin(fs.q[:, 5]))  # first frame after the stop
    assert 0 < k < len(fs.q) - 1 and fs.q[k, 5] - lower < 0.05
    # energy is conserved before and after the stop; the stop takes some out (inelastic)
    E, E0 = fs.energy, abs(fs.energy[0])
    assert np.ptp(E[:k]) < 1e-6 * E0 and np.ptp(E[k:]) < 1e-6 * E0
    assert E[k - 1] - E[k] > 1e-3 * E0


def test_free_swing_needs_dynamics() -> None:
    xml = re.sub(r"<inertial>.*?</inertial>", "", chain_urdf(), flags=re.S)
    arm = Arm.from_urdf(xml, tip="tool")
    assert not arm.has_dynamics
    with pytest.raises(DynamicsUnavailableError):
        free_swing(arm, generic_q(8), ["joint2"])
    scene = FailureScene(arm, generic_q(8), free=["joint2"])  # still drawn, without the fall
    assert scene.free_swing is None
    assert "no free-swinging simulation" in scene.summary.swing


def test_free_swing_of_an_arm_whose_joint_is_named_like_a_link() -> None:
    # such a joint (so100's "gripper") was refused by Pinocchio's reduced models; its frame
    # is renamed for them now, and the arm swings as the same arm with another joint name
    xml = chain_urdf(axes=("z", "y", "y"))
    clash = Arm.from_urdf(xml.replace('joint name="joint2"', 'joint name="link2"'), tip="tool")
    same = Arm.from_urdf(xml, tip="tool")
    a = free_swing(clash, clash.q_ref, ["joint3"], duration=0.1)
    b = free_swing(same, same.q_ref, ["joint3"], duration=0.1)
    np.testing.assert_array_equal(a.q, b.q)


def test_animation_frames_and_frame_rate_have_limits(chain: Arm) -> None:
    from ftpin.limits import MAX_ANIMATION_FRAMES, MAX_FRAME_RATE, LimitError

    with pytest.raises(LimitError, match="MAX_FRAME_RATE"):
        FailureScene(chain, generic_q(8), fps=10 * MAX_FRAME_RATE)
    seconds = 59.0
    fps = 1.01 * MAX_ANIMATION_FRAMES / seconds  # under both other limits, too many frames
    assert fps < MAX_FRAME_RATE
    with pytest.raises(LimitError, match="MAX_ANIMATION_FRAMES"):
        free_swing(chain, generic_q(8), ["joint2"], duration=seconds, fps=fps)
    with pytest.raises(LimitError, match="MAX_SWING_STEPS"):
        free_swing(chain, generic_q(8), ["joint2"], duration=50.0, fps=100.0, substeps=1000)
    with pytest.raises(LimitError, match="MAX_SELF_MOTION_STEPS"):
        self_motion(chain, generic_q(8), ["joint2"], steps=10**9)


@pytest.mark.parametrize("arm", [None, "planar3r"])
def test_motion_functions_refuse_what_is_not_an_arm(arm: object) -> None:
    # None escaped as AttributeError ('no attribute require_dynamics' / 'check_configuration')
    q = np.zeros(3)
    with pytest.raises(FtpinError, match=r"the arm must be an ftpin\.Arm"):
        free_swing(arm, q, [0])  # type: ignore[arg-type]
    with pytest.raises(FtpinError, match=r"the arm must be an ftpin\.Arm"):
        self_motion(arm, q, task="vx,vy")  # type: ignore[arg-type]


@pytest.mark.parametrize("rtol", [float("nan"), -1.0, 1.0, "1e-8"])
def test_self_motion_refuses_a_bad_rank_tolerance(rtol: object) -> None:
    # NaN compared false with every singular value: the rank came out 0 without a word
    arm = Arm.from_example("planar3r")
    with pytest.raises(FtpinError, match=r"rtol must be a real number in \[0, 1\)"):
        self_motion(arm, [0.1, 0.5, -0.4], task="vx,vy", rtol=rtol)  # type: ignore[arg-type]
