"""Test helpers, not tests: small URDF builders (links, joints, documents, a 3-link chain)
and ``expect``, the assertion that ``check_urdf`` refuses a document naming the element and
line at fault. Imported by the test_urdf_*.py modules."""

from __future__ import annotations

from pathlib import Path

import pinocchio as pin
import pytest

from ftpin.errors import UrdfError
from ftpin.io.urdf.check import check_urdf
from ftpin.robots import example_robots_dir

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
