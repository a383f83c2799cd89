"""Reading the parts of an SRDF that ftpin uses: named joint configurations and end effectors.

An SRDF (MoveIt's Semantic Robot Description Format) sits next to a URDF and names
configurations (``<group_state name="home" group="arm"><joint name="j1" value="0.5"/>``) and
end effectors (``<end_effector parent_link="tool"/>``). ftpin takes the reference
configuration from a ``group_state`` and designed arms ship one named ``"nominal"``.

The XML is parsed like a URDF (:func:`ftpin.io.xml.parse_xml_safely`: no entities, no
DTD, no network); errors are :class:`ftpin.errors.UrdfError` with ``source`` = the SRDF path.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ftpin.errors import TaskError, UrdfError
from ftpin.io.files import as_path
from ftpin.io.xml import (
    Element,
    XmlContext,
    parse_number,
    parse_xml_safely,
    read_document,
    tag_name,
    xml_children,
)
from ftpin.tasks import Task

__all__ = [
    "SrdfEndEffector",
    "find_srdf_for",
    "read_design_task",
    "read_end_effectors",
    "read_group_state_values",
    "read_group_states",
    "read_srdf_root",
]


@dataclass(frozen=True)
class SrdfEndEffector:
    """One ``<end_effector>`` of an SRDF.

    Attributes:
        name: End-effector name.
        parent_link: The link the end effector is attached to (a tool frame candidate).
        group: The group the end effector is made of (may be empty).
        parent_group: The arm group it is attached to (may be empty).
        line: 1-based line of the element, when known.
    """

    name: str
    parent_link: str
    group: str = ""
    parent_group: str = ""
    line: int | None = None


def read_srdf_root(srdf: str | os.PathLike[str]) -> tuple[Element, str]:
    """Parse an SRDF given as a path or XML text; return ``(root element, source)``.

    Raises:
        UrdfError: Missing/unreadable/non-regular file, not UTF-8, not well-formed XML, a
            DOCTYPE, or a root element other than ``<robot>``.
        LimitError: The document is over :data:`ftpin.limits.MAX_SRDF_BYTES`.
    """
    text, source = read_document(srdf, "SRDF")
    root = parse_xml_safely(text, source, "SRDF")
    if tag_name(root) != "robot":
        raise UrdfError(
            f"root element is <{tag_name(root)}>; an SRDF's root element must be <robot>",
            source=source,
            element=f"<{tag_name(root)}>",
            line=root.sourceline,
        )
    return root, source


def read_group_state_values(
    srdf: str | os.PathLike[str],
) -> dict[str, dict[str, tuple[float, ...]]]:
    """Named joint configurations of an SRDF, every joint with all its values.

    Args:
        srdf: Path to a ``.srdf`` file, or the SRDF document itself.

    Returns:
        ``{group_state name: {joint name: values}}`` in document order; one value [rad or m]
        for a 1-DOF joint, several for a multi-DOF joint (e.g. 7 for a floating
        ``root_joint``: x y z qx qy qz qw). States with the same name in different groups are
        merged (a joint given two different values is an error).

    Raises:
        UrdfError: Unreadable/malformed document, a ``group_state`` or ``<joint>`` without a
            name, a joint without a ``value``, a value that is not finite numbers, or a
            conflicting duplicate.
    """
    root, source = read_srdf_root(srdf)
    ctx = XmlContext(source)
    states: dict[str, dict[str, tuple[float, ...]]] = {}
    for state in xml_children(root, "group_state"):
        name = (state.get("name") or "").strip()
        if not name:
            raise ctx.fail(
                'group_state without a name; it needs <group_state name="..." group="...">',
                "group_state",
                state.sourceline,
            )
        element = f"group_state {name!r}"
        values = states.setdefault(name, {})
        for joint in xml_children(state, "joint"):
            joint_name = (joint.get("name") or "").strip()
            if not joint_name:
                raise ctx.fail(
                    '<joint> without a name; it needs <joint name="..." value="..."/>',
                    element,
                    joint.sourceline,
                )
            parts = (joint.get("value") or "").split()
            if not parts:
                raise ctx.fail(
                    f'joint {joint_name!r} has no value; it needs value="<finite number>"',
                    element,
                    joint.sourceline,
                )
            value = tuple(
                parse_number(
                    ctx,
                    part,
                    element,
                    f"joint {joint_name!r} value",
                    joint.sourceline,
                    "finite numbers separated by spaces",
                )
                for part in parts
            )
            if joint_name in values and values[joint_name] != value:
                raise ctx.fail(
                    f"joint {joint_name!r} is given two values ({_show(values[joint_name])} and "
                    f"{_show(value)}); a group_state gives each joint one value",
                    element,
                    joint.sourceline,
                )
            values[joint_name] = value
    return states


def _show(values: tuple[float, ...]) -> str:
    return " ".join(f"{v:g}" for v in values)


def read_group_states(srdf: str | os.PathLike[str]) -> dict[str, dict[str, float]]:
    """Named configurations of an SRDF's 1-DOF joints (what an arm's joints are).

    Args:
        srdf: Path to a ``.srdf`` file, or the SRDF document itself.

    Returns:
        ``{group_state name: {joint name: value [rad or m]}}`` in document order. Multi-DOF
        joints (e.g. a floating ``root_joint`` given 7 numbers) are left out: they are never
        arm joints; :func:`read_group_state_values` has them.

    Raises:
        UrdfError: As :func:`read_group_state_values`.
    """
    return {
        name: {joint: values[0] for joint, values in joints.items() if len(values) == 1}
        for name, joints in read_group_state_values(srdf).items()
    }


def read_design_task(srdf: str | os.PathLike[str]) -> str | None:
    """The task an ftpin design was made for (``<ftpin task="vx,vy,..."/>``), or ``None``.

    Raises:
        UrdfError: Unreadable/malformed document, or a task naming unknown rows.
    """
    root, source = read_srdf_root(srdf)
    for el in xml_children(root, "ftpin"):
        task = (el.get("task") or "").strip()
        if not task:
            continue
        try:
            return Task.parse(task).name
        except TaskError as exc:
            raise UrdfError(str(exc), source=source, element="ftpin", line=el.sourceline) from None
    return None


def read_end_effectors(srdf: str | os.PathLike[str]) -> tuple[SrdfEndEffector, ...]:
    """The ``<end_effector>`` elements of an SRDF, in document order.

    Raises:
        UrdfError: Unreadable/malformed document, or an end effector without ``name`` or
            ``parent_link``.
    """
    root, source = read_srdf_root(srdf)
    ctx = XmlContext(source)
    out: list[SrdfEndEffector] = []
    for el in xml_children(root, "end_effector"):
        name = (el.get("name") or "").strip()
        parent_link = (el.get("parent_link") or "").strip()
        if not name or not parent_link:
            raise ctx.fail(
                '<end_effector> needs name="..." and parent_link="..."',
                f"end_effector {name!r}" if name else "end_effector",
                el.sourceline,
            )
        out.append(
            SrdfEndEffector(
                name=name,
                parent_link=parent_link,
                group=el.get("group") or "",
                parent_group=el.get("parent_group") or "",
                line=el.sourceline,
            )
        )
    return tuple(out)


def find_srdf_for(urdf_path: str | os.PathLike[str]) -> Path | None:
    """The SRDF that belongs to a URDF file, if there is one.

    Looks for ``<stem>.srdf`` next to the URDF (how ftpin writes designed arms), then for
    ``../srdf/<stem>.srdf`` (the example-robot-data layout ``robots/X/urdf/<stem>.urdf`` and
    ``robots/X/srdf/<stem>.srdf``). The stem of ``arm.urdf.xacro`` is ``arm``.

    Args:
        urdf_path: Path of the URDF file.

    Returns:
        The SRDF path, or ``None`` when neither file exists.
    """
    path = as_path(urdf_path, "URDF", error=lambda m: UrdfError(m, source=repr(urdf_path)[:80]))
    stem = path.name.removesuffix(".xacro").removesuffix(".urdf")
    stem = stem if stem != path.name else path.stem
    for candidate in (path.parent / f"{stem}.srdf", path.parent.parent / "srdf" / f"{stem}.srdf"):
        if candidate.is_file():
            return candidate
    return None
