"""The placeholder-inertia check: real arms pass, placeholder masses and inertias and the
thin rods ftpin used to emit are reported (expected masses from the tube closed form)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pinocchio as pin
import pytest
from dh_tables import pin_model

import ftpin
from ftpin.dh import DHTable
from ftpin.errors import FtpinError
from ftpin.io.urdf.emit import from_dh
from ftpin.io.urdf.inertia import expected_link_mass, placeholder_inertia
from ftpin.io.urdf.links import DEFAULT_DENSITY, arm_scale


def _table() -> DHTable:
    return DHTable.standard(
        alpha=[90, -90, 90, -90, 90, -90, 0],
        a=[0, 0, 0.08, 0.08, 0, 0.09, 0],
        theta=[0, 0, 0, 0, 0, 0, 0],
        d=[0.33, 0, 0.32, 0, 0.38, 0, 0.2],
        degrees=True,
    )


@pytest.mark.parametrize("robot", ["panda", "ur10", "kinova", "so101"])
def test_real_arms_pass(robot: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arm = ftpin.Arm.from_example(robot)
    assert placeholder_inertia(arm.model) == ()


def test_builtin_planar_arm_and_emitted_arms_pass():
    assert placeholder_inertia(ftpin.Arm.load("planar3r").model) == ()
    assert placeholder_inertia(pin_model(from_dh(_table()))) == ()
    assert placeholder_inertia(pin_model(from_dh(_table(), motor_mass=2.0))) == ()


def test_expected_mass_is_the_tube_closed_form():
    # scale 1 m: R = 0.11 m, wall 0.011 m; housing 1.5 R, wall 1.5 t, length 4 R; tube 0.5 m
    R, ri = 0.11, 0.099
    housing = math.pi * ((1.5 * R) ** 2 - (1.5 * ri) ** 2) * 4 * R
    tube = math.pi * (R * R - ri * ri) * 0.5
    assert expected_link_mass(0.5, 1.0) == pytest.approx(DEFAULT_DENSITY * (housing + tube))


def test_old_thin_rods_are_reported_as_a_whole():
    t = _table()
    r = 0.04 * arm_scale(t)
    found = placeholder_inertia(pin_model(from_dh(t, density=1000.0, link_radius=r, wall=r)))
    assert [b.joint for b in found] == ["(all moving bodies)"]
    assert found[0].mass < found[0].expected_mass / 5
    assert "look like placeholders" in found[0].message


def test_placeholder_masses_and_inertias_are_reported_per_body():
    model = pin_model(from_dh(_table()))
    light = pin.Model(model)
    light.inertias[3] = pin.Inertia(1e-3, light.inertias[3].lever, light.inertias[3].inertia * 1e-3)
    found = placeholder_inertia(light)
    assert [b.joint for b in found] == ["joint3"]
    assert "mass 0.001 kg" in found[0].message and "joint3" in found[0].message
    flat = pin.Model(model)
    m = float(flat.inertias[5].mass)
    flat.inertias[5] = pin.Inertia(m, flat.inertias[5].lever, 1e-9 * np.eye(3))
    found = placeholder_inertia(flat)
    assert [b.joint for b in found] == ["joint5"]
    assert "largest moment of inertia 1e-09 kg m^2" in found[0].message
    everything = pin.Model(model)
    for j in range(1, everything.njoints):
        everything.inertias[j] = pin.Inertia(1e-3, everything.inertias[j].lever, 1e-9 * np.eye(3))
    found = placeholder_inertia(everything)
    assert len(found) == 8 and found[-1].joint == "(all moving bodies)"


def test_bad_input():
    with pytest.raises(FtpinError, match=r"needs a pinocchio\.Model, got str"):
        placeholder_inertia("arm.urdf")  # type: ignore[arg-type]
    assert placeholder_inertia(pin.Model()) == ()
