"""Batched forward kinematics of ftpin.workspace against Pinocchio (the grid's tests are in
tests/test_workspace_grid.py)."""

from __future__ import annotations

import numpy as np
import pytest

import ftpin
from ftpin.workspace.chain import KinematicChain, rotation_about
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


def test_base_rotation_reproduces_the_base_joint() -> None:
    # x(q) = c + Rot(axis, q0) (x(0, q_rest) - c): a base joint only rotates the rest
    arm = ftpin.Arm.from_example("panda")
    chain = KinematicChain.from_arm(arm)
    assert chain.base_axis is not None
    Q = arm.sample(25, seed=4)
    P0 = chain.positions(Q, skip_base=True) - chain.base_point
    R = rotation_about(chain.base_axis, Q[:, 0])
    rotated = chain.base_point + np.einsum("nij,nj->ni", R, P0)
    np.testing.assert_allclose(rotated, chain.positions(Q), atol=1e-12)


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
    from ftpin.workspace.limits import physical_limits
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
