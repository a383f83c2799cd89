"""Strict URDF intake (ftpin.io.urdf.check): files, XML safety, the document, size limits;
real URDFs pass and agree with the structure Pinocchio builds."""

from __future__ import annotations

import math
import os
import re
import time
import xml.etree.ElementTree as ET  # independent parser to build mutations
from pathlib import Path

import pinocchio as pin
import pytest
from helpers_urdf import (
    INERTIA_1,
    chain3,
    doc,
    expect,
    joint,
    line_of,
    link,
    pinocchio_rejects,
    robots_dir,
)

import ftpin
import ftpin.limits as limits
from ftpin.errors import UrdfError
from ftpin.io.urdf.check import check_urdf, read_urdf
from ftpin.io.xml import looks_like_xml
from ftpin.limits import MAX_NUMBER_CHARS, MAX_URDF_JOINTS, MAX_URDF_LINKS, LimitError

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
    start = time.process_time()
    with pytest.raises(LimitError) as info:
        ftpin.Arm.from_urdf(text)
    assert time.process_time() - start < 5.0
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
    start = time.process_time()
    with pytest.raises(LimitError) as info:
        check_urdf(text, source="star.urdf")
    assert time.process_time() - start < 15.0  # 1.7 s of CPU; Pinocchio takes over a minute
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


@pytest.mark.parametrize(
    "text,fragment",
    [
        ("a" * 100_000, "... (100000 characters): cannot read URDF file"),
        ("robot\n" * 1_000, "robot\\nrobot"),
        ("x\x00y", "cannot read URDF file x\\x00y: embedded null byte"),
    ],
)
def test_text_taken_for_a_path_gives_a_short_line(text: str, fragment: str) -> None:
    with pytest.raises(UrdfError) as info:
        ftpin.Arm.from_urdf(text)
    message = str(info.value)
    assert fragment in message and "\n" not in message and len(message) < 600
