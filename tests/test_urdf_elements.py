"""Parsing URDF elements (ftpin.io.urdf.elements): joints, limits, numbers, geometry and
materials, each error naming the element and line."""

from __future__ import annotations

import pinocchio as pin
import pytest
from helpers_urdf import INERTIA_1, LIMIT, chain3, doc, expect, joint, line_of, pinocchio_rejects

from ftpin.io.urdf.check import check_urdf
from ftpin.io.urdf.model import JOINT_TYPES

# ------------------------------------------------------------------------------ joints


def test_unknown_joint_type_lists_valid_ones() -> None:
    text = doc(*chain3(j2=joint("j2", "l1", "l2", "hinge")))
    expect(
        text,
        "unknown joint type 'hinge'",
        ", ".join(JOINT_TYPES),
        element="joint 'j2'",
        needle='<joint name="j2"',
    )
    assert pinocchio_rejects(text)


def test_missing_joint_type() -> None:
    text = doc(*chain3(j2='<joint name="j2"><parent link="l1"/><child link="l2"/></joint>'))
    expect(
        text,
        "no type attribute",
        "revolute, continuous",
        element="joint 'j2'",
        needle='<joint name="j2"',
    )
    assert pinocchio_rejects(text)


@pytest.mark.parametrize("jtype", ["revolute", "continuous", "prismatic"])
def test_zero_axis(jtype: str) -> None:
    body = '<axis xyz="0 0 0"/>' + LIMIT
    text = doc(
        *chain3(
            j2=f'<joint name="j2" type="{jtype}"><parent link="l1"/>'
            f'<child link="l2"/>{body}</joint>'
        )
    )
    expect(
        text,
        f"a {jtype} joint needs a non-zero axis",
        element="joint 'j2'",
        needle='<joint name="j2"',
    )
    assert not pinocchio_rejects(text)  # Pinocchio 4.1 accepts it silently


def test_zero_axis_on_fixed_joint_is_irrelevant() -> None:
    text = doc(
        *chain3(
            j2='<joint name="j2" type="fixed"><parent link="l1"/><child link="l2"/>'
            '<axis xyz="0 0 0"/></joint>'
        )
    )
    assert check_urdf(text).joints["j2"].type == "fixed"


@pytest.mark.parametrize("jtype", ["revolute", "prismatic"])
def test_limit_required(jtype: str) -> None:
    text = doc(*chain3(j2=joint("j2", "l1", "l2", jtype, body="")))
    expect(
        text,
        f"a {jtype} joint needs <limit",
        "continuous",
        element="joint 'j2'",
        needle='<joint name="j2"',
    )
    assert pinocchio_rejects(text)


def test_continuous_needs_no_limit() -> None:
    info = check_urdf(doc(*chain3(j2=joint("j2", "l1", "l2", "continuous", body=""))))
    j2 = info.joints["j2"]
    assert (j2.lower, j2.upper, j2.effort, j2.velocity) == (None, None, None, None)


@pytest.mark.parametrize("attr", ["effort", "velocity"])
def test_limit_needs_effort_and_velocity(attr: str) -> None:
    body = LIMIT.replace(f' {attr}="', ' x_unused="')
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=body)))
    expect(
        text, f"<limit> has no {attr} attribute", element="joint 'j2'", needle='<joint name="j2"'
    )
    assert pinocchio_rejects(text)


def test_negative_velocity() -> None:
    text = doc(
        *chain3(j2=joint("j2", "l1", "l2", body=LIMIT.replace('velocity="2"', 'velocity="-2"')))
    )
    expect(text, "velocity=-2 is negative", ">= 0", element="joint 'j2'", needle='<joint name="j2"')


def test_lower_above_upper() -> None:
    body = '<limit lower="1.5" upper="-1" effort="1" velocity="1"/>'
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=body)))
    expect(
        text,
        "lower=1.5 > upper=-1",
        "lower <= upper",
        element="joint 'j2'",
        needle='<joint name="j2"',
    )
    assert not pinocchio_rejects(text)  # Pinocchio 4.1 accepts it silently


def test_limit_defaults_follow_the_urdf_spec() -> None:
    body = '<limit effort="1" velocity="1"/>'
    info = check_urdf(doc(*chain3(j2=joint("j2", "l1", "l2", body=body))))
    j2 = info.joints["j2"]
    model = pin.buildModelFromXML(doc(*chain3(j2=joint("j2", "l1", "l2", body=body))))
    jid = model.getJointId("j2")
    idx = model.joints[jid].idx_q
    assert (j2.lower, j2.upper) == (model.lowerPositionLimit[idx], model.upperPositionLimit[idx])
    assert (j2.lower, j2.upper) == (0.0, 0.0)
    assert any("cannot move" in w and "joint 'j2'" in w for w in info.warnings)


# ------------------------------------------------------------------------------ numbers


BAD_NUMBERS = [
    # (description, replacement for j2, fragments)
    ("origin xyz NaN", '<origin xyz="nan 0 0"/>', ["<origin> xyz='nan'", "not finite"]),
    ("origin rpy inf", '<origin rpy="0 inf 0"/>', ["<origin> rpy='inf'", "not finite"]),
    ("origin xyz 2 numbers", '<origin xyz="1 2"/>', ["xyz='1 2' has 2 components", "3"]),
    ("origin xyz commas", '<origin xyz="1,2,3"/>', ["xyz='1,2,3' has 1 components"]),
    ("origin junk", '<origin xyz="1 2 3x"/>', ["xyz='3x' is not a number"]),
    ("axis NaN", '<axis xyz="0 nan 1"/>', ["<axis> xyz='nan'", "not finite"]),
    ("xacro", '<origin xyz="${l} 0 0"/>', ["unexpanded xacro", "run xacro"]),
]


@pytest.mark.parametrize(
    ("case", "element_xml", "fragments"), BAD_NUMBERS, ids=[c[0] for c in BAD_NUMBERS]
)
def test_bad_vector_numbers(case: str, element_xml: str, fragments: list[str]) -> None:
    body = element_xml + LIMIT
    text = doc(
        *chain3(
            j2=f'<joint name="j2" type="revolute"><parent link="l1"/>'
            f'<child link="l2"/>{body}</joint>'
        )
    )
    expect(text, *fragments, element="joint 'j2'", needle='<joint name="j2"')
    assert pinocchio_rejects(text), case


BAD_LIMITS = [
    ('lower="-inf"', "<limit> lower='-inf' is not finite"),
    ('lower="1e400"', "<limit> lower='1e400' is not finite"),
    ('lower="nan"', "<limit> lower='nan' is not finite"),
    ('lower="0x1p0"', "<limit> lower='0x1p0' is not a number"),
    ('lower=" 1 "', "has spaces around the number"),
    ('lower="one"', "<limit> lower='one' is not a number"),
]


@pytest.mark.parametrize(("attr", "fragment"), BAD_LIMITS)
def test_bad_limit_numbers(attr: str, fragment: str) -> None:
    body = f'<limit {attr} upper="1" effort="1" velocity="1"/>'
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=body)))
    expect(text, fragment, element="joint 'j2'", needle='<joint name="j2"')
    assert pinocchio_rejects(text)


@pytest.mark.parametrize(
    ("inertial", "fragment"),
    [
        ('<mass value="nan"/>' + INERTIA_1, "<mass> value='nan' is not finite"),
        (
            '<mass value="1"/>' + INERTIA_1.replace('ixx="1"', 'ixx="inf"'),
            "<inertia> ixx='inf' is not finite",
        ),
        (
            '<mass value="1"/>' + INERTIA_1.replace('iyz="0"', 'iyz="x"'),
            "<inertia> iyz='x' is not a number",
        ),
        ('<origin xyz="0 0"/><mass value="1"/>' + INERTIA_1, "xyz='0 0' has 2 components"),
        (INERTIA_1, "<inertial> has no <mass>"),
        ('<mass value="1"/>', "<inertial> has no <inertia>"),
        ("<mass/>" + INERTIA_1, "<mass> has no value attribute"),
        ('<mass value="1"/><inertia ixx="1" iyy="1" izz="1"/>', "<inertia> has no ixy"),
    ],
)
def test_bad_inertial(inertial: str, fragment: str) -> None:
    text = doc(*chain3(l2=f'<link name="l2"><inertial>{inertial}</inertial></link>'))
    expect(text, fragment, element="link 'l2'", needle='<link name="l2"')


@pytest.mark.parametrize(
    ("body", "fragment"),
    [
        ("<safety_controller/>", "<safety_controller> has no k_velocity"),
        ('<calibration rising="x"/>', "<calibration> rising='x' is not a number"),
        ("<dynamics/>", "<dynamics> has neither damping nor friction"),
        ('<dynamics damping="x"/>', "<dynamics> damping='x' is not a number"),
    ],
)
def test_safety_controller_and_calibration_numbers(body: str, fragment: str) -> None:
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=LIMIT + body)))
    expect(text, fragment, element="joint 'j2'")
    assert pinocchio_rejects(text)


# ------------------------------------------------------------------------------ geometry


@pytest.mark.parametrize(
    ("visual", "fragment"),
    [
        ("<visual/>", "<visual> has no <geometry>"),
        ("<collision/>", "<collision> has no <geometry>"),
        ("<visual><geometry/></visual>", "<geometry> of <visual> is empty"),
        ('<visual><geometry><cone radius="1"/></geometry></visual>', "unknown geometry <cone>"),
        ("<visual><geometry><mesh/></geometry></visual>", "<mesh> has no filename"),
        ('<visual><geometry><mesh filename=""/></geometry></visual>', "filename is empty"),
        ("<visual><geometry><box/></geometry></visual>", "<box> has no size"),
        ('<visual><geometry><box size="1 1"/></geometry></visual>', "has 2 components"),
        (
            '<visual><geometry><cylinder radius="1"/></geometry></visual>',
            "<cylinder> has no length",
        ),
        (
            '<visual><geometry><sphere radius="r"/></geometry></visual>',
            "<sphere> radius='r' is not a number",
        ),
        (
            '<visual><geometry><mesh filename="a.stl" scale="1 1"/></geometry></visual>',
            "scale='1 1' has 2 components",
        ),
        (
            '<visual><geometry><box size="1 1 1"/></geometry>'
            '<material name="m"><color rgba="1 0 x 1"/></material></visual>',
            "<color> rgba='x' is not a number",
        ),
    ],
)
def test_bad_geometry(visual: str, fragment: str) -> None:
    text = doc(*chain3(l2=f'<link name="l2">{visual}</link>'))
    expect(text, fragment, element="link 'l2'")
    # Pinocchio logs these to stderr and drops the visual; its visual model then lacks it.
    if "<mesh" not in visual and "<material" not in visual:
        model = pin.buildModelFromXML(text)
        geoms = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
        geoms_c = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.COLLISION)
        assert geoms.ngeoms + geoms_c.ngeoms == 0


def test_meshes_are_listed() -> None:
    body = (
        '<link name="l2"><visual><geometry><mesh filename="package://p/v.dae"/></geometry>'
        '</visual><collision><geometry><mesh filename="c.stl" scale="1 1 1"/></geometry>'
        "</collision></link>"
    )
    info = check_urdf(doc(*chain3(l2=body)))
    assert info.links["l2"].meshes == ("package://p/v.dae", "c.stl")
    assert info.links["l2"].visual_meshes == ("package://p/v.dae",)


def test_unnamed_visual_material_is_a_warning() -> None:
    body = (
        '<link name="l2"><visual><geometry><box size="1 1 1"/></geometry>'
        '<material><color rgba="1 0 0 1"/></material></visual></link>'
    )
    text = doc(*chain3(l2=body))
    info = check_urdf(text)
    assert info.warnings == (
        f"link 'l2' (line {line_of(text, '<material>')}): <visual> <material> has no name; "
        "Pinocchio drops this visual",
    )
    model = pin.buildModelFromXML(text)
    assert pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL).ngeoms == 0


def test_top_level_materials() -> None:
    text = doc('<material name="m"/>', '<material name="m"/>', *chain3())
    expect(
        text,
        "duplicate material name",
        element="material 'm'",
        needle='<material name="m"/>',
        nth=2,
    )
    assert pinocchio_rejects(text)
    text = doc("<material/>", *chain3())
    expect(text, "<material> without a name", element="material", needle="<material/>")


def test_namespaced_root_is_a_robot() -> None:
    text = doc(*chain3()).replace('<robot name="r">', '<robot xmlns="urn:x" name="r">')
    assert check_urdf(text).root == "base"
    pin.buildModelFromXML(text)
