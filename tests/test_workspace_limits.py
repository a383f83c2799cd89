"""Joint ranges of the workspace (ftpin/workspace/limits.py): physical limits from the URDF
(read here with Pinocchio directly), artificial limits inside them, and their parsing."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import ftpin
from ftpin.robots import planar_3r_urdf
from ftpin.workspace import LimitsError, artificial_limits, parse_limits, physical_limits


@pytest.fixture(scope="module")
def arm() -> ftpin.Arm:
    return ftpin.Arm.from_example("planar3r")


def test_physical_limits_are_the_urdf_limits() -> None:
    """The Panda's limits, read from its URDF by Pinocchio (no ftpin code in between)."""
    panda = ftpin.Arm.from_example("panda")
    model = pin.buildModelFromUrdf(str(panda.urdf_path))
    phys = physical_limits(panda)
    for k, name in enumerate(panda.joint_names):
        j = model.joints[model.getJointId(name)]
        assert phys.lower[k] == pytest.approx(model.lowerPositionLimit[j.idx_q])
        assert phys.upper[k] == pytest.approx(model.upperPositionLimit[j.idx_q])
    assert not phys.full_circle.any() and all(phys.angular)


def test_full_circle_joints_and_ranges_wider_than_a_turn() -> None:
    full = physical_limits(ftpin.Arm.from_example("planar3r"))
    assert full.full_circle.all()
    np.testing.assert_allclose(full.span, 2 * math.pi)
    limited = physical_limits(ftpin.Arm.from_urdf(planar_3r_urdf(limit=2.0), tip="tool"))
    np.testing.assert_allclose(limited.lo, -2.0)
    np.testing.assert_allclose(limited.hi, 2.0)
    assert not limited.full_circle.any()


def test_artificial_limits_replace_only_the_given_joints(arm: ftpin.Arm) -> None:
    a = artificial_limits(arm, {"joint2": (-0.5, 1.0)})
    assert a.lower == (-math.pi, -0.5, -math.pi) and a.upper == (math.pi, 1.0, math.pi)
    assert a.to_dict()["joint2"] == [-0.5, 1.0]
    assert artificial_limits(arm, a) == a  # a full JointLimits passes through
    assert "joint2=-28.65:57.3 deg" in a.describe()


@pytest.mark.parametrize(
    ("limits", "match"),
    [
        ({"joint1": (-4.0, 0.0)}, "outside its physical limits"),
        ({"joint2": (1.0, 0.5)}, "reversed"),
        ({"joint3": (0.2, 0.2)}, "empty"),
        ({"tool_joint": (0.0, 1.0)}, "not an actuated joint"),
        ({"nope": (0.0, 1.0)}, "the arm's joints are joint1, joint2, joint3"),
        ({"joint1": (0.0, math.inf)}, "finite"),
    ],
)
def test_bad_artificial_limits(arm: ftpin.Arm, limits: dict, match: str) -> None:
    with pytest.raises(LimitsError, match=match):
        artificial_limits(arm, limits)


def test_limits_of_another_arm_are_refused(arm: ftpin.Arm) -> None:
    other = physical_limits(ftpin.Arm.from_example("panda"))
    with pytest.raises(LimitsError, match="the arm's joints"):
        artificial_limits(arm, other)


def test_limits_text(arm: ftpin.Arm) -> None:
    got = parse_limits("joint1=-90:90, joint3=20:100", arm)
    assert got["joint1"] == pytest.approx((-math.pi / 2, math.pi / 2))
    assert got["joint3"] == pytest.approx((math.radians(20), math.radians(100)))
    assert parse_limits("joint1=-1:1", arm, degrees=False) == {"joint1": (-1.0, 1.0)}
    for bad in ("joint1", "joint1=a:b", "joint1=1:2,joint1=3:4", ""):
        with pytest.raises(LimitsError):
            parse_limits(bad, arm)


def test_limits_of_the_wrong_type_are_refused() -> None:
    arm = ftpin.Arm.from_example("planar3r")
    # the text form passed where a mapping goes used to escape as dict()'s ValueError
    with pytest.raises(LimitsError, match="parse_limits reads the text form"):
        artificial_limits(arm, "joint1=-90:90")  # type: ignore[arg-type]
    with pytest.raises(LimitsError, match="must be a string"):  # was an AttributeError
        parse_limits(5, arm)  # type: ignore[arg-type]
