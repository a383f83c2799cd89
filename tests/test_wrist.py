"""The fault-tolerant wrist of dissertation ch. 7: closed forms against numpy, the
dissertation, and Pinocchio."""

from __future__ import annotations

import json
from math import sqrt
from pathlib import Path

import numpy as np
import pytest

from ftpin.design.wrist import (
    WRIST_MAX_MANIPULABILITY,
    isotropic_wrist_angles,
    six_joint_wrist,
    spherical_dh,
    wrist_design,
    wrist_dh,
    wrist_jacobian,
    wrist_manipulability,
    wrist_svd,
)
from ftpin.dh import DHTable
from ftpin.errors import DesignError
from ftpin.indices import manipulability, relative_manipulabilities, singular_values

FIG = json.loads((Path(__file__).parent / "data" / "dissertation_figures.json").read_text())
J716 = np.array(FIG["jacobian_7_16"]["J"])


def test_alpha_beta_120_is_7_16():
    J = wrist_jacobian(120, 120, degrees=True)
    assert np.allclose(J, J716, atol=1e-12)
    assert np.allclose(singular_values(J), [1.5, 1.0, sqrt(3) / 2], atol=1e-12)
    assert manipulability(J) == pytest.approx(3 * sqrt(3) / 4, abs=1e-12)
    assert np.allclose(relative_manipulabilities(J, 1), 0.5, atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_closed_form_svd_matches_numpy(seed):
    a, b = np.random.default_rng(seed).uniform(0.1, 3.0, 2)
    J = wrist_jacobian(a, b)
    s = wrist_svd(a, b)
    assert np.allclose(s.U @ np.diag(s.sigma) @ s.V[:, :3].T, J, atol=1e-12)
    assert np.allclose(s.U.T @ s.U, np.eye(3), atol=1e-12)
    assert np.allclose(s.V.T @ s.V, np.eye(4), atol=1e-12)
    assert np.allclose(s.singular_values, np.linalg.svd(J, compute_uv=False), atol=1e-12)
    assert wrist_manipulability(a, b) == pytest.approx(manipulability(J), abs=1e-12)
    assert np.allclose(np.linalg.norm(J, axis=0), 1, atol=1e-12)
    assert np.allclose(J.sum(axis=1), 0, atol=1e-12)
    assert np.allclose(relative_manipulabilities(J, 1), 0.5, atol=1e-9)


@pytest.mark.parametrize(
    ("alpha", "beta", "what"),
    [
        (0, 120, "alpha"),
        (180, 120, "alpha"),
        (120, 0, "beta"),
        (120, 180, "beta"),
        (360, 90, "alpha"),
        (90, -180, "beta"),
    ],
)
def test_singular_choices_refused(alpha, beta, what):
    with pytest.raises(DesignError, match=f"{what} .* singular"):
        wrist_jacobian(alpha, beta, degrees=True)
    with pytest.raises(DesignError):
        wrist_design(alpha, beta)
    # and they really are singular
    eps = 1e-7
    J = wrist_jacobian(alpha + eps * (what == "alpha"), beta + eps * (what == "beta"), degrees=True)
    assert np.linalg.svd(J, compute_uv=False)[-1] < 1e-6


def test_bad_angle_type():
    with pytest.raises(DesignError, match="number"):
        wrist_jacobian("x", 1.0)
    with pytest.raises(DesignError, match="finite"):
        wrist_jacobian(np.nan, 1.0)


def test_spherical_dh_bad_axes():
    Z = wrist_jacobian(2.0, 2.0)
    Z[0, 1] = np.nan  # NaN compares false: must not slip past the unit-vector check
    with pytest.raises(DesignError, match="wrist axes have non-finite entries"):
        spherical_dh(Z)
    with pytest.raises(DesignError, match="unit vectors"):
        spherical_dh(2 * wrist_jacobian(2.0, 2.0))
    with pytest.raises(DesignError, match="first wrist axis must be e_z"):
        spherical_dh(wrist_jacobian(2.0, 2.0)[:, ::-1])
    with pytest.raises(DesignError, match="phase must be a number"):
        six_joint_wrist("north")  # type: ignore[arg-type]
    with pytest.raises(DesignError, match="phase must be finite"):
        six_joint_wrist(np.inf)


def test_isotropy_maximises_w():
    a, b = isotropic_wrist_angles()
    J = wrist_jacobian(a, b)
    assert np.allclose(J @ J.T, 4 / 3 * np.eye(3), atol=1e-12)
    assert manipulability(J) == pytest.approx(WRIST_MAX_MANIPULABILITY, abs=1e-12)
    assert WRIST_MAX_MANIPULABILITY == pytest.approx(FIG["jacobian_7_16"]["expect"]["w_max_3x4"])
    # independent: no 3 x 4 matrix with unit columns exceeds 8 sqrt(3)/9 (random search)
    rng = np.random.default_rng(0)
    Z = rng.standard_normal((20000, 3, 4))
    Z /= np.linalg.norm(Z, axis=1, keepdims=True)
    assert np.max(manipulability(Z)) < WRIST_MAX_MANIPULABILITY
    grid = np.radians(np.linspace(1, 179, 179))
    w = [wrist_manipulability(x, y) for x in grid for y in grid]
    assert max(w) <= WRIST_MAX_MANIPULABILITY + 1e-12


def test_dh_reproduces_7_16_and_table_7_1():
    t = wrist_dh(120, 120, degrees=True)
    Jt = t.jacobian(t.q_nominal)
    assert np.allclose(Jt[3:], J716, atol=1e-12)
    assert np.allclose(Jt[:3], 0, atol=1e-12)
    ref = np.array(FIG["table_7_1"]["rows"])
    assert np.allclose(np.degrees(np.abs(t.alpha)), np.abs(ref[:, 0]), atol=0.01)
    # docs/theory.md §5: Table 7.1's alphas with theta = (0, 73.90, 106.10) reproduce (7.16)
    tb = DHTable.standard(
        alpha=ref[:, 0], a=[0] * 4, theta=[0, 73.90, 106.10, 0], d=[0] * 4, degrees=True
    )
    assert np.allclose(tb.jacobian(tb.q_nominal)[3:], J716, atol=2e-3)


def test_emitted_wrist_in_pinocchio(tmp_path):
    from ftpin.arm import Arm

    design, extra = wrist_design(120, 120)
    urdf, srdf = design.write(tmp_path / "wrist.urdf")
    assert srdf.exists()
    arm = Arm.from_urdf(urdf)
    J = arm.jacobian(arm.q_ref, task="orientation")
    assert np.allclose(J, J716, atol=1e-9)
    assert np.allclose(singular_values(J), [1.5, 1.0, sqrt(3) / 2], atol=1e-9)
    assert manipulability(J) == pytest.approx(3 * sqrt(3) / 4, abs=1e-9)
    assert np.allclose(relative_manipulabilities(J, 1), 0.5, atol=1e-9)
    assert extra["closed_form_singular_values"] == pytest.approx([1.5, 1.0, sqrt(3) / 2])


def test_six_joint_wrist_7_19():
    J = six_joint_wrist()
    assert np.allclose(J @ J.T, 2 * np.eye(3), atol=1e-12)
    assert np.allclose(relative_manipulabilities(J, 1), 1 / sqrt(2), atol=1e-12)
    assert np.allclose(relative_manipulabilities(J, 2), 1 / sqrt(5), atol=1e-12)
    ref = np.array(FIG["jacobian_7_19"]["J"])
    phase = np.arctan2(ref[1, 1], ref[0, 1])
    assert np.allclose(six_joint_wrist(phase), ref, atol=2e-4)
    design, _ = wrist_design(joints=6)
    t = design.table
    assert np.allclose(t.jacobian(t.q_nominal)[3:], J, atol=1e-12)
    # Table 7.2: every |alpha| = arccos(1/sqrt 5) or its supplement (116.57 deg)
    al = np.degrees(np.abs(np.array(t.alpha[:-1])))
    assert np.allclose(np.minimum(al, 180 - al), 63.4349, atol=1e-3)
