"""Batched forward kinematics of ftpin.workspace against Pinocchio (the grid's tests are in
tests/test_workspace_grid.py)."""

from __future__ import annotations

import numpy as np
import pytest

import ftpin
from ftpin.workspace.chain import KinematicChain
from tests._robots import random_arm_urdf


@pytest.mark.parametrize("name", ["panda", "planar3r", "ur5"])
def test_positions_match_pinocchio(name: str) -> None:
    arm = ftpin.Arm.from_example(name)
    chain = KinematicChain.from_arm(arm)
    Q = arm.sample(40, seed=3)
    ref = np.array([arm.tip_placement(q).translation for q in Q])
    np.testing.assert_allclose(chain.positions(Q), ref, atol=1e-12)


def test_positions_with_prismatic_and_unaligned_axes() -> None:
    arm = ftpin.Arm.from_urdf(random_arm_urdf(5, seed=2, prismatic=(1, 3)))
    chain = KinematicChain.from_arm(arm)
    assert chain.prismatic.tolist() == [False, True, False, True, False]
    Q = arm.sample(30, seed=1)
    ref = np.array([arm.tip_placement(q).translation for q in Q])
    np.testing.assert_allclose(chain.positions(Q), ref, atol=1e-12)


def _rodrigues(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) about a unit axis: I + sin(a) K + (1 - cos(a)) K^2."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    a = np.asarray(angle)[:, None, None]
    return np.eye(3) + np.sin(a) * K + (1.0 - np.cos(a)) * (K @ K)


def test_base_rotation_reproduces_the_base_joint() -> None:
    # x(q) = c + Rot(axis, q0) (x(0, q_rest) - c): a base joint only rotates the rest
    arm = ftpin.Arm.from_example("panda")
    chain = KinematicChain.from_arm(arm)
    assert chain.base_axis is not None
    Q = arm.sample(25, seed=4)
    P0 = chain.positions(Q, skip_base=True) - chain.base_point
    R = _rodrigues(chain.base_axis, Q[:, 0])
    rotated = chain.base_point + np.einsum("nij,nj->ni", R, P0)
    np.testing.assert_allclose(rotated, chain.positions(Q), atol=1e-12)


def test_base_rotation_reproduces_pinocchio_with_the_base_joint_moved() -> None:
    # the tool point with q0 = 0, rotated by theta about the base axis, is Pinocchio's tool
    # point with q0 = theta (rotate_about_base broadcasts angles)
    arm = ftpin.Arm.from_example("panda")
    chain = KinematicChain.from_arm(arm)
    Q = arm.sample(12, seed=8)
    Q[:, 0] = 0.0
    P0 = chain.positions(Q)
    angles = [-2.5, -0.3, 0.0, 1.1, 2.9]
    every = chain.rotate_about_base(P0[None], np.array(angles)[:, None])
    for th, pts in zip(angles, every, strict=True):
        moved = Q.copy()
        moved[:, 0] = th
        ref = np.array([arm.tip_placement(q).translation for q in moved])
        np.testing.assert_allclose(pts, ref, atol=1e-12)
        np.testing.assert_allclose(chain.rotate_about_base(P0, np.full(12, th)), ref, atol=1e-12)


def test_rotations_need_a_revolute_base_joint() -> None:
    from ftpin.errors import FtpinError

    arm = ftpin.Arm.from_urdf(random_arm_urdf(3, seed=2, prismatic=(0,)))
    chain = KinematicChain.from_arm(arm)
    with pytest.raises(FtpinError, match="no base axis"):
        chain.rotate_about_base(np.zeros((1, 3)), 0.5)


def test_inert_joint_is_the_one_through_the_tool_point() -> None:
    # the Panda's joint 7 turns about the flange axis, which passes through panda_hand_tcp
    arm = ftpin.Arm.from_example("panda")
    chain = KinematicChain.from_arm(arm)
    assert chain.inert.tolist() == [False] * 6 + [True]
    Q = arm.sample(10, seed=0)
    Q2 = Q.copy()
    Q2[:, 6] += 1.0
    np.testing.assert_allclose(chain.positions(Q), chain.positions(Q2), atol=1e-12)


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_single_precision_trig_stays_within_its_stated_error(name: str) -> None:
    from ftpin.workspace.chain import SINGLE_TRIG_ERROR
    from ftpin.workspace.joint_limits import physical_limits
    from ftpin.workspace.sampled import reach_bound

    arm = ftpin.Arm.from_example(name)
    chain = KinematicChain.from_arm(arm)
    Q = arm.sample(200, seed=5)
    ref = np.array([arm.tip_placement(q).translation for q in Q])
    got = chain.positions(Q, single_trig=True)
    err = np.abs(got - ref).max()
    assert got.dtype == np.float64
    assert err <= SINGLE_TRIG_ERROR * reach_bound(chain, physical_limits(arm))
    assert err > 1e-12  # float32 really was used (the float64 path agrees to 1e-12)


def test_a_mimic_arm_is_the_plain_model_with_the_follower_set_by_hand() -> None:
    """The follower of a mimic coupling moves with its leader (q = m q_leader + o): the
    chain's tool points are those of Pinocchio's model built without the coupling, the
    follower set by hand, and the workspace runs on the six arm joints."""
    import pinocchio as pin

    from ftpin.workspace import failure_tolerant_workspace
    from tests.test_mimic import MULT, OFFSET, seven_joint_urdf

    arm = ftpin.Arm.from_urdf(seven_joint_urdf(), tip="tool")
    chain = KinematicChain.from_arm(arm)
    assert chain.n == 6 and chain.mimic
    plain = pin.buildModelFromXML(seven_joint_urdf())
    data, tool = plain.createData(), plain.getFrameId("tool")
    Q = arm.sample(40, seed=2)
    ref = []
    for q in Q:
        full = np.insert(q, 3, MULT * q[2] + OFFSET)  # wrist_pitch follows the elbow
        pin.framesForwardKinematics(plain, data, full)
        ref.append(data.oMf[tool].translation.copy())
    np.testing.assert_allclose(chain.positions(Q), ref, atol=1e-12)
    r = failure_tolerant_workspace(arm, resolution=0.3, progress=False)
    assert r.method == "sampled" and r.w_measure > 0
    assert all("wrist_pitch" not in k for k in r.tolerant)
