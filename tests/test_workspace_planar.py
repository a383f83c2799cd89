"""The exact planar 3R method: closed forms against forward kinematics and brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftpin
from ftpin.robots import planar_3r_urdf
from ftpin.workspace import (
    Planar3R,
    PlanarArmError,
    artificial_limits,
    failure_tolerant_workspace,
    physical_limits,
)
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.planar import interval_cos_range

LIMITS = {"joint1": (-1.2, 0.4), "joint2": (-1.8, 1.4), "joint3": (-1.6, 0.2)}


@pytest.fixture(scope="module")
def arm() -> ftpin.Arm:
    return ftpin.Arm.from_urdf(planar_3r_urdf((1.0, 0.8, 0.6)), tip="tool")


@pytest.fixture(scope="module")
def planar(arm: ftpin.Arm) -> Planar3R:
    return Planar3R.from_arm(arm, (0, 1), physical_limits(arm))


def test_geometry_read_from_the_urdf(planar: Planar3R) -> None:
    assert planar.lengths == pytest.approx((1.0, 0.8, 0.6))
    assert planar.signs == (1.0, 1.0, 1.0)


def test_forward_map_matches_pinocchio(arm: ftpin.Arm, planar: Planar3R) -> None:
    Q = arm.sample(50, seed=0)
    ref = KinematicChain.from_arm(arm).positions(Q)[:, :2]
    np.testing.assert_allclose(planar.positions(Q), ref, atol=1e-12)


def test_interval_cos_range_against_a_dense_scan() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        a = rng.uniform(-4, 4)
        b = a + rng.uniform(0.1, 2 * math.pi)
        phi = rng.uniform(-7, 7, 5)
        lo, hi = interval_cos_range(a, b, phi)
        th = np.linspace(a, b, 20001)
        c = np.cos(th[None, :] - phi[:, None])
        np.testing.assert_allclose(lo, c.min(axis=1), atol=1e-7)
        np.testing.assert_allclose(hi, c.max(axis=1), atol=1e-7)


@pytest.mark.parametrize("k", [0, 1, 2])
def test_locked_joint_images_are_annuli(arm: ftpin.Arm, planar: Planar3R, k: int) -> None:
    # FK of joint k locked at theta, the others over the full circle, fills the closed-form
    # annulus: every image inside, and the extreme radii reached
    rng = np.random.default_rng(k)
    l1, l2, l3 = planar.lengths
    for theta in (-2.5, -0.3, 0.9, 3.0):
        Q = rng.uniform(-math.pi, math.pi, (60000, 3))
        Q[:, k] = theta
        P = planar.positions(Q)
        z = P[:, 0] + 1j * P[:, 1]
        if k == 0:
            d = np.abs(z - l1 * np.exp(1j * theta))
            lo, hi = abs(l2 - l3), l2 + l3
        elif k == 1:
            c = abs(l1 + l2 * np.exp(1j * theta))
            d, lo, hi = np.abs(z), abs(c - l3), c + l3
        else:
            L = abs(l2 + l3 * np.exp(1j * theta))
            d, lo, hi = np.abs(z), abs(l1 - L), l1 + L
        assert d.min() >= lo - 1e-9 and d.max() <= hi + 1e-9
        assert d.min() == pytest.approx(lo, abs=0.01) and d.max() == pytest.approx(hi, abs=0.01)


@pytest.mark.parametrize("k", [0, 1, 2])
def test_tolerant_sets_against_a_lock_angle_scan(arm: ftpin.Arm, planar: Planar3R, k: int) -> None:
    # x in the intersection over theta in A_k of W_k(theta), by brute force over 2001 angles
    art = artificial_limits(arm, LIMITS)
    pts = np.random.default_rng(5).uniform(-2.4, 2.4, (3000, 2))
    got = planar.tolerant(pts, k, art)
    l1, l2, l3 = planar.lengths
    z = pts[:, 0] + 1j * pts[:, 1]
    ok = np.ones(len(pts), dtype=bool)
    for theta in np.linspace(art.lower[k], art.upper[k], 2001):
        if k == 0:
            d = np.abs(z - l1 * np.exp(1j * theta))
            ok &= (d >= abs(l2 - l3) - 1e-3) & (d <= l2 + l3 + 1e-3)
        elif k == 1:
            c = abs(l1 + l2 * np.exp(1j * theta))
            ok &= (np.abs(z) >= abs(c - l3) - 1e-3) & (np.abs(z) <= c + l3 + 1e-3)
        else:
            L = abs(l2 + l3 * np.exp(1j * theta))
            ok &= (np.abs(z) >= abs(l1 - L) - 1e-3) & (np.abs(z) <= l1 + L + 1e-3)
    # the scan's slack of 1e-3 m may admit points within 1e-3 of a boundary
    assert np.all(ok[got])
    assert np.mean(got == ok) > 0.998


def test_workspace_membership_of_images_and_of_far_points(arm: ftpin.Arm, planar: Planar3R) -> None:
    art = artificial_limits(arm, LIMITS)
    rng = np.random.default_rng(2)
    Q = rng.uniform(art.lo, art.hi, (4000, 3))
    inside = planar.in_workspace(planar.positions(Q), art, 0.01)
    assert inside.mean() > 0.99  # misses only at the boundary, within the scan's step
    # images of configurations outside A, far from W's image: not in W
    out = planar.in_workspace(np.array([[0.0, 2.3], [-2.3, 0.1], [0.05, 0.05]]), art, 0.01)
    assert not out.any()


def test_equal_link_full_circle_ftw_is_empty() -> None:
    # with A = Φ, joint 2 locked at π folds links 1 and 2 (W_2(π) is the disk |p| <= 1) and
    # locked at 0 leaves the annulus 1 <= |p| <= 3: only the circle |p| = 1 survives
    arm = ftpin.Arm.from_example("planar3r")
    ftw = failure_tolerant_workspace(arm, resolution=0.05, progress=False)
    assert ftw.method == "exact"
    assert ftw.w_measure == pytest.approx(math.pi * 9, rel=0.01)
    assert ftw.ftw_measure == 0.0
    assert ftw.tolerant_measure(("joint2",)) == 0.0


def test_exact_area_converges_with_the_resolution(arm: ftpin.Arm) -> None:
    a = failure_tolerant_workspace(arm, LIMITS, task="vx,vy", resolution=0.08, progress=False)
    b = failure_tolerant_workspace(arm, LIMITS, task="vx,vy", resolution=0.04, progress=False)
    assert a.method == b.method == "exact"
    assert b.ftw_measure > 0.3
    # midpoint sums: the change is a small part of the coarse grid's boundary band
    assert abs(a.ftw_measure - b.ftw_measure) <= 0.25 * a.band
    assert a.w_measure == pytest.approx(b.w_measure, rel=0.01)


def test_two_failures_leave_no_area_for_a_planar_3r(arm: ftpin.Arm) -> None:
    ftw = failure_tolerant_workspace(
        arm, LIMITS, task="vx,vy", failures=2, resolution=0.05, progress=False
    )
    assert ftw.method == "exact"
    assert ftw.ftw_measure == 0.0 and "zero area" in ftw.note
    assert ftw.tolerant_measure(("joint1",)) > 0  # single failures still have their sets


def test_exact_method_refuses_arms_it_does_not_cover() -> None:
    arm = ftpin.Arm.from_example("panda")
    with pytest.raises(PlanarArmError, match="sampled"):
        failure_tolerant_workspace(arm, method="exact", resolution=0.1)
    limited = ftpin.Arm.from_urdf(planar_3r_urdf(limit=2.0), tip="tool")
    with pytest.raises(PlanarArmError, match="full-circle"):
        failure_tolerant_workspace(limited, task="vx,vy", method="exact", resolution=0.1)
