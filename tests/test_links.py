"""Link geometry and inertia of emitted arms: thick-walled tubes against their closed forms
(integrated numerically and by the parallel-axis theorem), and the dynamic manipulability of a
Panda-shaped design against the Panda's own."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pinocchio as pin
import pytest
from dh_tables import pin_model

import ftpin
from ftpin.design import dh_from_jacobian
from ftpin.dh import DHTable
from ftpin.errors import DesignError
from ftpin.indices import dynamic_manipulability
from ftpin.io.urdf.emit import from_dh
from ftpin.io.urdf.links import (
    DEFAULT_RADIUS_FRACTION,
    DEFAULT_WALL_FRACTION,
    LinkTubes,
    Primitive,
    arm_scale,
    mass_properties,
    tube_inertia,
)


def _tube_by_quadrature(outer: float, inner: float, length: float) -> np.ndarray:
    """Inertia per unit mass of a hollow cylinder about its centre by midpoint quadrature
    over (rho, z) in cylindrical coordinates (the phi integral in closed form)."""
    k = 400
    rho = inner + (np.arange(k) + 0.5) * (outer - inner) / k
    z = -length / 2 + (np.arange(k) + 0.5) * length / k
    R, Z = np.meshgrid(rho, z, indexing="ij")
    w = R  # the Jacobian rho of cylindrical coordinates (uniform density)
    mass = w.sum()
    izz = (w * R**2).sum() / mass  # x^2 + y^2 = rho^2
    ixx = (w * (R**2 / 2 + Z**2)).sum() / mass  # <y^2> over phi = rho^2 / 2
    return np.diag([ixx, ixx, izz])


@pytest.mark.parametrize(("outer", "inner", "length"), [(0.05, 0.045, 0.4), (0.03, 0.0, 0.1)])
def test_tube_inertia_is_the_thick_walled_cylinder(outer: float, inner: float, length: float):
    np.testing.assert_allclose(
        tube_inertia(outer, inner, length),
        _tube_by_quadrature(outer, inner, length),
        rtol=1e-4,
    )
    # the difference of two solid cylinders of the same density gives the same tube
    mo, mi = outer**2, inner**2  # masses per pi rho h
    solid = lambda r: np.diag([(3 * r * r + length**2) / 12] * 2 + [r * r / 2])  # noqa: E731
    np.testing.assert_allclose(
        tube_inertia(outer, inner, length), (mo * solid(outer) - mi * solid(inner)) / (mo - mi)
    )


def test_link_of_two_tubes_matches_the_parallel_axis_theorem():
    # a revolute link of length L: housing tube (1.5 r, wall 1.5 w, length 4 r) at the origin
    # and a tube (r, wall w, length L) along x from the origin; no table masses
    L, r, w, rho = 0.6, 0.04, 0.004, 2700.0
    t = DHTable.standard(alpha=[0.0], a=[L], theta=[0.0], d=[0.0])
    body = pin_model(from_dh(t, density=rho, link_radius=r, wall=w)).inertias[1]
    R, ri = 1.5 * r, 1.5 * (r - w)
    m_h = rho * math.pi * (R * R - ri * ri) * 4 * r
    m_t = rho * math.pi * (r * r - (r - w) ** 2) * L
    m = m_h + m_t
    assert body.mass == pytest.approx(m, rel=1e-12)
    cx = m_t * (L / 2) / m
    np.testing.assert_allclose(body.lever, [cx, 0, 0], atol=1e-15)
    # about the centre of mass: each tube's own inertia plus m d^2 for the axes it is off
    Ih = m_h * tube_inertia(R, ri, 4 * r)
    It_own = tube_inertia(r, r - w, L)  # along z; the tube lies along x: swap x and z
    It = m_t * np.diag([It_own[2, 2], It_own[0, 0], It_own[0, 0]])
    shift = np.diag([0.0, 1.0, 1.0])
    expect = Ih + m_h * cx**2 * shift + It + m_t * (L / 2 - cx) ** 2 * shift
    np.testing.assert_allclose(body.inertia, expect, rtol=1e-10, atol=1e-15)


def test_hollow_box_and_motor_masses():
    box = Primitive("box", (0.1, 0.08, 0.3), tuple(map(tuple, np.eye(4))), "m", "b", wall=0.01)
    assert box.volume == pytest.approx(0.1 * 0.08 * 0.3 - 0.08 * 0.06 * 0.3)
    # hollow box = outer minus inner solid box of the same density (I_xx per unit volume)
    outer = 0.1 * 0.08 * 0.3 * (0.08**2 + 0.3**2) / 12
    inner = 0.08 * 0.06 * 0.3 * (0.06**2 + 0.3**2) / 12
    assert box.inertia_per_mass()[0, 0] * box.volume == pytest.approx(outer - inner)
    # a motor adds its mass at the joint, whatever the density
    t = DHTable.standard(alpha=[0.0, 0.0], a=[0.5, 0.4], theta=[0.0, 0.0], d=[0.0, 0.0])
    m0 = pin_model(from_dh(t)).inertias[2].mass
    m1 = pin_model(from_dh(t, motor_mass=1.25)).inertias[2].mass
    assert m1 - m0 == pytest.approx(1.25, rel=1e-12)


def test_defaults_and_the_stated_material():
    t = DHTable.standard(alpha=[0.0, 0.0], a=[0.5, 0.4], theta=[0.0, 0.0], d=[0.1, 0.0])
    assert arm_scale(t) == pytest.approx(0.5)
    r, w = LinkTubes().dimensions(t)
    assert r == pytest.approx(DEFAULT_RADIUS_FRACTION * 0.5)
    assert w == pytest.approx(DEFAULT_WALL_FRACTION * r)
    xml = from_dh(t, density=7850.0, link_radius=0.03, wall=0.002, motor_mass=0.5)
    assert "density 7850 kg/m^3, outer radius 0.03 m, wall 0.002 m" in xml
    assert "a 0.5 kg motor in every joint" in xml
    assert LinkTubes(radius=0.03, wall=0.03).describe(t).startswith("links: solid rods")
    assert LinkTubes().to_dict() == {
        "density": 2700.0,
        "radius": None,
        "wall": None,
        "motor_mass": 0.0,
    }


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"density": -1.0}, "density must be a positive"),
        ({"radius": float("nan")}, "link_radius must be a positive"),
        ({"wall": 0.0}, "wall must be a positive"),
        ({"radius": 0.01, "wall": 0.02}, "wall 0.02 m is thicker than the tube radius 0.01 m"),
        ({"motor_mass": -0.1}, "motor_mass must be a non-negative"),
        ({"motor_mass": True}, "motor_mass must be a non-negative"),
    ],
)
def test_bad_tubes_refused(kwargs: dict, match: str):
    with pytest.raises(DesignError, match=match):
        LinkTubes(**kwargs)


def test_panda_shaped_design_has_the_panda_dynamic_manipulability(tmp_path):
    # the Panda's own spatial Jacobian at its reference posture, turned into a DH arm
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        panda = ftpin.Arm.from_example("panda")
    q = panda.q_ref
    J = panda.jacobian(q, task="spatial")
    d_panda = float(dynamic_manipulability(J, panda.inertia(q)))
    table, q_nom = dh_from_jacobian(J)
    path = tmp_path / "panda_shaped.urdf"
    path.write_text(from_dh(table))
    arm = ftpin.Arm.from_urdf(path, tip="tool")
    np.testing.assert_allclose(arm.jacobian(q_nom, task="spatial"), J, atol=1e-9)
    H = arm.inertia(q_nom)
    d_design = float(dynamic_manipulability(J, H))
    assert 0.1 < d_design / d_panda < 10.0, (d_design, d_panda)
    # the same from Pinocchio's own joint-space inertia (CRBA) of the emitted model
    model = pin.buildModelFromUrdf(str(path))
    Hp = pin.crba(model, model.createData(), q_nom)
    np.testing.assert_allclose(np.triu(Hp), np.triu(H), rtol=1e-10, atol=1e-12)
    # the old placeholder-like arm (water-density solid rods 4 % of the arm's size) was
    # more than four orders of magnitude off
    r = 0.04 * arm_scale(table)
    thin = tmp_path / "thin.urdf"
    thin.write_text(from_dh(table, density=1000.0, link_radius=r, wall=r))
    d_thin = float(dynamic_manipulability(J, ftpin.Arm.from_urdf(thin, tip="tool").inertia(q_nom)))
    assert d_thin / d_panda > 1e4


def test_mass_properties_scales_to_table_masses():
    t = DHTable.standard(alpha=[0.3], a=[0.5], theta=[0.0], d=[0.2], mass=[3.0])
    model = pin_model(from_dh(t))
    assert model.inertias[1].mass == pytest.approx(3.0)
    p = Primitive("cylinder", (0.1, 1.0), tuple(map(tuple, np.eye(4))), "m", "c")
    m, com, inertia = mass_properties([p], 1000.0, 2.0)
    assert m == 2.0 and np.allclose(com, 0)
    np.testing.assert_allclose(np.diag(inertia), 2.0 * np.diag(tube_inertia(0.1, 0.0, 1.0)))
