"""Safe XML reading shared by the URDF and SRDF readers: no DTD or entity reaches libxml2,
libxml2's errors are one line, names and numbers are read as urdfdom reads them."""

from __future__ import annotations

import pytest

from ftpin.errors import UrdfError
from ftpin.io.xml import (
    XmlContext,
    decode_utf8,
    first_child,
    looks_like_xml,
    parse_number,
    parse_xml_safely,
    tag_name,
    xml_children,
)
from ftpin.limits import MAX_NAME_CHARS, MAX_NUMBER_CHARS

BOMB = (
    '<?xml version="1.0"?>\n<!DOCTYPE lolz [<!ENTITY lol "lol">'
    '<!ENTITY lol2 "&lol;&lol;&lol;&lol;">]>\n<robot name="&lol2;"/>'
)
XXE = '<?xml version="1.0"?>\n\n<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot>&x;</robot>'


@pytest.mark.parametrize(
    "text,what,line", [(BOMB, "URDF", 2), (XXE, "SRDF", 3), ("<!ENTITY a 'b'><robot/>", "URDF", 1)]
)
def test_dtd_and_entities_refused_before_parsing(text, what, line):
    with pytest.raises(UrdfError) as e:
        parse_xml_safely(text, "doc.xml", what)
    assert "declaration found; DTDs and entity declarations are not allowed" in str(e.value)
    assert f"in a {what}" in str(e.value) and e.value.line == line and e.value.source == "doc.xml"


@pytest.mark.parametrize(
    "text,fragment",
    [
        ("", "empty document; a URDF is an XML document"),
        ("   \n ", "empty document"),
        ("<robot><link></robot>", "not well-formed XML"),
        ("<robot a='1' a='2'/>", "Attribute a redefined"),
        ('<robot name="' + "x" * 11_000_000 + '"/>', "limit exceeded"),
    ],
)
def test_malformed_documents_one_line(text, fragment):
    with pytest.raises(UrdfError) as e:
        parse_xml_safely(text, "bad.urdf")
    message = str(e.value)
    assert fragment in message and message.startswith("bad.urdf")
    assert "\n" not in message and len(message) < 400


def test_non_text_and_surrogates():
    with pytest.raises(UrdfError, match="expected URDF text"):
        parse_xml_safely(b"<robot/>", "b")  # type: ignore[arg-type]
    with pytest.raises(UrdfError, match="not valid Unicode at offset 7") as e:
        parse_xml_safely("<robot>\ud800</robot>", "s")
    assert e.value.line == 1


def test_decode_utf8():
    assert decode_utf8("\ufeff<robot/>".encode(), "s") == "<robot/>"  # BOM dropped
    with pytest.raises(UrdfError, match=r"invalid byte 0xe9 at offset 8") as e:
        decode_utf8("<robot>\n\xe9</robot>".encode("latin-1"), "lat.urdf")
    assert e.value.line == 2 and e.value.source == "lat.urdf"


def test_tags_children_and_looks_like_xml():
    root = parse_xml_safely(
        '<robot xmlns:x="urn:x"><link name="a"/><x:link name="b"/><joint/><link name="c"/></robot>'
    )
    assert tag_name(root) == "robot"
    assert [c.get("name") for c in xml_children(root, "link")] == ["a", "c"]
    assert [tag_name(c) for c in xml_children(root, "x:link")] == ["x:link"]
    assert first_child(root, "link").get("name") == "a"
    assert first_child(root, "material") is None
    assert looks_like_xml("  <robot/>") and looks_like_xml("x <robot name='r'/>")
    assert not looks_like_xml("arm.urdf")


@pytest.mark.parametrize("text,value", [("1", 1.0), ("-2.5e-3", -2.5e-3), (".5", 0.5), ("3.", 3.0)])
def test_parse_number_accepts_decimals(text, value):
    assert parse_number(XmlContext("s"), text, "link 'a'", "<mass> value", 3) == value


@pytest.mark.parametrize(
    "text,fragment",
    [
        ("nan", "is not finite"),
        ("-inf", "is not finite"),
        ("1e999", "is not finite"),
        ("${pi/2}", "unexpanded xacro expression"),
        (" 1", "has spaces around the number"),
        ("0x10", "is not a number"),
        ("1" * (MAX_NUMBER_CHARS + 1), f"is not a number of at most {MAX_NUMBER_CHARS} characters"),
        ("1" * 4_300, "it has 4300"),
    ],
)
def test_parse_number_refusals_name_element_and_line(text, fragment):
    with pytest.raises(UrdfError) as e:
        parse_number(XmlContext("a.urdf"), text, "link 'a'", "<mass> value", 7, "a finite number")
    message = str(e.value)
    assert fragment in message and message.startswith("a.urdf:7: link 'a': <mass> value")
    assert len(message) < 400


def test_context_collects_warnings():
    ctx = XmlContext("w.urdf")
    ctx.warn("odd", "joint 'j'", 4)
    ctx.warn("odder", "robot", None)
    assert ctx.warnings == ["joint 'j' (line 4): odd", "robot: odder"]
    err = ctx.fail("bad", "link 'l'", 2)
    assert isinstance(err, UrdfError) and str(err) == "w.urdf:2: link 'l': bad"


@pytest.mark.parametrize(
    "element,attr",
    [
        ('<link name="{v}"/>', "name"),
        ('<joint name="j" type="fixed"><parent link="{v}"/></joint>', "link"),
        ('<joint name="j"><mimic joint="{v}"/></joint>', "joint"),
        ('<end_effector name="e" parent_link="{v}"/>', "parent_link"),
        ('<group_state name="s" group="{v}"/>', "group"),
    ],
)
def test_overlong_names_are_refused(element, attr):
    value = "n" * (MAX_NAME_CHARS + 1)
    text = '<robot name="r">\n' + element.format(v=value) + "\n</robot>"
    with pytest.raises(UrdfError) as e:
        parse_xml_safely(text, "long.urdf")
    message = str(e.value)
    assert f"{attr}='nnnn" in message and f"is {MAX_NAME_CHARS + 1} characters long" in message
    assert "ftpin.limits.MAX_NAME_CHARS" in message and e.value.line == 2
    assert len(message) < 300
    ok = '<robot name="r">\n' + element.format(v="n" * MAX_NAME_CHARS) + "\n</robot>"
    assert tag_name(parse_xml_safely(ok)) == "robot"
