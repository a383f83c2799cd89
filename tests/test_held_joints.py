"""Held joints (ftpin.held_joints): the values an Arm holds its other joints at -- middle of
the limits, SRDF states (warned about when outside the limits) and mimic rules -- against
closed forms and Pinocchio's own mimic model (buildModel(..., mimic=True))."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import ftpin
import ftpin.robots
from ftpin.errors import UrdfError
from ftpin.held_joints import apply_values, joint_value, middle_configuration
from ftpin.io.urdf.check import check_urdf, read_urdf
from ftpin.mimic import MimicJoint, mimic_joints
from ftpin.robots import planar_3r_urdf


@pytest.fixture(scope="module")
def panda():
    return ftpin.Arm.from_example("panda")


def _fingers_urdf(mimic: str = '<mimic joint="finger1" multiplier="-2" offset="0.01"/>') -> str:
    """The planar 3R with two massive fingers on link 3; finger 2 mimics finger 1."""
    fingers = (
        '<joint name="finger1" type="prismatic"><parent link="link3"/><child link="f1"/>'
        '<origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>'
        '<limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>'
        '<link name="f1"><inertial><origin xyz="0.1 0 0"/><mass value="3"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="finger2" type="prismatic"><parent link="link3"/><child link="f2"/>'
        f'<origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>{mimic}'
        '<limit lower="-0.2" upper="0.2" effort="1" velocity="1"/></joint>'
        '<link name="f2"><inertial><origin xyz="0.1 0 0"/><mass value="5"/>'
        '<inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )
    return planar_3r_urdf().replace("</robot>", fingers + "</robot>")


def _held_value(arm, name):
    full = arm.full_model
    jm = full.joints[full.getJointId(name)]
    return float(arm.q_full_ref[jm.idx_q])


def _mimic_model_inertia(xml_or_path, arm, q, held):
    """H of the arm joints from Pinocchio's own mimic model (buildModel(..., mimic=True)),
    with the held joints at ``held`` and the arm joints at ``q``."""
    if str(xml_or_path).lstrip().startswith("<"):
        model = pin.buildModelFromXML(xml_or_path, mimic=True)
    else:
        model = pin.buildModelFromUrdf(str(xml_or_path), mimic=True)
    qq = pin.neutral(model)
    for name, v in [*zip(arm.joint_names, q, strict=True), *held.items()]:
        jm = model.joints[model.getJointId(name)]
        if jm.nq == 1:
            qq[jm.idx_q] = v
        elif jm.nq == 2:
            qq[jm.idx_q : jm.idx_q + 2] = np.cos(v), np.sin(v)
    H = pin.crba(model, model.createData(), qq)
    H = np.triu(H) + np.triu(H, 1).T
    cols = [model.joints[model.getJointId(n)].idx_v for n in arm.joint_names]
    return H[np.ix_(cols, cols)]


def test_held_mimic_joint_follows_its_leader():
    xml = _fingers_urdf()
    arm = ftpin.Arm.from_urdf(xml, tip="tool")
    assert arm.joint_names == ("joint1", "joint2", "joint3")
    f1 = _held_value(arm, "finger1")
    assert f1 == pytest.approx(0.02)  # middle of its limits
    assert _held_value(arm, "finger2") == pytest.approx(-2 * f1 + 0.01)  # closed form
    q = np.radians([10, 40, -30])
    ref = _mimic_model_inertia(xml, arm, q, {"finger1": f1})
    np.testing.assert_allclose(arm.inertia(q), ref, rtol=1e-12, atol=1e-12)
    # without the mimic the held finger 2 sits elsewhere and H differs
    plain = ftpin.Arm.from_urdf(_fingers_urdf(mimic=""), tip="tool")
    assert _held_value(plain, "finger2") == pytest.approx(0.0)
    assert not np.allclose(plain.inertia(q), ref, rtol=1e-6)


def test_panda_fingers_are_consistent(panda):
    f1, f2 = _held_value(panda, "panda_finger_joint1"), _held_value(panda, "panda_finger_joint2")
    assert f1 == pytest.approx(0.001) and f2 == f1  # multiplier 1, offset 0
    q = panda.sample(3, seed=4)
    path = ftpin.robots.example_robot("panda").urdf_path
    for qk in q:
        ref = _mimic_model_inertia(path, panda, qk, {"panda_finger_joint1": f1})
        np.testing.assert_allclose(panda.inertia(qk), ref, rtol=1e-12, atol=1e-12)


def test_mimic_cycles_and_coupled_mimics():
    cyc = _fingers_urdf().replace(
        '<joint name="finger1" type="prismatic"><parent link="link3"/><child link="f1"/>'
        '<origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>',
        '<joint name="finger1" type="prismatic"><parent link="link3"/><child link="f1"/>'
        '<origin xyz="0.5 0 0"/><axis xyz="0 1 0"/><mimic joint="finger2"/>',
    )
    with pytest.raises(UrdfError, match=r"cycle \(finger1 -> finger2 -> finger1\)"):
        ftpin.Arm.from_urdf(cyc, tip="tool")
    # a finger that mimics arm joint 3 is not held: it moves with joint 3 (ftpin.mimic), so
    # the inertia is the coupled one, T^T H T, from Pinocchio's model without the coupling
    coupled = _fingers_urdf('<mimic joint="joint3" multiplier="0.5"/>')
    arm = ftpin.Arm.from_urdf(coupled, tip="tool")
    assert [m.follower for m in arm.mimics] == ["finger2"] and arm.n == 3
    q = np.radians([10, 40, -30])
    full = pin.buildModelFromXML(coupled)
    qf = pin.neutral(full)
    f1 = _held_value(arm, "finger1")
    for name, v in [*zip(arm.joint_names, q, strict=True), ("finger1", f1), ("finger2", q[2] / 2)]:
        qf[full.joints[full.getJointId(name)].idx_q] = v
    T = np.zeros((full.nv, 3))
    for c, name in enumerate(arm.joint_names):
        T[full.joints[full.getJointId(name)].idx_v, c] = 1.0
    T[full.joints[full.getJointId("finger2")].idx_v, 2] = 0.5
    H = pin.crba(full, full.createData(), qf)
    H = np.triu(H) + np.triu(H, 1).T
    np.testing.assert_allclose(arm.inertia(q), T.T @ H @ T, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(arm.inertia(q), arm.inertia(q), rtol=0, atol=0)  # repeatable


def test_srdf_state_outside_the_limits_warns(tmp_path):
    urdf = tmp_path / "r3.urdf"
    urdf.write_text(planar_3r_urdf())
    (tmp_path / "r3.srdf").write_text(
        '<robot name="planar3r"><group name="arm"><chain base_link="base_link" tip_link="tool"/>'
        '</group><group_state name="default" group="arm"><joint name="joint1" value="99"/>'
        '<joint name="joint2" value="0.5"/></group_state></robot>'
    )
    with pytest.warns(ftpin.FtpinWarning, match=r"joint1=99 rad \(limits -3.14159..3.14159"):
        arm = ftpin.Arm.from_urdf(urdf)
    assert arm.q_ref[0] == 99.0  # kept as given, but said


def test_mimic_rules_take_the_urdf_defaults():
    rules = mimic_joints(check_urdf(_fingers_urdf()))
    assert rules == {"finger2": MimicJoint("finger2", "finger1", -2.0, 0.01)}
    plain = mimic_joints(check_urdf(_fingers_urdf('<mimic joint="finger1"/>')))
    assert plain == {"finger2": MimicJoint("finger2", "finger1", 1.0, 0.0)}  # URDF defaults
    assert mimic_joints(check_urdf(planar_3r_urdf())) == {}


def test_middle_configuration_and_values_by_name():
    xml = planar_3r_urdf(limit=1.0).replace(
        '<joint name="joint3" type="revolute">', '<joint name="joint3" type="continuous">'
    )
    _, info = read_urdf(xml)
    full = pin.buildModelFromXML(xml)
    q = middle_configuration(full, info)
    assert [joint_value(full, q, f"joint{k}") for k in (1, 2)] == [0.0, 0.0]
    apply_values(full, q, {"joint1": 0.4, "joint3": 2.5, "nope": 1.0})
    assert joint_value(full, q, "joint1") == 0.4
    assert joint_value(full, q, "joint3") == pytest.approx(2.5)  # stored as cos, sin
    jm = full.joints[full.getJointId("joint3")]
    assert q[jm.idx_q] == pytest.approx(math.cos(2.5)) and jm.nq == 2


def test_a_one_dof_joint_given_two_values_in_a_group_state_is_refused(tmp_path) -> None:
    # read_group_states leaves multi-value entries out (they are for floating joints), so
    # value="0 1" on a revolute joint put it at the middle of its limits without a word
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(ftpin.robots.planar_3r_urdf())
    srdf = tmp_path / "arm.srdf"
    state = "<group_state name='s' group='arm'><joint name='joint2' value='{}'/></group_state>"
    srdf.write_text(f"<robot name='planar3r'>{state.format('0 1')}</robot>")
    with pytest.raises(ftpin.FtpinError, match=r"joint 'joint2' is a revolute joint .* given 2"):
        ftpin.Arm.from_urdf(urdf, reference="s")
    srdf.write_text(f"<robot name='planar3r'>{state.format('0.25')}</robot>")
    assert ftpin.Arm.from_urdf(urdf, reference="s").q_ref[1] == 0.25
