"""Arms known by name (ftpin.robots): the catalogue, the installed files and the built-in
planar 3R, whose kinematics and inertia are checked against a hand-written closed form."""

from __future__ import annotations

import numpy as np
import pytest
from _robots import planar_3r_closed_form

from ftpin.arm import Arm
from ftpin.errors import UnknownRobotError
from ftpin.robots import (
    BUILTIN_ROBOTS,
    EXAMPLE_ROBOTS,
    BuiltinRobot,
    ExampleRobot,
    example_robot,
    example_robots_dir,
    known_robots,
    planar_3r_urdf,
)


def test_catalogue_names_and_lookup():
    names = known_robots()
    assert names[: len(EXAMPLE_ROBOTS)] == list(EXAMPLE_ROBOTS)
    assert {"panda", "ur5", "planar3r"} <= set(names) and len(set(names)) == len(names)
    assert isinstance(example_robot(" Panda "), ExampleRobot)
    assert isinstance(example_robot("PLANAR3R"), BuiltinRobot)
    with pytest.raises(UnknownRobotError, match="panda") as err:
        example_robot("nope")
    assert isinstance(err.value, KeyError)


@pytest.mark.parametrize("name", list(EXAMPLE_ROBOTS))
def test_installed_files_exist_and_load(name):
    robot = EXAMPLE_ROBOTS[name]
    assert robot.urdf_path.is_file()
    assert robot.srdf_path is None or robot.srdf_path.is_file()
    assert robot.urdf_path.is_relative_to(example_robots_dir())
    arm = Arm.from_example(name)
    assert arm.tip == robot.tip and arm.default_task == robot.task
    if robot.q_ref_deg is not None:
        np.testing.assert_allclose(np.degrees(arm.q_ref), robot.q_ref_deg, atol=1e-12)


@pytest.mark.parametrize("lengths,mass", [((1.0, 1.0, 1.0), 10.0), ((0.7, 0.4, 0.25), 2.5)])
def test_planar_3r_matches_the_closed_form(lengths, mass):
    arm = Arm.from_urdf(planar_3r_urdf(lengths, mass), tip="tool")
    assert arm.joint_names == ("joint1", "joint2", "joint3")
    for q in np.random.default_rng(1).uniform(-3, 3, (5, 3)):
        tip, J, H = planar_3r_closed_form(q, lengths, mass)
        np.testing.assert_allclose(arm.tip_placement(q).translation[:2], tip, atol=1e-12)
        np.testing.assert_allclose(arm.jacobian(q, "vx,vy"), J, atol=1e-12)
        np.testing.assert_allclose(arm.inertia(q), H, rtol=1e-12, atol=1e-12)


def test_planar_3r_options():
    arm = Arm.from_urdf(planar_3r_urdf(with_inertia=False, limit=1.0), tip="tool")
    assert not arm.has_dynamics
    np.testing.assert_array_equal(arm.lower, -1.0)
    np.testing.assert_array_equal(arm.upper, 1.0)
    builtin = BUILTIN_ROBOTS["planar3r"]
    arm = Arm.from_example("planar3r")
    assert arm.default_task == builtin.task == "vx,vy"
    np.testing.assert_allclose(np.degrees(arm.q_ref), builtin.q_ref_deg)
    assert builtin.build() == planar_3r_urdf()
