"""The default tool frame and arm joints (ftpin.serial_chain) and holding joints (hold=,
--hold): the rule on hand-made trees, and the choices a roboticist makes for TIAGo and
Talos (their tool frames and joint counts are read off the robots' own documentation:
TIAGo's arm is a lift and 7 joints ending at its wrist and hand, Talos's arm has 7 joints)."""

from __future__ import annotations

import numpy as np
import pytest

import ftpin
from ftpin.errors import ConfigurationError
from ftpin.io.urdf.check import check_urdf
from ftpin.robots import example_robots_dir, planar_3r_urdf
from ftpin.serial_chain import default_tip, is_gripper_joint, name_words
from tests.cli_helpers import run

LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def _tree(*joints: tuple[str, str, str, str]) -> str:
    """A URDF of (name, parent, child, type) joints; links named by the joints."""
    links = {"base"} | {c for _, _, c, _ in joints}
    body = "".join(f'<link name="{n}"/>' for n in sorted(links))
    for name, parent, child, kind in joints:
        limit = LIMIT if kind in ("revolute", "prismatic") else ""
        body += (
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<axis xyz="0 0 1"/>{limit}</joint>'
        )
    return f'<robot name="t">{body}</robot>'


def test_words_of_names() -> None:
    assert name_words("jointGripper") == ["joint", "gripper"]
    assert name_words("r_gripper_l_finger_joint2") == ["r", "gripper", "l", "finger", "joint"]
    assert is_gripper_joint("panda_finger_joint1") and is_gripper_joint("LThumb1")
    assert not is_gripper_joint("wrist_3_joint") and not is_gripper_joint("elephant")


def test_the_longest_chain_without_grippers_and_a_tool_named_frame() -> None:
    xml = _tree(
        ("j1", "base", "a", "revolute"),
        ("j2", "a", "b", "revolute"),
        ("flange_joint", "b", "flange", "fixed"),
        ("tcp_joint", "flange", "tcp", "fixed"),
        ("deep_joint", "tcp", "deep", "fixed"),
        # a two-joint gripper on b: longer chain, but fingers
        ("finger_a", "b", "fa", "prismatic"),
        ("finger_b", "fa", "fb", "revolute"),
        ("side", "base", "s", "revolute"),
    )
    tip, source = default_tip(check_urdf(xml))
    assert tip == "tcp"  # a tool word wins over depth ("deep") and over "flange"
    assert "2 arm joints" in source
    arm = ftpin.Arm.from_urdf(xml)
    assert arm.tip == "tcp" and arm.joint_names == ("j1", "j2")
    assert arm.tip_source == source
    # no tool word: the deepest rigid frame; two equal chains: the first
    plain = xml.replace("tcp", "x1").replace("flange", "x0")
    assert default_tip(check_urdf(plain))[0] == "deep"
    twins = _tree(("a1", "base", "a", "revolute"), ("b1", "base", "b", "revolute"))
    assert default_tip(check_urdf(twins)) == ("a", default_tip(check_urdf(twins))[1])
    assert "the first of 2 such chains" in default_tip(check_urdf(twins))[1]


def test_a_robot_that_is_all_fingers_keeps_them() -> None:
    xml = _tree(("finger_1", "base", "a", "revolute"), ("finger_2", "a", "b", "revolute"))
    assert ftpin.Arm.from_urdf(xml).joint_names == ("finger_1", "finger_2")


@pytest.mark.parametrize(
    ("urdf", "tip", "first", "n"),
    [
        ("tiago_description/robots/tiago.urdf", "hand_grasping_frame", "torso_lift_joint", 8),
        ("talos_data/robots/talos_left_arm.urdf", "wrist_left_ft_tool_link", "arm_left_2_joint", 6),
        ("talos_data/robots/talos_full_v2.urdf", "wrist_left_ft_tool_link", "torso_1_joint", 9),
        # its SRDF names end effectors: the one that ends the longest arm (the first of two)
        ("pr2_description/urdf/pr2.urdf", "r_wrist_roll_link", "torso_lift_joint", 8),
        ("ur_description/urdf/ur5_robot.urdf", "tool0", "shoulder_pan_joint", 6),
    ],
)
def test_real_arms_get_the_frame_a_roboticist_would(urdf, tip, first, n) -> None:
    arm = ftpin.Arm.from_urdf(example_robots_dir() / urdf)
    assert (arm.tip, arm.joint_names[0], arm.n) == (tip, first, n)
    assert not any(is_gripper_joint(j) for j in arm.joint_names)


def test_hold_takes_a_joint_out_at_a_value() -> None:
    path = example_robots_dir() / "tiago_description/robots/tiago.urdf"
    free = ftpin.Arm.from_urdf(path)
    held = ftpin.Arm.from_urdf(path, hold={"torso_lift_joint": 0.1})
    assert held.joint_names == free.joint_names[1:] and held.held == {"torso_lift_joint": 0.1}
    q = free.q_ref.copy()
    q[0] = 0.1
    # the held arm is the free arm with the lift at 0.1: same tool, same Jacobian columns
    np.testing.assert_allclose(
        held.tip_placement(q[1:]).homogeneous, free.tip_placement(q).homogeneous, atol=1e-12
    )
    np.testing.assert_allclose(held.jacobian(q[1:]), free.jacobian(q)[:, 1:], atol=1e-12)
    default = ftpin.Arm.from_urdf(path, hold=["torso_lift_joint"])  # at its reference value
    assert default.held["torso_lift_joint"] == pytest.approx(free.q_ref[0])
    with pytest.raises(ConfigurationError, match=r"outside its URDF limits \[0, 0.35\] m"):
        ftpin.Arm.from_urdf(path, hold={"torso_lift_joint": 2.0})
    with pytest.raises(ConfigurationError, match=r"cannot hold 'torso'.*can be held are: "):
        ftpin.Arm.from_urdf(path, hold={"torso": 0.0})
    with pytest.raises(ConfigurationError, match="finite number"):
        ftpin.Arm.from_urdf(path, hold={"torso_lift_joint": float("nan")})


def test_holding_every_joint_is_refused() -> None:
    every = ["joint1", "joint2", "joint3"]
    with pytest.raises(ftpin.FtpinError, match=r"every arm joint .* is held \(joint1, joint2"):
        ftpin.Arm.from_urdf(planar_3r_urdf(), "tool", hold=every)
    with pytest.raises(ftpin.FtpinError, match="has no link moved by an arm joint"):
        ftpin.Arm.from_urdf(planar_3r_urdf(), hold=every)


def test_cli_hold_and_the_note(capsys) -> None:
    path = str(example_robots_dir() / "tiago_description/robots/tiago.urdf")
    code, _, err = run(capsys, "analyze", path, "--no-dynamics", "--hold", "torso_lift_joint=0.1")
    assert code == 0, err
    assert "ftpin: note: tool frame hand_grasping_frame (ftpin's default" in err
    assert "--tip FRAME chooses another" in err and "held: torso_lift_joint=0.1" in err
    code, _, err = run(capsys, "analyze", path, "--hold", "torso_lift_joint=2")
    assert code == 2 and err.count("\n") == 1 and "[0, 0.35] m" in err
    code, _, err = run(capsys, "workspace", path, "--hold", "nope")
    assert code == 2 and err.count("\n") == 1 and "cannot hold 'nope'" in err
    code, out, err = run(capsys, "analyze", "ur5", "--hold", "wrist_3_joint=30deg", "--json")
    assert code == 0, err
    assert "wrist_3_joint" not in out and "note" not in err  # a named arm: no note
    code, _, err = run(capsys, "analyze", "ur5", "--hold", "wrist_3_joint=x")
    assert code == 2 and "'x' is not a number" in err
