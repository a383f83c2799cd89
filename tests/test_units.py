"""Units of the indices (ftpin.analysis.units), checked by dimensional analysis: scaling every
length of an arm by s multiplies a quantity of unit kg^a m^b by s^b, scaling every mass by
c multiplies it by c^a. The arms are built twice and analysed; the units are not consulted.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from _robots import random_arm_urdf

import ftpin
from ftpin.analysis.units import MIXED, IndexUnits, joint_unit, power_unit
from ftpin.arm import Arm
from ftpin.robots import planar_3r_urdf


def exponents(unit: str) -> tuple[int, int]:
    """(kg exponent, m exponent) of a unit string."""
    if unit == "1":
        return 0, 0
    kg = m = 0
    for base, e in re.findall(r"(kg|m)(?:\^(-?\d+))?", unit):
        if base == "kg":
            kg = int(e or 1)
        else:
            m = int(e or 1)
    return kg, m


def scaled_urdf(xml: str, length: float, mass: float) -> str:
    """Every length (origins, COMs) times ``length``, every mass times ``mass``, inertia tensors
    times ``mass * length^2``, prismatic limits times ``length``."""

    def xyz(mt: re.Match[str]) -> str:
        v = [float(x) * length for x in mt.group(2).split()]
        return f'{mt.group(1)}="{v[0]!r} {v[1]!r} {v[2]!r}"'

    out = re.sub(r'(<origin xyz)="([^"]+)"', xyz, xml)
    out = re.sub(
        r'(<mass value)="([^"]+)"', lambda mt: f'{mt.group(1)}="{float(mt.group(2)) * mass!r}"', out
    )
    for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
        out = re.sub(
            rf'({key})="([^"]+)"',
            lambda mt: f'{mt.group(1)}="{float(mt.group(2)) * mass * length**2!r}"',
            out,
        )
    return out


def check_scaling(xml: str, q: np.ndarray, task: str, s: float = 1.7, c: float = 2.3) -> None:
    base = ftpin.analyze(Arm.from_urdf(xml, tip="tool"), q, task=task, failures=1)
    u = base.units
    for ls, ms in ((s, 1.0), (1.0, c)):
        other = ftpin.analyze(
            Arm.from_urdf(scaled_urdf(xml, ls, ms), tip="tool"), q, task=task, failures=1
        )

        def factor(unit: str, ls: float = ls, ms: float = ms) -> float:
            a, b = exponents(unit)
            return ms**a * ls**b

        pairs = [
            (base.manipulability, other.manipulability, u.manipulability),
            (base.min_singular_value, other.min_singular_value, u.min_singular_value),
            (base.condition_number, other.condition_number, u.condition_number),
            (base.dynamic_manipulability, other.dynamic_manipulability, u.dynamic),
        ]
        for fa, fb in zip(base.failures, other.failures, strict=True):
            pairs += [
                (fa.reduced_manipulability, fb.reduced_manipulability, u.manipulability),
                (fa.relative_manipulability, fb.relative_manipulability, u.relative),
                (fa.dynamic_locked, fb.dynamic_locked, u.dynamic),
                (fa.dynamic_locked_published, fb.dynamic_locked_published, u.dynamic),
                (fa.dynamic_free, fb.dynamic_free, u.dynamic),
                (fa.relative_dynamic, fb.relative_dynamic, u.relative),
            ]
        checked = 0
        for a, b, unit in pairs:
            if a is None or unit == MIXED or not math.isfinite(a) or a == 0:
                continue
            assert b == pytest.approx(a * factor(unit), rel=1e-7), (unit, a, b, ls, ms)
            checked += 1
        assert checked >= 4  # w, sigma_min, cond, d at least


@pytest.mark.parametrize("task", ["vx,vy", "wz", "vx,wz"])
def test_planar_3r_indices_scale_as_their_units(task):
    q = np.radians([10.0, 50.0, -70.0])
    check_scaling(planar_3r_urdf(), q, task)


@pytest.mark.parametrize("task", ["spatial", "position", "orientation"])
def test_random_revolute_arm_indices_scale_as_their_units(task):
    xml = random_arm_urdf(7, 3)
    check_scaling(xml, np.random.default_rng(0).uniform(-1, 1, 7), task)


def test_derived_units():
    rrr = ("revolute",) * 3
    u = IndexUnits.of(("vx", "vy"), rrr)
    assert (u.manipulability, u.min_singular_value, u.dynamic) == ("m^2", "m", "kg^-2 m^-2")
    assert IndexUnits.of(("wz",), rrr).manipulability == "1"
    spatial = IndexUnits.of(("vx", "vy", "vz", "wx", "wy", "wz"), ("revolute",) * 7)
    assert spatial.manipulability == "m^3" and spatial.min_singular_value == MIXED
    assert spatial.dynamic == "kg^-6 m^-9"
    ppp = IndexUnits.of(("vx", "vy", "vz"), ("prismatic",) * 3)
    assert (ppp.manipulability, ppp.min_singular_value, ppp.dynamic) == ("1", "1", "kg^-3")
    mixed = IndexUnits.of(("vx", "vy", "vz"), ("prismatic", "revolute", "revolute", "revolute"))
    assert mixed.manipulability == mixed.dynamic == MIXED
    assert mixed.q == ("m", "rad", "rad", "rad") and mixed.relative == "1"
    square = IndexUnits.of(("vx", "vy"), ("prismatic", "revolute"))  # one minor: k = 1
    assert square.manipulability == "m" and square.dynamic == "kg^-2 m^-1"
    assert joint_unit("continuous") == "rad" and joint_unit("prismatic") == "m"
    assert power_unit(0, 0) == "1" and power_unit(-1, 1) == "kg^-1 m"


def test_prismatic_joints_are_metres_in_the_report():
    xml = random_arm_urdf(4, 2, prismatic=(1,))
    arm = Arm.from_urdf(xml, tip="tool")
    q = np.array([0.3, 0.2, -0.4, 1.0])
    rep = ftpin.analyze(arm, q, task="position")
    text = str(rep)
    assert "q [deg; m for prismatic]:" in text
    assert "j2=0.2 m" in text and f"j1={math.degrees(0.3):.4g} " in text
    assert "j2=11.46" not in text  # 0.2 m is not 11.46 degrees
    d = rep.to_dict()
    assert d["joint_types"] == ["revolute", "prismatic", "revolute", "revolute"]
    assert d["units"]["q"] == ["rad", "m", "rad", "rad"] and d["q"][1] == 0.2
    assert d["units"]["manipulability"] == MIXED
    assert "[mixed]" in text


def test_all_prismatic_arm_indices_scale_as_their_units():
    """Three prismatic joints, task position: w and sigma_min are dimensionless, d is kg^-3."""
    xml = random_arm_urdf(3, 5, prismatic=(0, 1, 2))
    assert IndexUnits.of(("vx", "vy", "vz"), ("prismatic",) * 3).dynamic == "kg^-3"
    check_scaling(xml, np.zeros(3), "position")
