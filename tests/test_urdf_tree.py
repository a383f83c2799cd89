"""The joint tree of a URDF (ftpin.io.urdf.tree): one root, no cycles, links that exist,
mimics that name other joints and form no cycle."""

from __future__ import annotations

from helpers_urdf import LIMIT, chain3, doc, expect, joint, line_of, link, pinocchio_rejects

from ftpin.io.urdf.check import check_urdf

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
