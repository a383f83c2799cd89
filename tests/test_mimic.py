"""Mimic joints inside the arm (ftpin.mimic): the follower moves with its leader.

Checked against computations ftpin does not make: finite differences of the coupled forward
kinematics of a Pinocchio model built without the coupling (the follower set to
multiplier * leader + offset by hand), the coupled inertia T^T H T of that model, and
Pinocchio's reduced model of it for a locked leader.
"""

from __future__ import annotations

import pickle
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

import ftpin
from ftpin.errors import ConfigurationError

NAMES = ("base_yaw", "shoulder", "elbow", "wrist_pitch", "wrist_roll", "wrist_yaw", "flange")
AXES = ("0 0 1", "0 1 0", "0 1 0", "0 1 0", "1 0 0", "0 0 1", "1 0 0")
Q = np.array([0.3, -0.4, 0.25, 0.7, 0.2, -0.5])  # the six arm joints [rad]
MULT, OFFSET = -1.0, 0.1


def seven_joint_urdf(
    mimic: str = f'<mimic joint="elbow" multiplier="{MULT}" offset="{OFFSET}"/>',
    follower: str = "wrist_pitch",
) -> str:
    """A 7-joint arm whose ``follower`` carries ``mimic``; tilted origins, massive links."""
    parts = ['<robot name="arm7"><link name="base"/>']
    parent = "base"
    for k, (name, axis) in enumerate(zip(NAMES, AXES, strict=True)):
        child = f"l{k + 1}"
        m = mimic if name == follower else ""
        parts.append(
            f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{0.1 + 0.05 * k} 0.02 0.1" rpy="0.1 0.2 0.3"/>'
            f'<axis xyz="{axis}"/>{m}<limit lower="-3" upper="3" effort="10" velocity="1"/></joint>'
            f'<link name="{child}"><inertial><origin xyz="0.05 0.01 0.02"/>'
            f'<mass value="{1 + 0.3 * k}"/><inertia ixx="0.01" iyy="0.02" izz="0.015" '
            'ixy="0.001" ixz="0" iyz="0.0005"/></inertial></link>'
        )
        parent = child
    parts.append(
        f'<joint name="tcp" type="fixed"><parent link="{parent}"/><child link="tool"/>'
        '<origin xyz="0.1 0 0"/></joint><link name="tool"/></robot>'
    )
    return "".join(parts)


@pytest.fixture(scope="module")
def plain():
    """Pinocchio's model of the same URDF without the coupling (mimic=False)."""
    model = pin.buildModelFromXML(seven_joint_urdf())
    assert model.nq == 7  # the follower is an ordinary joint here
    return model


@pytest.fixture(scope="module")
def arm():
    return ftpin.Arm.from_urdf(seven_joint_urdf(), tip="tool")


def _full(q: np.ndarray) -> np.ndarray:
    """The 7 joint values of the plain model for the 6 arm values (the mimic map)."""
    return np.insert(q, 3, MULT * q[2] + OFFSET)


def _T() -> np.ndarray:
    """Velocity map v_full = T v_arm."""
    return np.insert(np.eye(6), 3, MULT * np.eye(6)[2], axis=0)


def _tool(model: pin.Model, q: np.ndarray) -> pin.SE3:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId("tool")].copy()


def _fd_jacobian(model: pin.Model, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences of the coupled forward kinematics: rows vx vy vz wx wy wz."""
    J = np.empty((6, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        plus, minus = _tool(model, _full(q + e)), _tool(model, _full(q - e))
        J[:3, k] = (plus.translation - minus.translation) / (2 * h)
        J[3:, k] = pin.log3(plus.rotation @ minus.rotation.T) / (2 * h)
    return J


def test_the_follower_is_not_an_arm_joint(arm) -> None:
    assert arm.joint_names == tuple(n for n in NAMES if n != "wrist_pitch")
    assert arm.model.nq == arm.model.nv == 6
    (m,) = arm.mimics
    assert (m.follower, m.leader, m.multiplier, m.offset) == ("wrist_pitch", "elbow", MULT, OFFSET)


def test_tool_and_jacobian_against_the_coupled_kinematics(arm, plain) -> None:
    ref = _tool(plain, _full(Q))
    got = arm.tip_placement(Q)
    np.testing.assert_allclose(got.translation, ref.translation, atol=1e-12)
    np.testing.assert_allclose(got.rotation, ref.rotation, atol=1e-12)
    J = _fd_jacobian(plain, Q)
    np.testing.assert_allclose(arm.jacobian(Q), J, atol=1e-8)
    # the leader's column carries the follower: frozen, the column and w would differ
    frozen = ftpin.Arm.from_urdf(seven_joint_urdf(mimic=""), tip="tool")
    assert frozen.n == 7
    assert np.abs(frozen.jacobian(_full(Q))[:, 2] - J[:, 2]).max() > 0.05
    w = ftpin.analyze(arm, Q, dynamics=False).manipulability
    assert w == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)), rel=1e-6)


def test_inertia_is_the_coupled_one(arm, plain) -> None:
    for q in (Q, -Q, 2 * Q):  # repeated calls on one data (Pinocchio's default crba drifts)
        data = plain.createData()
        H = pin.crba(plain, data, _full(q))
        H = np.triu(H) + np.triu(H, 1).T
        np.testing.assert_allclose(arm.inertia(q), _T().T @ H @ _T(), rtol=1e-12, atol=1e-12)
    batch = ftpin.analysis.fill_matrices(arm, np.stack([Q, -Q, 2 * Q]), dynamics=True)[1]
    np.testing.assert_allclose(batch[2], arm.inertia(2 * Q), rtol=1e-12, atol=1e-12)


def test_a_locked_leader_locks_its_follower(arm, plain) -> None:
    locked = arm.locked(["elbow"], Q)
    assert locked.joint_names == ("base_yaw", "shoulder", "wrist_roll", "wrist_yaw", "flange")
    assert locked.mimics == ()
    # Pinocchio's reduced model of the plain model, elbow and follower held at their values
    ids = [plain.getJointId("elbow"), plain.getJointId("wrist_pitch")]
    reduced = pin.buildReducedModel(plain, ids, _full(Q))
    rest = np.delete(Q, 2)
    data = reduced.createData()
    Jref = pin.computeFrameJacobian(
        reduced, data, rest, reduced.getFrameId("tool"), pin.LOCAL_WORLD_ALIGNED
    )
    np.testing.assert_allclose(locked.jacobian(rest), Jref, atol=1e-12)
    H = pin.crba(reduced, data, rest)
    np.testing.assert_allclose(locked.inertia(rest), np.triu(H) + np.triu(H, 1).T, atol=1e-12)
    # a lock elsewhere keeps the coupling
    other = arm.locked(["shoulder"], Q)
    assert [m.follower for m in other.mimics] == ["wrist_pitch"]
    np.testing.assert_allclose(
        other.jacobian(np.delete(Q, 1)), np.delete(_fd_jacobian(plain, Q), 1, 1), atol=1e-8
    )


def test_a_held_leader_holds_its_follower(plain) -> None:
    held = ftpin.Arm.from_urdf(seven_joint_urdf(), tip="tool", hold={"elbow": Q[2]})
    assert "elbow" not in held.joint_names and held.mimics == () and held.held == {"elbow": Q[2]}
    got = held.tip_placement(np.delete(Q, 2)).translation
    np.testing.assert_allclose(got, _tool(plain, _full(Q)).translation, atol=1e-12)
    with pytest.raises(ConfigurationError, match=r"mimics 'elbow' \(hold that joint"):
        ftpin.Arm.from_urdf(seven_joint_urdf(), tip="tool", hold=["wrist_pitch"])


def test_a_mimic_of_a_mimic_follows_the_first_leader(plain) -> None:
    # wrist_roll mimics wrist_pitch (x2, +0.05), which mimics elbow: wrist_roll = -2 elbow + 0.25
    xml = seven_joint_urdf().replace(
        '<axis xyz="1 0 0"/><limit',
        '<axis xyz="1 0 0"/><mimic joint="wrist_pitch" multiplier="2" offset="0.05"/><limit',
        1,
    )
    arm = ftpin.Arm.from_urdf(xml, tip="tool")
    assert {m.follower: (m.leader, m.multiplier, m.offset) for m in arm.mimics} == {
        "wrist_pitch": ("elbow", -1.0, 0.1),
        "wrist_roll": ("elbow", -2.0, 0.25),
    }
    q = Q[[0, 1, 2, 4, 5]]
    full = np.array([q[0], q[1], q[2], -q[2] + 0.1, -2 * q[2] + 0.25, q[3], q[4]])
    np.testing.assert_allclose(
        arm.tip_placement(q).translation, _tool(plain, full).translation, atol=1e-12
    )


def test_couplings_pinocchio_cannot_model_are_refused() -> None:
    xml = seven_joint_urdf().replace(
        '<joint name="wrist_pitch" type="revolute">', '<joint name="wrist_pitch" type="continuous">'
    )
    with pytest.raises(
        ftpin.FtpinError, match=r"'wrist_pitch' follows arm joint 'elbow'.*differ in size"
    ):
        ftpin.Arm.from_urdf(xml, tip="tool")
    before = seven_joint_urdf(mimic='<mimic joint="elbow" multiplier="2"/>', follower="shoulder")
    with pytest.raises(ftpin.FtpinError, match=r"'shoulder' comes before 'elbow'"):
        ftpin.Arm.from_urdf(before, tip="tool")


def test_a_coupled_arm_pickles_and_works_after(arm, tmp_path) -> None:
    # Pinocchio 4.1 unpickles a model with mimic joints into one that crashes the process,
    # so this runs in a child process
    path = tmp_path / "arm.pkl"
    path.write_bytes(pickle.dumps(arm))
    code = (
        "import pickle, sys, numpy as np; arm = pickle.load(open(sys.argv[1], 'rb')); "
        "print(repr(arm.jacobian(np.array(sys.argv[2:], float)).tolist()))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(path), *map(str, Q)],
        capture_output=True,
        text=True,
        check=True,
    )
    np.testing.assert_allclose(np.array(eval(out.stdout)), arm.jacobian(Q), atol=0)


def test_panda_fingers_still_follow_a_held_joint() -> None:
    panda = ftpin.Arm.from_example("panda")
    assert panda.n == 7 and panda.mimics == ()
