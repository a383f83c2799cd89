"""Strict URDF intake: parse safely, check structure and numbers, report errors precisely.

Pinocchio reports every malformed URDF with one generic ``ValueError`` (the reason goes to
C-level stderr only) and accepts zero masses, ``lower > upper`` and zero axes silently; yourdfpy
repairs broken XML. This module checks a URDF itself before anything is built, so every error
names the element and line at fault and says what would be valid.

XML safety: documents are parsed by :func:`ftpin.io.xml.parse_xml_safely` (no entity
resolution, no DTD, no network, a DOCTYPE is refused), so entity bombs ("billion laughs") and
external entities (XXE) are rejected up front.

Size: a file is read only if it is a regular file of at most
:data:`ftpin.limits.MAX_URDF_BYTES`, and a URDF with more than
:data:`ftpin.limits.MAX_URDF_LINKS` links or :data:`ftpin.limits.MAX_URDF_JOINTS` moving joints
is refused before its elements are checked and before Pinocchio sees it (Pinocchio's model
data grows about with the cube of the joint count and its parser crashes the interpreter on
very large models).

What is checked (each raises :class:`ftpin.errors.UrdfError`):

* the source exists, is a readable regular file, is UTF-8 and well-formed XML without a
  DOCTYPE;
* the root element is ``<robot>`` with a ``name``; there is at least one ``<link>``;
* link and joint names are present and unique;
* every joint has a known ``type``, a ``<parent link>`` and a ``<child link>`` that exist;
* no link is the child of two joints, there is exactly one root link, there are no cycles;
* every number parsed (origin ``xyz``/``rpy``, ``axis``, ``limit``, ``dynamics``, ``mass``,
  ``inertia``, ``mimic``) is a finite decimal number, vectors have exactly three components;
* ``revolute``/``continuous``/``prismatic`` axes are non-zero;
* ``revolute``/``prismatic`` joints have a ``<limit>`` (URDF spec and Pinocchio 4.1's urdfdom
  both require it); every ``<limit>`` has ``effort`` and ``velocity`` (urdfdom requires them)
  which are ``>= 0``, and ``lower <= upper``;
* a ``<mimic>`` names an existing joint other than itself, and mimics form no cycle;
* the elements urdfdom requires (``<inertial>`` with ``<mass value>`` and all six ``<inertia>``
  attributes, ``<geometry>`` with one shape and its size attributes, ``<mesh filename>``).

Mass properties are *not* errors here: a massless URDF is fine for kinematics. Non-physical
inertials (negative mass, mass 0 with a non-zero inertia, negative principal moments,
principal moments violating the triangle inequality) are listed in
:attr:`UrdfInfo.dynamics_problems`; :func:`check_dynamics` raises
:class:`ftpin.errors.DynamicsUnavailableError` for them. A link without ``<inertial>`` is
normal (world/tool links) and is not a problem, nor is mass 0 with an all-zero inertia (the
Panda's and UR's dummy links are written that way). A zero rotational inertia with positive mass
(a point mass, or ``ixx = 0`` of a thin rod along x) is physical and accepted.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from types import MappingProxyType
from typing import NamedTuple, TypeVar

import ftpin.limits as limits
from ftpin.io.urdf.elements import check_material, parse_joint, parse_link
from ftpin.io.urdf.model import ACTUATED_JOINT_TYPES, UrdfInfo, UrdfJoint, UrdfLink
from ftpin.io.urdf.tree import check_mimics, check_tree
from ftpin.io.xml import (
    Element,
    XmlContext,
    document_text,
    parse_xml_safely,
    read_document,
    tag_name,
    xml_children,
)
from ftpin.limits import limit_error

__all__ = ["check_urdf", "read_urdf"]

_URDF_VERSIONS = ("1.0", "1.1", "1.2")


class _Material(NamedTuple):
    name: str
    line: int | None


_Named = TypeVar("_Named", UrdfLink, UrdfJoint, _Material)
"""A link, a joint or a material: what :func:`_unique` files under its name."""


def read_urdf(urdf: str | bytes | os.PathLike[str]) -> tuple[str, UrdfInfo]:
    """Read and check a URDF given as a path or as XML text.

    A ``str`` is XML when it starts with ``<`` after whitespace or contains ``<robot``
    (:func:`looks_like_xml`); otherwise it is a path, like any ``os.PathLike``. ``bytes`` are
    a UTF-8 document.

    Args:
        urdf: Path to a ``.urdf`` file, or the URDF document itself.

    Returns:
        ``(xml_text, info)``: the decoded document (give it to ``pinocchio.buildModelFromXML``)
        and its checked structure.

    Raises:
        UrdfError: The file is missing, not a regular file, unreadable, not UTF-8, or the
            URDF is malformed (see :func:`check_urdf`).
        LimitError: The file, or the number of links or joints, is over its limit in
            :mod:`ftpin.limits`.
    """
    text, source = read_document(urdf, "URDF")
    return text, check_urdf(text, source=source)


def check_urdf(xml: str | bytes, source: str = "<string>") -> UrdfInfo:
    """Check a URDF document and return its structure.

    Args:
        xml: The URDF document (``bytes`` must be UTF-8).
        source: Name used in error messages (the file path, or ``"<string>"``).

    Returns:
        The checked :class:`UrdfInfo`; mass problems are in ``info.dynamics_problems``.

    Raises:
        UrdfError: The first problem found, naming the element, line and what would be valid
            (see the module docstring for the list of checks).
        LimitError: More links or moving joints than :data:`ftpin.limits.MAX_URDF_LINKS` /
            :data:`ftpin.limits.MAX_URDF_JOINTS`.
    """
    ctx = XmlContext(source)
    xml = document_text(xml, source, "URDF")
    root = parse_xml_safely(xml, source, "URDF")
    robot_name = _check_robot(ctx, root)
    _check_size(source, root)
    _check_materials(ctx, root)
    links, problems, problem_links = _parse_links(ctx, root)
    joints = _unique(ctx, [parse_joint(ctx, el) for el in xml_children(root, "joint")], "joint")
    root_link = check_tree(ctx, links, joints, root.sourceline)
    check_mimics(ctx, joints)
    return UrdfInfo(
        name=robot_name,
        source=source,
        root=root_link,
        links=MappingProxyType(links),
        joints=MappingProxyType(joints),
        dynamics_problems=tuple(problems),
        warnings=tuple(ctx.warnings),
        problem_links=tuple(problem_links),
    )


def _check_robot(ctx: XmlContext, root: Element) -> str:
    """Check the root ``<robot name version>``; return the robot's name."""
    root_tag = tag_name(root)
    if root_tag != "robot":
        raise ctx.fail(
            f'root element is <{root_tag}>; a URDF\'s root element must be <robot name="...">',
            f"<{root_tag}>",
            root.sourceline,
        )
    robot_name = root.get("name")
    if robot_name is None or not robot_name.strip():
        raise ctx.fail('<robot> has no name; it needs <robot name="...">', "robot", root.sourceline)
    version = root.get("version")
    if version is not None and version.strip() not in _URDF_VERSIONS:
        raise ctx.fail(
            f"<robot version={version!r}> is not supported; valid: {', '.join(_URDF_VERSIONS)} "
            "(or no version attribute)",
            "robot",
            root.sourceline,
        )
    return str(robot_name)


_SIZES = (
    (
        "moving joints",
        "joint",
        "MAX_URDF_JOINTS",
        "memory grows about with the cube of the joint count",
    ),
    ("links", "link", "MAX_URDF_LINKS", "time and memory grow quickly with the model size"),
)


def _check_size(source: str, root: Element) -> None:
    """Refuse more links or moving joints than the limits, before any element is checked."""
    for what, tag, limit, why in _SIZES:
        found = [
            el
            for el in xml_children(root, tag)
            if tag == "link" or el.get("type") in ACTUATED_JOINT_TYPES
        ]
        if len(found) > getattr(limits, limit):
            raise limit_error(
                f"the number of {what} in URDF {source}",
                len(found),
                limit,
                hint=f"Pinocchio's {why}; raise ftpin.limits.{limit} only for a model known "
                "to build",
            )


def _check_materials(ctx: XmlContext, root: Element) -> None:
    """Check the top-level ``<material>`` elements: each valid, names unique (each checked
    before the next is read)."""
    materials = xml_children(root, "material")
    named = (
        _Material(check_material(ctx, m, "material", need_name=True), m.sourceline)
        for m in materials
    )
    _unique(ctx, named, "material")


def _parse_links(
    ctx: XmlContext, root: Element
) -> tuple[dict[str, UrdfLink], list[str], list[str]]:
    """The links by name (names unique), the dynamics problems and the link of each problem."""
    parsed = [parse_link(ctx, el) for el in xml_children(root, "link")]
    links = _unique(ctx, [link for link, _ in parsed], "link")
    if not links:
        raise ctx.fail(
            "no <link> elements; a URDF needs at least one link", "robot", root.sourceline
        )
    problems = [(link.name, problem) for link, problem in parsed if problem is not None]
    return links, [p for _, p in problems], [name for name, _ in problems]


def _unique(ctx: XmlContext, items: Iterable[_Named], kind: str) -> dict[str, _Named]:
    """``items`` (links, joints or materials) by name, refusing a name defined before."""
    known: dict[str, _Named] = {}
    for item in items:
        if item.name in known:
            raise ctx.fail(
                f"duplicate {kind} name (first defined on line {known[item.name].line}); "
                f"{kind} names must be unique",
                f"{kind} {item.name!r}",
                item.line,
            )
        known[item.name] = item
    return known
