"""Strict URDF intake: every malformed input is named precisely; real URDFs pass and agree
with the structure Pinocchio builds."""

from __future__ import annotations

import math
import os
import re
import time
import xml.etree.ElementTree as ET  # independent parser to build mutations
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ftpin
import ftpin.limits as limits
from ftpin.errors import (
    DynamicsUnavailableError,
    UnknownFrameError,
    UnknownJointError,
    UrdfError,
)
from ftpin.io.urdf.check import (
    JOINT_TYPES,
    UrdfInfo,
    check_dynamics,
    check_urdf,
    looks_like_xml,
    read_urdf,
)
from ftpin.limits import MAX_NUMBER_CHARS, MAX_URDF_JOINTS, MAX_URDF_LINKS, LimitError
from ftpin.robots import example_robots_dir

# ------------------------------------------------------------------------------ helpers

LIMIT = '<limit lower="-1" upper="1" effort="10" velocity="2"/>'
INERTIA_1 = '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'


def robots_dir() -> Path:
    return example_robots_dir()


def link(name: str, mass: float | None = None, inertia: str = INERTIA_1) -> str:
    if mass is None:
        return f'<link name="{name}"/>'
    return f'<link name="{name}"><inertial><mass value="{mass}"/>{inertia}</inertial></link>'


def joint(name: str, parent: str, child: str, jtype: str = "revolute", body: str = LIMIT) -> str:
    return (
        f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/>'
        f'<child link="{child}"/><axis xyz="0 0 1"/>{body}</joint>'
    )


def doc(*lines: str) -> str:
    """A URDF with one element per line: ``lines`` go inside ``<robot name="r">``."""
    return "\n".join(['<?xml version="1.0"?>', '<robot name="r">', *lines, "</robot>"])


def line_of(text: str, needle: str, nth: int = 1) -> int:
    """1-based line of the ``nth`` line containing ``needle`` (computed from the text)."""
    hits = [i + 1 for i, line in enumerate(text.splitlines()) if needle in line]
    return hits[nth - 1]


def chain3(**overrides: str) -> list[str]:
    """A valid 3-link serial chain base -> l1 -> l2, one element per line."""
    lines = {
        "base": link("base"),
        "l1": link("l1", 1.0),
        "l2": link("l2", 1.0),
        "j1": joint("j1", "base", "l1"),
        "j2": joint("j2", "l1", "l2"),
    }
    lines.update(overrides)
    return list(lines.values())


def expect(
    text: str, *fragments: str, element: str | None = None, needle: str | None = None, nth: int = 1
) -> UrdfError:
    """check_urdf(text) raises a UrdfError whose message holds every fragment; when
    ``needle`` is given, the error's line is the line holding it."""
    with pytest.raises(UrdfError) as info:
        check_urdf(text)
    err = info.value
    message = str(err)
    for fragment in fragments:
        assert fragment in message, (fragment, message)
    if element is not None:
        assert err.element == element, (err.element, message)
        assert element in message
    if needle is not None:
        expected = line_of(text, needle, nth)
        assert err.line == expected, (err.line, expected, message)
        assert f"<string>:{expected}:" in message
    return err


def pinocchio_rejects(text: str) -> bool:
    try:
        pin.buildModelFromXML(text)
    except (ValueError, RuntimeError):
        return True
    return False


# ------------------------------------------------------------------------------ files


def test_missing_file_names_the_path(tmp_path: Path) -> None:
    missing = tmp_path / "nope" / "arm.urdf"
    with pytest.raises(UrdfError, match="not found") as info:
        read_urdf(missing)
    assert str(missing) in str(info.value)
    assert info.value.source == str(missing)


def test_missing_file_given_as_str(tmp_path: Path) -> None:
    missing = str(tmp_path / "arm.urdf")
    with pytest.raises(UrdfError, match="not found") as info:
        read_urdf(missing)
    assert missing in str(info.value)


def test_directory_is_refused(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match="is a directory") as info:
        read_urdf(tmp_path)
    assert str(tmp_path) in str(info.value)


def test_unreadable_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(doc(*chain3()))

    def deny(self: Path, *args: object, **kwargs: object) -> bytes:
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "open", deny)  # root ignores chmod, so simulate it
    with pytest.raises(UrdfError, match="cannot read URDF file") as info:
        read_urdf(path)
    assert str(path) in str(info.value)
    assert "Permission denied" in str(info.value)


def test_not_utf8_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    text = doc(*chain3(l2='<link name="l\u00e9"/>'))
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(UrdfError, match="not UTF-8") as info:
        read_urdf(path)
    assert info.value.line == line_of(text, "l\u00e9")
    assert "0xe9" in str(info.value)


def test_utf8_bom_and_path_roundtrip(tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    text = doc(*chain3())
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    xml, info = read_urdf(path)
    assert xml == text
    assert info.source == str(path)
    assert list(info.joints) == ["j1", "j2"]
    xml2, info2 = read_urdf(str(path))
    assert xml2 == text and info2.root == "base"


def test_declared_encoding_is_ignored_after_decoding() -> None:
    text = doc(*chain3(l2='<link name="l\u00e9"/>', j2=joint("j2", "l1", "l\u00e9")))
    text = text.replace('<?xml version="1.0"?>', '<?xml version="1.0" encoding="UTF-16"?>')
    assert "l\u00e9" in check_urdf(text).links
    expect("<robot name='r'>\n<link name='\udc80'/></robot>", "not valid Unicode")


def test_empty_file(tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text("  \n")
    with pytest.raises(UrdfError, match="empty document"):
        read_urdf(path)


def test_xml_string_versus_path() -> None:
    text = doc(*chain3())
    assert looks_like_xml(text) and looks_like_xml("  \n<robot/>")
    assert looks_like_xml('junk before <robot name="x">')
    assert not looks_like_xml("arms/my_arm.urdf")
    xml, info = read_urdf(text)
    assert xml == text and info.source == "<string>"
    xml, info = read_urdf(text.encode())
    assert xml == text and info.source == "<bytes>" and info.root == "base"
    with pytest.raises(UrdfError, match="not UTF-8"):
        read_urdf(text.replace("l2", "l\u00e9").encode("latin-1"))


def test_wrong_argument_type() -> None:
    with pytest.raises(UrdfError, match="expected a URDF path or XML string, got int"):
        read_urdf(42)  # type: ignore[arg-type]
    with pytest.raises(UrdfError, match="expected URDF text"):
        check_urdf(42)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------ XML safety


def test_not_well_formed_names_the_line() -> None:
    text = doc(*chain3(l2='<link name="l2">'))
    err = expect(text, "not well-formed XML")
    assert err.line is not None and err.line >= line_of(text, '<link name="l2">')


def test_not_xml_at_all() -> None:
    expect("<robot name='r'> this is < not xml", "not well-formed XML")


def test_billion_laughs_fails_fast() -> None:
    entities = ['<!ENTITY lol0 "lol">'] + [
        f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 10)
    ]
    bomb = (
        '<?xml version="1.0"?>\n<!DOCTYPE robot [\n' + "\n".join(entities) + "\n]>\n"
        '<robot name="r"><link name="&lol9;"/></robot>'
    )
    start = time.perf_counter()
    with pytest.raises(UrdfError) as info:
        check_urdf(bomb)
    assert time.perf_counter() - start < 1.0
    assert "lol" * 100 not in str(info.value)
    assert "DOCTYPE" in str(info.value) and info.value.line == 2


def test_long_bogus_number_fails_fast() -> None:
    # a number pattern with two ways to split a digit run backtracks quadratically
    bogus = "1" * 200_000 + "x"
    text = doc(
        *chain3(
            l2=f'<link name="l2"><inertial><mass value="{bogus}"/>{INERTIA_1}</inertial></link>'
        )
    )
    start = time.perf_counter()
    expect(text, "is not a number", element="link 'l2'", needle='<link name="l2"')
    assert time.perf_counter() - start < 2.0


def test_small_entity_is_refused_not_expanded() -> None:
    text = (
        '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY nm "base">]>\n'
        '<robot name="r"><link name="x">&nm;</link></robot>'
    )
    expect(text, "DOCTYPE", "not allowed")


def test_external_entity_is_not_read(tmp_path: Path) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("TOPSECRET")
    for body in ('<link name="&x;"/>', '<link name="a">&x;</link>'):
        text = (
            f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY x SYSTEM "file://{secret}">]>\n'
            f'<robot name="r">{body}</robot>'
        )
        with pytest.raises(UrdfError) as info:
            check_urdf(text)
        assert "TOPSECRET" not in str(info.value)


def test_external_dtd_is_not_fetched() -> None:
    text = (
        '<?xml version="1.0"?>\n<!DOCTYPE robot SYSTEM "http://127.0.0.1:9/robot.dtd">\n'
        '<robot name="r"><link name="a"/></robot>'
    )
    start = time.perf_counter()
    expect(text, "DOCTYPE")
    assert time.perf_counter() - start < 1.0


# ------------------------------------------------------------------------------ document


def test_root_must_be_robot() -> None:
    text = '<?xml version="1.0"?>\n<model name="r"><link name="a"/></model>'
    expect(text, "root element is <model>", "<robot", element="<model>", needle="<model")


def test_robot_needs_a_name() -> None:
    text = '<?xml version="1.0"?>\n\n<robot>\n<link name="a"/>\n</robot>'
    expect(text, 'needs <robot name="...">', element="robot", needle="<robot>")
    assert pinocchio_rejects(text)


def test_unsupported_version() -> None:
    text = '<robot name="r" version="2.0">\n<link name="a"/>\n</robot>'
    expect(text, "version='2.0'", "1.0, 1.1, 1.2", element="robot", needle="<robot")
    assert pinocchio_rejects(text)
    check_urdf(text.replace("2.0", "1.0"))


def test_no_links() -> None:
    text = doc("<material name='m'/>")
    expect(text, "no <link> elements", "at least one link", element="robot", needle="<robot")
    assert pinocchio_rejects(text)


def test_duplicate_link() -> None:
    text = doc(*chain3(l2=link("l1")))
    err = expect(text, "duplicate link name", element="link 'l1'", needle='<link name="l1"', nth=2)
    first = line_of(text, '<link name="l1"')
    assert f"first defined on line {first}" in str(err)
    assert pinocchio_rejects(text)


def test_duplicate_joint() -> None:
    text = doc(*chain3(j2=joint("j1", "l1", "l2")))
    expect(
        text,
        "duplicate joint name",
        "first defined on line",
        element="joint 'j1'",
        needle='<joint name="j1"',
        nth=2,
    )
    assert pinocchio_rejects(text)


def test_link_and_joint_need_names() -> None:
    text = doc(*chain3(l2="<link/>"))
    expect(text, "<link> without a name", element="link #3", needle="<link/>")
    text = doc(*chain3(j2='<joint type="fixed"><parent link="l1"/><child link="l2"/></joint>'))
    expect(text, "<joint> without a name", element="joint #2", needle='<joint type="fixed"')
    assert pinocchio_rejects(text)


# ------------------------------------------------------------------------------ tree


def test_two_root_links_named() -> None:
    text = doc(*chain3(), link("orphan"))
    expect(text, "2 root links (base, orphan)", "exactly one", element="robot", needle="<robot")
    assert pinocchio_rejects(text)


def test_no_root_link_is_a_cycle() -> None:
    text = doc(link("a"), link("b"), joint("ab", "a", "b"), joint("ba", "b", "a"))
    expect(text, "no root link", "cycle", "ab", "ba")


def test_cycle_detached_from_root() -> None:
    text = doc(*chain3(), link("c"), link("d"), joint("cd", "c", "d"), joint("dc", "d", "c"))
    err = expect(text, "form a cycle", "'base'", "a URDF must be a tree")
    assert err.element in ("joint 'cd'", "joint 'dc'")
    name = err.element.split("'")[1]
    assert err.line == line_of(text, f'<joint name="{name}"')
    # Pinocchio builds this silently and drops the cycle: we refuse it.
    assert not pinocchio_rejects(text)


def test_joint_connecting_a_link_to_itself() -> None:
    text = doc(*chain3(), joint("j3", "l2", "l2"))
    expect(text, "same link 'l2'", element="joint 'j3'", needle='<joint name="j3"')


def test_missing_parent_link() -> None:
    text = doc(*chain3(j2=joint("j2", "l9", "l2")))
    expect(
        text,
        "parent link 'l9' does not exist",
        "links: base, l1, l2",
        element="joint 'j2'",
        needle='<joint name="j2"',
    )


def test_missing_child_link() -> None:
    text = doc(*chain3(j2=joint("j2", "l1", "tool")))
    expect(
        text, "child link 'tool' does not exist", element="joint 'j2'", needle='<joint name="j2"'
    )
    assert pinocchio_rejects(text)


def test_missing_parent_element() -> None:
    text = doc(*chain3(j2='<joint name="j2" type="fixed"><child link="l2"/></joint>'))
    expect(text, '<parent link="..."/>', element="joint 'j2'", needle='<joint name="j2"')
    assert pinocchio_rejects(text)


def test_link_child_of_two_joints() -> None:
    text = doc(*chain3(), link("l3"), joint("j3", "base", "l2"))
    err = expect(
        text,
        "link 'l2' is already the child of joint 'j2'",
        "only one joint",
        element="joint 'j3'",
        needle='<joint name="j3"',
    )
    j2_line = line_of(text, '<joint name="j2"')
    assert f"(line {j2_line})" in str(err)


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
    assert not pinocchio_rejects(text)  # Pinocchio accepts it silently (SPEC §7)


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
    assert not pinocchio_rejects(text)  # Pinocchio accepts it silently (SPEC §7)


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


def test_mimic_of_missing_joint() -> None:
    body = LIMIT + '<mimic joint="j9"/>'
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=body)))
    expect(
        text,
        "<mimic> names joint 'j9', which does not exist",
        "joints: j1, j2",
        element="joint 'j2'",
        needle='<joint name="j2"',
    )


def test_mimic_of_itself_and_without_joint() -> None:
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=LIMIT + '<mimic joint="j2"/>')))
    expect(text, "names the joint itself", element="joint 'j2'", needle='<joint name="j2"')
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=LIMIT + "<mimic/>")))
    expect(text, "<mimic> has no joint attribute", element="joint 'j2'")
    assert pinocchio_rejects(text)


def _mimic(name: str, parent: str, child: str, of: str) -> str:
    return joint(name, parent, child, body=LIMIT + f'<mimic joint="{of}" multiplier="1"/>')


def test_two_joints_mimicking_each_other_are_refused() -> None:
    text = doc(*chain3(j1=_mimic("j1", "base", "l1", "j2"), j2=_mimic("j2", "l1", "l2", "j1")))
    err = expect(
        text,
        "the <mimic> elements form a cycle (j1 -> j2 -> j1)",
        element="joint 'j1'",
        needle='<joint name="j1"',
    )
    assert "must follow a joint that is not itself mimicking it" in err.reason
    assert not pinocchio_rejects(text)  # Pinocchio would take it silently


def test_longer_mimic_cycle_names_every_joint_first_in_document_order() -> None:
    lines = [
        link("base"),
        *(link(f"l{i}", 1.0) for i in range(1, 5)),
        joint("j1", "base", "l1"),
        _mimic("j2", "l1", "l2", "j4"),
        _mimic("j3", "l2", "l3", "j2"),
        _mimic("j4", "l3", "l4", "j3"),
    ]
    expect(
        doc(*lines),
        "form a cycle (j2 -> j4 -> j3 -> j2)",
        element="joint 'j2'",
        needle='<joint name="j2"',
    )


def test_mimic_chain_without_cycle_is_accepted() -> None:
    lines = [
        link("base"),
        *(link(f"l{i}", 1.0) for i in range(1, 4)),
        joint("j1", "base", "l1"),
        _mimic("j2", "l1", "l2", "j1"),
        _mimic("j3", "l2", "l3", "j2"),  # mimics a mimic: a chain, not a cycle
    ]
    info = check_urdf(doc(*lines))
    assert info.actuated_joints("l3") == ("j1",)


def test_mimic_is_recorded_and_not_actuated() -> None:
    body = LIMIT + '<mimic joint="j1" multiplier="-1" offset="0"/>'
    info = check_urdf(doc(*chain3(j2=joint("j2", "l1", "l2", body=body))))
    assert info.joints["j2"].mimic == "j1"
    assert info.actuated_joints("l2") == ("j1",)
    assert info.chain("l2") == ("j1", "j2")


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


def test_safety_controller_and_calibration_numbers() -> None:
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=LIMIT + "<safety_controller/>")))
    expect(text, "<safety_controller> has no k_velocity", element="joint 'j2'")
    assert pinocchio_rejects(text)
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=LIMIT + '<calibration rising="x"/>')))
    expect(text, "<calibration> rising='x' is not a number", element="joint 'j2'")
    assert pinocchio_rejects(text)
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=LIMIT + "<dynamics/>")))
    expect(text, "<dynamics> has neither damping nor friction", element="joint 'j2'")
    assert pinocchio_rejects(text)
    text = doc(*chain3(j2=joint("j2", "l1", "l2", body=LIMIT + '<dynamics damping="x"/>')))
    expect(text, "<dynamics> damping='x' is not a number", element="joint 'j2'")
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


# ------------------------------------------------------------------------------ dynamics


def rotated_inertia(moments: tuple[float, float, float]) -> str:
    """An inertia tensor R diag(moments) R^T for a fixed rotation R (closed form)."""
    rot = pin.rpy.rpyToMatrix(0.3, -0.7, 1.1)
    inertia = rot @ np.diag(moments) @ rot.T
    keys = {
        "ixx": (0, 0),
        "ixy": (0, 1),
        "ixz": (0, 2),
        "iyy": (1, 1),
        "iyz": (1, 2),
        "izz": (2, 2),
    }
    return (
        "<inertia "
        + " ".join(f'{k}="{float(inertia[i, j])!r}"' for k, (i, j) in keys.items())
        + "/>"
    )


@pytest.mark.parametrize(
    ("mass", "inertia", "fragment"),
    [
        (-2.0, INERTIA_1, "mass -2 is negative"),
        (0.0, INERTIA_1, "mass 0 with a non-zero inertia"),
        (1.0, rotated_inertia((-0.1, 1.0, 1.0)), "negative principal moment"),
        (1.0, rotated_inertia((1.0, 1.0, 3.0)), "triangle inequality"),
        (1e308, INERTIA_1, "mass 1e+308 kg is over the limit of 1e+06 kg"),
        (2e6, INERTIA_1, "(ftpin.limits.MAX_LINK_MASS;"),
        (1.0, rotated_inertia((1e307, 1e307, 1e307)), "(ftpin.limits.MAX_LINK_INERTIA;"),
        (1.0, rotated_inertia((2e6, 2e6, 3e6)), "kg m^2 is over the limit of 1e+06 kg m^2"),
    ],
)
def test_non_physical_inertials_are_dynamics_problems(
    mass: float, inertia: str, fragment: str
) -> None:
    text = doc(*chain3(l2=link("l2", mass, inertia)))
    info = check_urdf(text)  # kinematics still works: no error here
    line = line_of(text, '<link name="l2"')
    assert len(info.dynamics_problems) == 1
    problem = info.dynamics_problems[0]
    assert problem.startswith(f"link 'l2' (line {line}): ") and fragment in problem
    with pytest.raises(DynamicsUnavailableError, match="link 'l2'") as err:
        check_dynamics(info)
    assert fragment in str(err.value)
    with pytest.raises(DynamicsUnavailableError):
        check_dynamics(info, ["l1", "l2"])
    check_dynamics(info, ["base", "l1"])  # the bad link is not asked for


@pytest.mark.parametrize(
    "moments",
    [(1.0, 2.0, 2.5), (0.0, 1.0, 1.0), (0.0, 0.0, 0.0), (1.0, 1.0, 2.0)],
    ids=["generic", "thin rod", "point mass", "flat plate (equality)"],
)
def test_physical_inertials_pass(moments: tuple[float, float, float]) -> None:
    info = check_urdf(doc(*chain3(l2=link("l2", 1.5, rotated_inertia(moments)))))
    assert info.dynamics_problems == ()
    check_dynamics(info, joints=["j1", "j2"])
    # The tensor read back has the moments we built it from (eigenvalues, closed form).
    read = np.linalg.eigvalsh(np.array(info.links["l2"].inertia))
    np.testing.assert_allclose(read, sorted(moments), atol=1e-12)


def test_huge_mass_analyze_raises_ftpin_error_not_linalg_error() -> None:
    """A finite mass of 1e308 made the inertia matrix's SVD fail (LinAlgError); now the arm's
    dynamics are unavailable by name, and the kinematic indices still come out."""
    text = doc(*chain3(l2=link("l2", 1e308, INERTIA_1)))
    arm = ftpin.Arm.from_urdf(text, tip="l2")
    with pytest.warns(ftpin.FtpinWarning):
        report = ftpin.analyze(arm, task="vx,vy")
    assert np.isfinite(report.min_singular_value) and report.dynamics_unavailable
    with pytest.raises(DynamicsUnavailableError, match="MAX_LINK_MASS"):
        ftpin.analyze(arm, task="vx,vy", dynamics=True)


def test_massless_links_are_not_problems() -> None:
    zero = '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>'
    info = check_urdf(
        doc(*chain3(), link("tool", 0.0, zero), joint("jt", "l2", "tool", "fixed", ""))
    )
    assert info.dynamics_problems == ()
    assert info.links["tool"].mass == 0.0 and info.links["base"].mass is None
    check_dynamics(info)


def test_joint_that_moves_no_mass() -> None:
    info = check_urdf(
        doc(
            link("base"),
            link("a"),
            link("b", 1.0),
            joint("j1", "base", "a"),
            joint("j2", "base", "b"),
        )
    )
    check_dynamics(info, joints=["j2"])
    with pytest.raises(DynamicsUnavailableError, match=r"joint 'j1' .*moves no mass"):
        check_dynamics(info, joints=["j1", "j2"])
    with pytest.raises(UnknownJointError, match="j9"):
        check_dynamics(info, joints=["j9"])
    with pytest.raises(UnknownFrameError, match="l9"):
        check_dynamics(info, ["l9"])


# ------------------------------------------------------------------------------ structure


def tree_info() -> UrdfInfo:
    #        base -j1-> a -j2-> b -j3(fixed)-> tool
    #                    \-j4-> f1 ; a -j5(mimic j4)-> f2
    return check_urdf(
        doc(
            link("base"),
            link("a", 1.0),
            link("b", 1.0),
            link("tool"),
            link("f1", 1.0),
            link("f2", 1.0),
            joint("j1", "base", "a"),
            joint("j2", "a", "b", "continuous", ""),
            joint("j3", "b", "tool", "fixed", ""),
            joint("j4", "a", "f1", "prismatic"),
            joint("j5", "a", "f2", "prismatic", LIMIT + '<mimic joint="j4"/>'),
        )
    )


def test_tree_navigation() -> None:
    info = tree_info()
    assert info.root == "base"
    assert list(info.joints) == ["j1", "j2", "j3", "j4", "j5"]
    assert info.chain("tool") == ("j1", "j2", "j3")
    assert info.chain("base") == ()
    assert info.actuated_joints("tool") == ("j1", "j2")
    assert info.actuated_joints("f2") == ("j1",)
    assert info.children("a") == ("b", "f1", "f2")
    assert info.child_joints("a") == ("j2", "j4", "j5")
    assert info.parent_joint("tool") == "j3" and info.parent_joint("base") is None
    assert info.leaves() == ("tool", "f1", "f2")
    assert set(info.subtree_links("a")) == {"a", "b", "tool", "f1", "f2"}
    # tool and f1 both have 2 actuated joints; tool's chain is longer (3 joints).
    assert info.longest_chain_tip() == "tool"
    assert info.joints["j2"].type == "continuous"
    with pytest.raises(UnknownFrameError, match="unknown frame 'nope'"):
        info.chain("nope")


def test_single_link_robot() -> None:
    info = check_urdf(doc(link("only")))
    assert info.root == "only" and info.longest_chain_tip() == "only" and info.joints == {}


def test_values_are_read_as_written() -> None:
    body = (
        '<origin xyz="0.1 -0.2 3e-1" rpy="0 1.5 -.5"/><axis xyz="0 2 0"/>'
        '<limit lower="-0.25" upper="+1." effort="7" velocity="3.5"/>'
    )
    info = check_urdf(
        doc(*chain3(j2=joint("j2", "l1", "l2", body=body).replace('<axis xyz="0 0 1"/>', "")))
    )
    j2 = info.joints["j2"]
    assert j2.origin_xyz == (0.1, -0.2, 0.3) and j2.origin_rpy == (0.0, 1.5, -0.5)
    assert j2.axis == (0.0, 2.0, 0.0)
    assert (j2.lower, j2.upper, j2.effort, j2.velocity) == (-0.25, 1.0, 7.0, 3.5)
    assert (j2.parent, j2.child, j2.line) == ("l1", "l2", 7)


# ------------------------------------------------------------------------------ real URDFs

REAL_ARMS = [
    "panda_description/urdf/panda.urdf",
    "ur_description/urdf/ur5_robot.urdf",
    "ur_description/urdf/ur3_robot.urdf",
    "ur_description/urdf/ur10_robot.urdf",
    "z1_description/urdf/z1.urdf",
    "xarm_description/urdf/xarm7.urdf",
    "so_arm_description/urdf/so100.urdf",
    "so_arm_description/urdf/so101.urdf",
    "kinova_description/robots/kinova.urdf",
    "baxter_description/urdf/baxter.urdf",
]


@pytest.mark.parametrize("rel", REAL_ARMS)
def test_real_urdfs_agree_with_pinocchio(rel: str) -> None:
    path = robots_dir() / rel
    xml, info = read_urdf(path)
    model = pin.buildModelFromXML(xml)
    moving = [j for j in info.joints.values() if j.type != "fixed"]
    assert model.njoints - 1 == len(moving)
    assert set(model.names[1:]) == {j.name for j in moving}
    for j in moving:
        jid = model.getJointId(j.name)
        parent_joint = model.names[model.parents[jid]]
        # Our parent joint (skipping fixed ones) is Pinocchio's parent joint.
        link_name = j.parent
        up = info.parent_joint(link_name)
        while up is not None and info.joints[up].type == "fixed":
            up = info.parent_joint(info.joints[up].parent)
        assert (up or "universe") == parent_joint
        if j.type in ("revolute", "prismatic"):
            idx = model.joints[jid].idx_q
            assert model.lowerPositionLimit[idx] == j.lower
            assert model.upperPositionLimit[idx] == j.upper
    # Pinocchio lumps fixed-joint links into bodies: the total mass is conserved.
    total = sum(link.mass or 0.0 for link in info.links.values())
    assert math.isclose(total, sum(inertia.mass for inertia in model.inertias), rel_tol=1e-12)
    # The chain to every link is Pinocchio's support of that link's frame.
    for name in info.links:
        assert model.existFrame(name, pin.FrameType.BODY)
        frame = model.frames[model.getFrameId(name, pin.FrameType.BODY)]
        support = [model.names[i] for i in model.supports[frame.parentJoint][1:]]
        assert [n for n in info.chain(name) if info.joints[n].type != "fixed"] == support
    assert info.dynamics_problems == ()


def test_panda_structure_and_speed() -> None:
    path = robots_dir() / "panda_description/urdf/panda.urdf"
    read_urdf(path)
    start = time.perf_counter()
    xml, info = read_urdf(path)
    elapsed = time.perf_counter() - start
    assert elapsed < 0.05, elapsed  # milliseconds, not seconds
    assert len(info.joints) == 12 and pin.buildModelFromXML(xml).njoints - 1 == 9
    assert info.actuated_joints("panda_hand_tcp") == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert info.joints["panda_finger_joint2"].mimic == "panda_finger_joint1"
    assert info.root == "panda_link0"
    assert all(
        m.startswith("package://example-robot-data/")
        for link in info.links.values()
        for m in link.meshes
    )


def test_broken_example_urdf_rejected_like_pinocchio() -> None:
    path = robots_dir() / "ur_description/urdf/ur3.urdf"  # has no <robot name>
    with pytest.raises(UrdfError, match=re.escape('needs <robot name="...">')) as err:
        read_urdf(path)
    assert err.value.source == str(path) and err.value.line == line_of(path.read_text(), "<robot")
    with pytest.raises(ValueError):
        pin.buildModelFromUrdf(str(path))


def test_every_valid_example_urdf_builds_in_pinocchio() -> None:
    """If ftpin accepts a URDF, Pinocchio builds it with the same moving joints."""
    accepted = 0
    for path in sorted(robots_dir().glob("*/urdf/*.urdf")):
        try:
            xml, info = read_urdf(path)
        except UrdfError:
            continue
        model = pin.buildModelFromXML(xml)
        assert set(model.names[1:]) == {n for n, j in info.joints.items() if j.type != "fixed"}
        accepted += 1
    assert accepted >= 40


def _mutations(root: ET.Element) -> list[tuple[str, str]]:
    """(description, URDF text) for single-point damage to ``root``: each attribute deleted
    or set to junk, each element removed."""
    out: list[tuple[str, str]] = []
    count = len(list(root.iter()))
    for index in range(count):
        probe = list(root.iter())[index]
        edits: list[tuple[str, str | None, str | None]] = [("remove", None, None)] if index else []
        for attr in probe.attrib:
            edits.append(("del", attr, None))
            edits.extend(("set", attr, bad) for bad in ("x", "nan", "1 2", ""))
        for kind, attr, value in edits:
            copy = ET.fromstring(ET.tostring(root))
            elements = list(copy.iter())
            target = elements[index]
            if kind == "remove":
                parent = next(p for p in elements if target in list(p))
                parent.remove(target)
            elif kind == "del":
                del target.attrib[str(attr)]
            else:
                target.set(str(attr), str(value))
            out.append(
                (
                    f"{kind} <{target.tag}> #{index} {attr or ''}={value!r}",
                    ET.tostring(copy, encoding="unicode"),
                )
            )
    return out


def test_whatever_pinocchio_rejects_we_reject_too() -> None:
    """Damage the UR5 URDF in every single place: whenever Pinocchio (urdfdom) refuses the
    result, check_urdf must refuse it too (it may refuse more: Pinocchio accepts many broken
    inertials and visuals silently). Pinocchio is the independent judge here."""
    path = robots_dir() / "ur_description/urdf/ur5_robot.urdf"
    cases = _mutations(ET.parse(path).getroot())
    assert len(cases) > 1000
    missed = []
    refused_by_pinocchio = 0
    for description, text in cases:
        if not pinocchio_rejects(text):
            continue
        refused_by_pinocchio += 1
        try:
            check_urdf(text)
        except UrdfError:
            continue
        missed.append(description)
    assert refused_by_pinocchio > 300
    assert missed == []


# ------------------------------------------------------------------------------ size limits


def _chain(n: int, jtype: str = "revolute") -> str:
    lines = [link("l0")]
    for i in range(1, n + 1):
        lines += [link(f"l{i}", 1.0), joint(f"j{i}", f"l{i - 1}", f"l{i}", jtype)]
    return doc(*lines)


def _star(n: int) -> str:
    lines = [link("l0")]
    for i in range(1, n):
        lines += [link(f"l{i}"), joint(f"f{i}", "l0", f"l{i}", "fixed", body="")]
    return doc(*lines)


@pytest.mark.parametrize("n", [MAX_URDF_JOINTS + 1, 5_000])
def test_too_many_joints_refused_before_pinocchio(n: int, monkeypatch: pytest.MonkeyPatch) -> None:
    text = _chain(n)

    def no_pinocchio(*args: object) -> None:
        raise AssertionError("Pinocchio saw a URDF over the joint limit")

    monkeypatch.setattr(pin, "buildModelFromXML", no_pinocchio)
    start = time.perf_counter()
    with pytest.raises(LimitError) as info:
        ftpin.Arm.from_urdf(text)
    assert time.perf_counter() - start < 5.0
    message = str(info.value)
    assert f"the number of moving joints in URDF <string> is {n}" in message
    assert f"over the limit of {MAX_URDF_JOINTS} (ftpin.limits.MAX_URDF_JOINTS)" in message
    assert "raise ftpin.limits.MAX_URDF_JOINTS" in message
    assert info.value.value == n and info.value.bound == MAX_URDF_JOINTS


def test_joint_limit_counts_moving_joints_only() -> None:
    info = check_urdf(_chain(MAX_URDF_JOINTS))  # exactly at the limit
    assert len(info.joints) == MAX_URDF_JOINTS
    # fixed joints do not count against the joint limit (only the link limit)
    assert len(check_urdf(_chain(MAX_URDF_JOINTS + 5, "fixed")).joints) == MAX_URDF_JOINTS + 5


@pytest.mark.parametrize("n", [MAX_URDF_LINKS + 1, 100_000])
def test_too_many_links_refused_quickly(n: int) -> None:
    text = _star(n)
    start = time.perf_counter()
    with pytest.raises(LimitError) as info:
        check_urdf(text, source="star.urdf")
    assert time.perf_counter() - start < 15.0  # 1.7 s unloaded; Pinocchio takes over a minute
    message = str(info.value)
    assert f"the number of links in URDF star.urdf is {n}" in message
    assert "ftpin.limits.MAX_URDF_LINKS" in message


def test_raised_limit_is_honoured(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(limits, "MAX_URDF_JOINTS", 2)
    with pytest.raises(LimitError, match="is 3, over the limit of 2"):
        check_urdf(_chain(3))
    monkeypatch.setattr(limits, "MAX_URDF_JOINTS", 3)
    assert len(check_urdf(_chain(3)).joints) == 3


def test_urdf_file_size_limit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(doc(*chain3()))
    size = path.stat().st_size
    monkeypatch.setattr(limits, "MAX_URDF_BYTES", size - 1)
    with pytest.raises(LimitError) as info:
        read_urdf(path)
    assert f"URDF file {path} is {size} bytes" in str(info.value)
    assert "MAX_URDF_BYTES" in str(info.value)
    with pytest.raises(LimitError, match="URDF <string> is"):
        check_urdf(doc(*chain3()))


def test_fifo_and_device_urdf_paths_are_refused(tmp_path: Path) -> None:
    fifo = tmp_path / "arm.urdf"
    os.mkfifo(fifo)
    with pytest.raises(UrdfError, match="it is a FIFO") as info:
        read_urdf(fifo)  # would block forever if it were opened
    assert info.value.source == str(fifo)
    with pytest.raises(UrdfError, match="/dev/zero is not a file: it is a character device"):
        ftpin.Arm.from_urdf("/dev/zero")


@pytest.mark.parametrize(
    "text,fragment",
    [
        ('<robot name="r"><link name="' + "a" * 11_000_000 + '"/></robot>', "limit exceeded"),
        ('<robot name="r"><link name="a"/>' + "t" * 11_000_000 + "</robot>", "too long"),
        ('<robot name="r">\n<link name="a" x="1" x="2"/>\n</robot>', "redefined"),
    ],
)
def test_libxml2_errors_are_one_short_line(text: str, fragment: str) -> None:
    err = expect(text, "not well-formed XML", fragment)
    assert "\n" not in str(err) and len(str(err)) < 400


@pytest.mark.parametrize("value", ["1" * 4_300, "0." + "5" * 200, "1" * 101])
def test_overlong_numbers_are_refused_by_name(value: str) -> None:
    text = doc(
        *chain3(
            l2=f'<link name="l2"><inertial><mass value="{value}"/>{INERTIA_1}</inertial></link>'
        )
    )
    err = expect(
        text, f"not a number of at most {MAX_NUMBER_CHARS} characters", element="link 'l2'"
    )
    assert f"it has {len(value)}" in str(err) and len(str(err)) < 400
