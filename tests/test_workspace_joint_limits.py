"""Joint ranges of the workspace (ftpin/workspace/joint_limits.py): physical limits from the
URDF (read here with Pinocchio directly), full circles (±2π, and ±π within FULL_CIRCLE_TOL),
artificial limits inside them, and their parsing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ftpin
from ftpin.robots import planar_3r_urdf
from ftpin.workspace import (
    JointRangeError,
    artificial_limits,
    failure_tolerant_workspace,
    parse_limits,
    physical_limits,
)
from ftpin.workspace.joint_limits import FULL_CIRCLE_TOL

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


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
        ({"joint2": (1.0, 0.5)}, "reversed"),
        ({"joint3": (0.2, 0.2)}, "empty"),
        ({"tool_joint": (0.0, 1.0)}, "not an actuated joint"),
        ({"nope": (0.0, 1.0)}, "the arm's joints are joint1, joint2, joint3"),
        ({"joint1": (0.0, math.inf)}, "finite"),
    ],
)
def test_bad_artificial_limits(arm: ftpin.Arm, limits: dict, match: str) -> None:
    with pytest.raises(JointRangeError, match=match):
        artificial_limits(arm, limits)


def test_limits_of_another_arm_are_refused(arm: ftpin.Arm) -> None:
    other = physical_limits(ftpin.Arm.from_example("panda"))
    with pytest.raises(JointRangeError, match="the arm's joints"):
        artificial_limits(arm, other)


def test_limits_text(arm: ftpin.Arm) -> None:
    got = parse_limits("joint1=-90:90, joint3=20:100", arm)
    assert got["joint1"] == pytest.approx((-math.pi / 2, math.pi / 2))
    assert got["joint3"] == pytest.approx((math.radians(20), math.radians(100)))
    assert parse_limits("joint1=-1:1", arm, degrees=False) == {"joint1": (-1.0, 1.0)}
    for bad in ("joint1", "joint1=a:b", "joint1=1:2,joint1=3:4", ""):
        with pytest.raises(JointRangeError):
            parse_limits(bad, arm)


def test_limits_of_the_wrong_type_are_refused() -> None:
    arm = ftpin.Arm.from_example("planar3r")
    # the text form passed where a mapping goes used to escape as dict()'s ValueError
    with pytest.raises(JointRangeError, match="parse_limits reads the text form"):
        artificial_limits(arm, "joint1=-90:90")  # type: ignore[arg-type]
    with pytest.raises(JointRangeError, match="must be a string"):  # was an AttributeError
        parse_limits(5, arm)  # type: ignore[arg-type]


def _urdf_limits(arm: ftpin.Arm) -> list[tuple[float, float]]:
    """The arm joints' URDF limits as Pinocchio reads them (no ftpin code in between)."""
    model = pin.buildModelFromUrdf(str(arm.urdf_path))
    out = []
    for name in arm.joint_names:
        j = model.joints[model.getJointId(name)]
        out.append((model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]))
    return out


@pytest.mark.parametrize("robot", ["ur5", "ur10"])
def test_two_turn_ranges_are_the_urdf_range_and_the_full_circle(robot: str) -> None:
    """A UR joint of ±2π keeps its URDF range (it was folded to [-2π, -4e-13]) and is the full
    circle; any sub-range of it is valid, and so is the whole URDF range."""
    arm = ftpin.Arm.from_example(robot)
    phys = physical_limits(arm)
    urdf = _urdf_limits(arm)
    np.testing.assert_allclose(np.column_stack([phys.lower, phys.upper]), np.array(urdf))
    assert phys.full_circle.all()
    assert "shoulder_pan_joint=full circle (-360:360 deg)" in phys.describe()
    assert phys.to_dict()["shoulder_pan_joint"] == pytest.approx(list(urdf[0]))
    turn = phys.one_turn()  # what the methods compute with
    np.testing.assert_allclose(turn.span, 2 * math.pi, rtol=1e-12)
    assert turn.lower == phys.lower
    for text in ("shoulder_pan_joint=-180:180", "wrist_1_joint=-90:90", "wrist_2_joint=-360:360"):
        art = artificial_limits(arm, parse_limits(text, arm))
        name, rng = text.split("=")
        lo, hi = (math.radians(float(v)) for v in rng.split(":"))
        k = arm.joint_names.index(name)
        assert (art.lower[k], art.upper[k]) == pytest.approx((lo, hi))


def test_a_urdf_pi_of_five_digits_is_the_full_circle(tmp_path: Path) -> None:
    """README's my_arm.urdf has ±3.14159, 5.3e-6 rad short of ±π: the full circle, within the
    stated tolerance; 2e-4 rad short is a limited joint."""
    arm = ftpin.Arm.from_urdf(EXAMPLES / "my_arm.urdf", tip="tool")
    (lo, hi), *_ = _urdf_limits(arm)
    assert 0 < 2 * math.pi - (hi - lo) < FULL_CIRCLE_TOL
    assert physical_limits(arm).full_circle.all()
    short = math.pi - 1e-4
    text = (EXAMPLES / "my_arm.urdf").read_text().replace("3.14159", f"{short:.10f}")
    (tmp_path / "short.urdf").write_text(text)
    limited = physical_limits(ftpin.Arm.from_urdf(tmp_path / "short.urdf", tip="tool"))
    assert not limited.full_circle.any()
    short_arm = ftpin.Arm.from_urdf(tmp_path / "short.urdf", tip="tool")
    with pytest.raises(JointRangeError, match=r"outside its physical limits \[-3.14149, 3.14149\]"):
        artificial_limits(short_arm, {"joint1": (-math.pi, math.pi)})


def test_outside_a_limited_range_prints_numbers_that_differ() -> None:
    """The refusal printed the same numbers on both sides of "outside" when they differed
    past the sixth digit."""
    arm = ftpin.Arm.from_urdf(planar_3r_urdf(limit=2.0), tip="tool")
    with pytest.raises(JointRangeError, match=r"\[-2.0000001, 1\] rad are outside .* \[-2, 2\]"):
        artificial_limits(arm, {"joint1": (-2.0000001, 1.0)})
    assert artificial_limits(arm, {"joint1": (-2.0 - 1e-10, 1.0)}).lower[0] == -2.0


def test_my_arm_is_computed_exactly_and_its_full_circle_ftw_is_empty() -> None:
    """With full-circle limits the equal-link FTW is empty (docs/theory.md §7.2: joint 2
    locked at 0 and at π leaves disjoint sets); it was sampled and reported as 0.1 m^2."""
    arm = ftpin.Arm.from_urdf(EXAMPLES / "my_arm.urdf", tip="tool")
    r = failure_tolerant_workspace(arm, task="vx,vy", resolution=0.1, progress=False)
    assert r.method == "exact" and r.ftw_measure == 0.0
    assert abs(r.w_measure - 9 * math.pi) < 2 * math.pi * 3 * 0.1  # the disk of radius 3
    full = artificial_limits(arm, {"joint1": (-math.pi, math.pi)})
    assert full.full_circle.all()


@pytest.mark.parametrize("text", ["joint2=170:190", "joint2=-190:-170", "joint2=90:400"])
def test_ranges_across_pi_on_a_full_circle_are_valid(arm: ftpin.Arm, text: str) -> None:
    got = artificial_limits(arm, parse_limits(text, arm))
    lo, hi = (math.radians(float(v)) for v in text.split("=")[1].split(":"))
    assert (got.lower[1], got.upper[1]) == pytest.approx((lo, hi))
    assert got.full_circle[1] == (hi - lo >= 2 * math.pi)


def test_the_same_arc_written_two_ways_gives_the_same_sets(arm: ftpin.Arm) -> None:
    """170:190 deg and -190:-170 deg are one arc of the circle: W and every tolerant set are
    the same cells, with the exact and with the sampled method."""
    for method in ("exact", "sampled"):
        a, b = (
            failure_tolerant_workspace(
                arm, parse_limits(f"joint2={t}", arm), resolution=0.1, method=method,
                progress=False,
            )
            for t in ("170:190", "-190:-170")
        )  # fmt: skip
        assert a.w.any() and np.array_equal(a.w, b.w)
        for k in a.tolerant:
            assert np.array_equal(a.tolerant[k], b.tolerant[k]), (method, k)
