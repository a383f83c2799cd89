"""Filling Jacobians and inertias of a batch from Pinocchio (ftpin.analysis.matrices).

Independent sources: Arm.jacobian / Arm.inertia (Pinocchio computeFrameJacobian / crba, one
configuration at a time) and finite differences of the tool position.
"""

from __future__ import annotations

import numpy as np
import pytest
from _robots import random_mixed_urdf

from ftpin.analysis import fill_matrices
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError, DynamicsUnavailableError, TaskError
from ftpin.robots import planar_3r_urdf


@pytest.fixture(scope="module")
def rand_arm() -> Arm:
    return Arm.from_urdf(random_mixed_urdf(3), tip="tool")


def test_fill_matrices_equals_arm_jacobian_and_inertia(rand_arm, panda):
    for arm, task in ((rand_arm, "spatial"), (panda, "vx,vy,wz")):
        Q = arm.sample(6, seed=9)
        J, H = fill_matrices(arm, Q, task, dynamics=True)
        np.testing.assert_allclose(J, arm.jacobian(Q, task), rtol=0, atol=1e-12)
        np.testing.assert_allclose(H, arm.inertia(Q), rtol=0, atol=1e-10)


def test_position_rows_are_the_derivative_of_the_tool_position(rand_arm):
    """vx vy vz rows = d(tool position)/dq by central differences (independent of J)."""
    q = rand_arm.sample(1, seed=3)[0]
    J, _ = fill_matrices(rand_arm, q, "position")
    h = 1e-6
    fd = np.empty((3, rand_arm.n))
    for k in range(rand_arm.n):
        e = np.zeros(rand_arm.n)
        e[k] = h
        fd[:, k] = (
            rand_arm.tip_placement(q + e).translation - rand_arm.tip_placement(q - e).translation
        ) / (2 * h)
    np.testing.assert_allclose(J[0], fd, atol=1e-8)


def test_output_arrays_are_written_in_place(panda):
    Q = panda.sample(5, seed=2)
    J_out = np.full((5, 6, 7), np.nan)
    H_out = np.full((5, 7, 7), np.nan)
    J, H = fill_matrices(panda, Q, "spatial", dynamics=True, J_out=J_out, H_out=H_out)
    assert J is J_out and H is H_out
    np.testing.assert_allclose(J_out, panda.jacobian(Q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(H_out, np.swapaxes(H_out, 1, 2), rtol=0, atol=0)
    J3 = np.full((5, 3, 7), np.nan)  # a task of some rows: copied into the given array
    assert fill_matrices(panda, Q, "position", J_out=J3)[0] is J3
    np.testing.assert_allclose(J3, panda.jacobian(Q, "position"), rtol=0, atol=1e-12)


def test_bad_input(panda):
    bad = panda.sample(4, seed=0)
    bad[2, 3] = np.nan
    with pytest.raises(ConfigurationError, match="7 joints"):
        fill_matrices(panda, np.zeros((3, 2)))
    with pytest.raises(ConfigurationError, match="row 2"):
        fill_matrices(panda, bad)
    with pytest.raises(TaskError, match="vq"):
        fill_matrices(panda, np.zeros((1, 7)), "vq")
    massless = Arm.from_urdf(planar_3r_urdf(with_inertia=False), tip="tool")
    with pytest.raises(DynamicsUnavailableError):
        fill_matrices(massless, np.zeros((1, 3)), "vx,vy", dynamics=True)
    J, H = fill_matrices(massless, np.zeros((1, 3)), "vx,vy")
    assert H is None and J.shape == (1, 2, 3)
