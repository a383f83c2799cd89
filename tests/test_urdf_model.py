"""The checked-URDF value types (ftpin.io.urdf.model): tree navigation and values as written."""

from __future__ import annotations

import pytest
from helpers_urdf import LIMIT, chain3, doc, joint, link

from ftpin.errors import UnknownFrameError
from ftpin.io.urdf.check import check_urdf
from ftpin.io.urdf.model import UrdfInfo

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
    assert info.joints["j2"].type == "continuous"
    with pytest.raises(UnknownFrameError, match="unknown frame 'nope'"):
        info.chain("nope")


def test_single_link_robot() -> None:
    info = check_urdf(doc(link("only")))
    assert info.root == "only" and info.joints == {}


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
