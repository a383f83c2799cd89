"""SRDF reading: named configurations, end effectors, finding the SRDF of a URDF."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET  # a second, independent parser for the real files
from pathlib import Path

import pytest

import ftpin.limits as limits
from ftpin.errors import UrdfError
from ftpin.io.srdf import (
    SrdfEndEffector,
    find_srdf_for,
    read_end_effectors,
    read_group_state_values,
    read_group_states,
)
from ftpin.limits import LimitError
from ftpin.robots import example_robots_dir


def robots_dir() -> Path:
    return example_robots_dir()


def srdf(*lines: str) -> str:
    return "\n".join(['<?xml version="1.0"?>', '<robot name="r">', *lines, "</robot>"])


def test_group_states_from_string() -> None:
    text = srdf(
        '<group name="arm"><joint name="j1"/><joint name="j2"/></group>',
        '<group_state name="nominal" group="arm">',
        '  <joint name="j1" value="0.5"/>',
        '  <joint name="j2" value="-1.25e-1"/>',
        "</group_state>",
        '<group_state name="zero" group="arm"><joint name="j1" value="0"/></group_state>',
    )
    assert read_group_states(text) == {"nominal": {"j1": 0.5, "j2": -0.125}, "zero": {"j1": 0.0}}


def test_group_states_from_file_match_an_independent_parser() -> None:
    for path in sorted(robots_dir().glob("*/srdf/*.srdf")):
        expected: dict[str, dict[str, tuple[float, ...]]] = {}
        for state in ET.parse(path).getroot().iter("group_state"):
            values = expected.setdefault(state.get("name", ""), {})
            for joint in state.iter("joint"):
                values[joint.get("name", "")] = tuple(
                    float(v) for v in joint.get("value", "").split()
                )
        assert read_group_state_values(path) == expected, path
        singles = read_group_states(str(path))
        for name, joints in expected.items():
            assert singles[name] == {j: v[0] for j, v in joints.items() if len(v) == 1}


def test_panda_default_posture() -> None:
    path = robots_dir() / "panda_description/srdf/panda.srdf"
    states = read_group_states(path)
    assert list(states) == ["default"]
    assert states["default"]["panda_joint4"] == -2.35619
    assert len(states["default"]) == 8  # 7 arm joints and the finger
    assert read_end_effectors(path) == (
        SrdfEndEffector(name="end_effector", parent_link="panda_hand_tcp", group="arm", line=33),
    )


def test_multi_dof_joints_are_kept_apart() -> None:
    text = srdf(
        '<group_state name="standing" group="all">',
        '<joint name="root_joint" value="0 0 0.3 0 0 0 1"/>',
        '<joint name="knee" value="1"/>',
        "</group_state>",
    )
    assert read_group_state_values(text)["standing"]["root_joint"] == (0, 0, 0.3, 0, 0, 0, 1)
    assert read_group_states(text) == {"standing": {"knee": 1.0}}


def test_same_name_in_two_groups_merges() -> None:
    text = srdf(
        '<group_state name="home" group="arm"><joint name="a" value="1"/></group_state>',
        '<group_state name="home" group="hand"><joint name="b" value="2"/></group_state>',
    )
    assert read_group_states(text) == {"home": {"a": 1.0, "b": 2.0}}


@pytest.mark.parametrize(
    ("body", "fragment", "element"),
    [
        (
            '<group_state group="arm"><joint name="a" value="1"/></group_state>',
            "group_state without a name",
            "group_state",
        ),
        (
            '<group_state name="s"><joint value="1"/></group_state>',
            "<joint> without a name",
            "group_state 's'",
        ),
        (
            '<group_state name="s"><joint name="a"/></group_state>',
            "joint 'a' has no value",
            "group_state 's'",
        ),
        (
            '<group_state name="s"><joint name="a" value="fast"/></group_state>',
            "joint 'a' value='fast' is not a number",
            "group_state 's'",
        ),
        (
            '<group_state name="s"><joint name="a" value="nan"/></group_state>',
            "value='nan' is not finite",
            "group_state 's'",
        ),
        (
            '<group_state name="s"><joint name="a" value="1"/><joint name="a" value="2"/>'
            "</group_state>",
            "joint 'a' is given two values (1 and 2)",
            "group_state 's'",
        ),
    ],
)
def test_bad_group_states(body: str, fragment: str, element: str, tmp_path: Path) -> None:
    path = tmp_path / "arm.srdf"
    path.write_text(srdf("", body))
    with pytest.raises(UrdfError) as err:
        read_group_states(path)
    assert fragment in str(err.value)
    assert err.value.element == element
    assert err.value.source == str(path)
    assert err.value.line == 4
    assert str(err.value).startswith(f"{path}:4: {element}: ")


def test_bad_end_effector() -> None:
    with pytest.raises(UrdfError, match=r"needs name=.* and parent_link") as err:
        read_end_effectors(srdf('<end_effector name="ee" group="hand"/>'))
    assert err.value.element == "end_effector 'ee'" and err.value.line == 3


def test_file_errors(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match="SRDF file not found") as err:
        read_group_states(tmp_path / "none.srdf")
    assert str(tmp_path / "none.srdf") in str(err.value)
    with pytest.raises(UrdfError, match="is a directory"):
        read_group_states(tmp_path)
    bad = tmp_path / "bad.srdf"
    bad.write_bytes(b'<robot name="r"><group_state name="\xff"/></robot>')
    with pytest.raises(UrdfError, match="not UTF-8"):
        read_group_states(bad)
    bad.write_text('<robot name="r">\n<group_state name="x">\n</robot>')
    with pytest.raises(UrdfError, match="not well-formed XML") as err:
        read_group_states(bad)
    assert err.value.source == str(bad) and err.value.line == 3
    bad.write_text('<srdf name="r"/>')
    with pytest.raises(UrdfError, match="root element is <srdf>"):
        read_group_states(bad)
    with pytest.raises(UrdfError, match="expected an SRDF path or XML string"):
        read_group_states(3.0)  # type: ignore[arg-type]


def test_entities_are_refused() -> None:
    text = (
        '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY v "1.0">]>\n'
        '<robot name="r"><group_state name="s"><joint name="a" value="&v;"/></group_state>'
        "</robot>"
    )
    with pytest.raises(UrdfError, match="DOCTYPE"):
        read_group_states(text)


def test_find_srdf_next_to_the_urdf(tmp_path: Path) -> None:
    urdf = tmp_path / "arm.urdf"
    urdf.write_text("<robot/>")
    assert find_srdf_for(urdf) is None
    (tmp_path / "arm.srdf").write_text("<robot/>")
    assert find_srdf_for(urdf) == tmp_path / "arm.srdf"
    assert find_srdf_for(str(urdf)) == tmp_path / "arm.srdf"


def test_find_srdf_in_example_robot_data_layout(tmp_path: Path) -> None:
    (tmp_path / "urdf").mkdir()
    (tmp_path / "srdf").mkdir()
    urdf = tmp_path / "urdf" / "bot.urdf"
    urdf.write_text("<robot/>")
    assert find_srdf_for(urdf) is None
    (tmp_path / "srdf" / "bot.srdf").mkdir()  # a directory is not an SRDF
    assert find_srdf_for(urdf) is None
    (tmp_path / "srdf" / "bot.srdf").rmdir()
    (tmp_path / "srdf" / "bot.srdf").write_text("<robot/>")
    assert find_srdf_for(urdf) == tmp_path / "srdf" / "bot.srdf"
    # next to the URDF wins
    (tmp_path / "urdf" / "bot.srdf").write_text("<robot/>")
    assert find_srdf_for(urdf) == tmp_path / "urdf" / "bot.srdf"


def test_find_srdf_for_real_robots() -> None:
    root = robots_dir()
    assert find_srdf_for(root / "panda_description/urdf/panda.urdf") == (
        root / "panda_description/srdf/panda.srdf"
    )
    assert find_srdf_for(root / "ur_description/urdf/ur10_robot.urdf") is None


def test_srdf_fifo_size_and_long_numbers(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fifo = tmp_path / "arm.srdf"
    os.mkfifo(fifo)
    with pytest.raises(UrdfError, match=r"SRDF path .* is not a file: it is a FIFO") as err:
        read_group_states(fifo)  # refused from the stat: opening it would block
    assert err.value.source == str(fifo)
    big = tmp_path / "big.srdf"
    big.write_text(srdf('<group_state name="home" group="arm"><joint name="j1" value="1"/>'))
    monkeypatch.setattr(limits, "MAX_SRDF_BYTES", 10)
    with pytest.raises(LimitError, match=r"SRDF file .*big\.srdf is \d+ bytes, over the limit"):
        read_group_states(big)
    with pytest.raises(LimitError, match=r"SRDF <string> is \d+ characters, over the limit of 10"):
        read_group_states(big.read_text())
    monkeypatch.undo()
    text = srdf(
        '<group_state name="home" group="arm">',
        f'<joint name="j1" value="{"1" * 4_300}"/>',
        "</group_state>",
    )
    with pytest.raises(UrdfError, match="is not a number of at most") as err:
        read_group_states(text)
    assert err.value.element == "group_state 'home'" and err.value.line == 4
