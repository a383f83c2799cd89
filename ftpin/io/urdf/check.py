"""Strict URDF intake: parse safely, check structure and numbers, report errors precisely.

Pinocchio reports every malformed URDF with one generic ``ValueError`` (the reason goes to
C-level stderr only) and accepts zero masses, ``lower > upper`` and zero axes silently; yourdfpy
repairs broken XML (SPEC §7). This module checks a URDF itself before anything is built, so
every error names the element and line at fault and says what would be valid.

XML safety: documents are parsed with lxml with entity resolution, DTD loading and network
access disabled, and any document carrying a DOCTYPE (the only way to declare entities) is
refused, so entity bombs ("billion laughs") and external entities (XXE) are rejected up front.

What is checked (each raises :class:`ftpin.errors.UrdfError`):

* the source exists, is a readable file, is UTF-8 and well-formed XML without a DOCTYPE;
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
* a ``<mimic>`` names an existing joint other than itself;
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

import math
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from ftpin.errors import (
    DynamicsUnavailableError,
    UnknownFrameError,
    UnknownJointError,
    UrdfError,
)

__all__ = [
    "ACTUATED_JOINT_TYPES",
    "AXIS_JOINT_TYPES",
    "INERTIA_RTOL",
    "JOINT_TYPES",
    "LIMITED_JOINT_TYPES",
    "UrdfInfo",
    "UrdfJoint",
    "UrdfLink",
    "check_dynamics",
    "check_urdf",
    "looks_like_xml",
    "parse_xml_safely",
    "read_urdf",
    "xml_children",
]

#: Joint types of the URDF specification, in the order the spec lists them.
JOINT_TYPES: tuple[str, ...] = (
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
)
#: Joint types whose ``<axis>`` must be non-zero.
AXIS_JOINT_TYPES: frozenset[str] = frozenset({"revolute", "continuous", "prismatic"})
#: Joint types that require a ``<limit>`` element.
LIMITED_JOINT_TYPES: frozenset[str] = frozenset({"revolute", "prismatic"})
#: Joint types that move (everything but ``fixed``).
ACTUATED_JOINT_TYPES: frozenset[str] = frozenset(JOINT_TYPES) - {"fixed"}
#: Relative tolerance on principal moments of inertia (negativity, triangle inequality).
INERTIA_RTOL = 1e-9

_URDF_VERSIONS = ("1.0", "1.1", "1.2")
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
# linear time: a digit run has one way to match (no \d+\.?\d* split to backtrack over)
_DECIMAL = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_DTD_DECLARATION = re.compile(r"<!(?:DOCTYPE|ENTITY)", re.IGNORECASE)
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)

_El = Any  # lxml.etree._Element (lxml ships no type stubs here)
Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]


@dataclass(frozen=True)
class UrdfJoint:
    """One ``<joint>`` of a checked URDF.

    Attributes:
        name: Joint name.
        type: One of :data:`JOINT_TYPES`.
        parent: Parent link name.
        child: Child link name.
        axis: Axis as written (not normalised; default ``(1, 0, 0)``); non-zero for
            revolute/continuous/prismatic joints.
        origin_xyz: Joint origin translation in the parent link frame [m].
        origin_rpy: Joint origin roll, pitch, yaw [rad].
        lower: Lower position limit [rad or m]; ``None`` when the joint has no ``<limit>``
            or is ``continuous`` (whose limits Pinocchio ignores). Defaults to 0 (URDF spec)
            when ``<limit>`` is present without ``lower``.
        upper: Upper position limit [rad or m]; as ``lower``.
        effort: Effort limit [N m or N]; ``None`` without ``<limit>``.
        velocity: Velocity limit [rad/s or m/s]; ``None`` without ``<limit>``.
        mimic: Name of the joint this joint mimics, or ``None``.
        line: 1-based line of the ``<joint>`` element, when known.
    """

    name: str
    type: str
    parent: str
    child: str
    axis: Vec3 = (1.0, 0.0, 0.0)
    origin_xyz: Vec3 = (0.0, 0.0, 0.0)
    origin_rpy: Vec3 = (0.0, 0.0, 0.0)
    lower: float | None = None
    upper: float | None = None
    effort: float | None = None
    velocity: float | None = None
    mimic: str | None = None
    line: int | None = None

    @property
    def is_actuated(self) -> bool:
        """True for a moving (non-fixed) joint that does not mimic another joint."""
        return self.type != "fixed" and self.mimic is None


@dataclass(frozen=True)
class UrdfLink:
    """One ``<link>`` of a checked URDF.

    Attributes:
        name: Link name.
        mass: Mass [kg]; ``None`` when the link has no ``<inertial>``.
        inertia: Rotational inertia about the centre of mass [kg m^2], 3x3 in the
            ``<inertial><origin rpy>`` frame as written; ``None`` without ``<inertial>``.
        com: Centre of mass in the link frame [m] (``<inertial><origin xyz>``); ``None``
            without ``<inertial>``.
        line: 1-based line of the ``<link>`` element, when known.
        meshes: Mesh ``filename`` URIs of the link's visuals and collisions, in document order.
        visual_meshes: The subset of :attr:`meshes` used by ``<visual>`` elements.
    """

    name: str
    mass: float | None = None
    inertia: Mat3 | None = None
    com: Vec3 | None = None
    line: int | None = None
    meshes: tuple[str, ...] = ()
    visual_meshes: tuple[str, ...] = ()


@dataclass(frozen=True)
class UrdfInfo:
    """The structure of a URDF that passed :func:`check_urdf`.

    Attributes:
        name: Robot name (``<robot name>``).
        source: File path or ``"<string>"``.
        root: The root link (child of no joint).
        links: Link name -> :class:`UrdfLink`, in document order (read-only mapping).
        joints: Joint name -> :class:`UrdfJoint`, in document order (read-only mapping).
        dynamics_problems: One message per link whose inertial is not physical, e.g.
            ``"link 'l2' (line 7): mass -1 is negative (...)"``; empty when all are physical.
        warnings: Things that are legal for Pinocchio but probably not meant, e.g. a revolute
            joint with ``lower == upper`` or a visual that Pinocchio drops.
    """

    name: str
    source: str
    root: str
    links: Mapping[str, UrdfLink]
    joints: Mapping[str, UrdfJoint]
    dynamics_problems: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    _problem_links: tuple[str, ...] = field(default=(), repr=False, compare=False)

    # --- tree navigation -------------------------------------------------------------------
    def _check_link(self, link: str) -> None:
        if link not in self.links:
            raise UnknownFrameError(link, self.links)

    def parent_joint(self, link: str) -> str | None:
        """The joint whose child is ``link``, or ``None`` for the root.

        Raises:
            UnknownFrameError: ``link`` is not a link of this URDF.
        """
        self._check_link(link)
        for joint in self.joints.values():
            if joint.child == link:
                return joint.name
        return None

    def child_joints(self, link: str) -> tuple[str, ...]:
        """The joints whose parent is ``link``, in document order."""
        self._check_link(link)
        return tuple(j.name for j in self.joints.values() if j.parent == link)

    def children(self, link: str) -> tuple[str, ...]:
        """The child links of ``link``, in document order of their joints."""
        self._check_link(link)
        return tuple(j.child for j in self.joints.values() if j.parent == link)

    def chain(self, tip_link: str) -> tuple[str, ...]:
        """Joint names on the path from the root link to ``tip_link``, root first.

        Raises:
            UnknownFrameError: ``tip_link`` is not a link of this URDF.
        """
        self._check_link(tip_link)
        by_child = {j.child: j for j in self.joints.values()}
        names: list[str] = []
        link = tip_link
        while link in by_child:  # terminates: check_urdf rejected cycles
            joint = by_child[link]
            names.append(joint.name)
            link = joint.parent
        return tuple(reversed(names))

    def actuated_joints(self, tip_link: str) -> tuple[str, ...]:
        """Moving, non-mimic joints on the chain root..``tip_link``, root first."""
        return tuple(n for n in self.chain(tip_link) if self.joints[n].is_actuated)

    def leaves(self) -> tuple[str, ...]:
        """Links with no child joint, in document order."""
        parents = {j.parent for j in self.joints.values()}
        return tuple(name for name in self.links if name not in parents)

    def longest_chain_tip(self) -> str:
        """The leaf link whose chain has the most actuated joints.

        Ties are broken by the total number of joints on the chain, then by document order
        (first wins). A URDF with a single link returns that link.
        """
        best = self.root
        best_key = (-1, -1)
        for leaf in self.leaves():
            chain = self.chain(leaf)
            key = (sum(self.joints[n].is_actuated for n in chain), len(chain))
            if key > best_key:
                best, best_key = leaf, key
        return best

    def subtree_links(self, link: str) -> tuple[str, ...]:
        """``link`` and every link below it, depth first."""
        self._check_link(link)
        out: list[str] = []
        stack = [link]
        while stack:
            current = stack.pop()
            out.append(current)
            stack.extend(reversed(self.children(current)))
        return tuple(out)


# ---------------------------------------------------------------------------------------------
# Reading and safe parsing
# ---------------------------------------------------------------------------------------------


def looks_like_xml(text: str) -> bool:
    """True when ``text`` is XML rather than a path: starts with ``<`` or contains ``<robot``."""
    return text.lstrip().startswith("<") or "<robot" in text


def _read_bytes(path: Path, what: str) -> bytes:
    source = str(path)
    if not path.exists():
        raise UrdfError(f"{what} file not found: {source}", source=source)
    if path.is_dir():
        raise UrdfError(f"{source} is a directory, not a {what} file", source=source)
    try:
        return path.read_bytes()
    except OSError as exc:
        raise UrdfError(
            f"cannot read {what} file {source}: {exc.strerror or exc}", source=source
        ) from exc


def _decode(data: bytes, source: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise UrdfError(
            f"not UTF-8 text (invalid byte 0x{data[exc.start]:02x} at offset {exc.start}); "
            "save the file as UTF-8",
            source=source,
            line=line,
        ) from exc


def parse_xml_safely(text: str, source: str = "<string>", what: str = "URDF") -> _El:
    """Parse XML text with no entity expansion, no DTD, no network; return the root element.

    Args:
        text: The document.
        source: Name used in error messages.
        what: Kind of document in error messages (``"URDF"``, ``"SRDF"``).

    Returns:
        The root ``lxml.etree._Element`` (with ``sourceline``).

    Raises:
        UrdfError: The text is not well-formed XML, or declares a DOCTYPE/entities.
    """
    from lxml import etree

    parser = etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_comments=True,
        remove_pis=True,
        recover=False,
        encoding="utf-8",  # the text is decoded already: ignore a declared encoding
    )
    try:
        data = text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise UrdfError(
            f"the text holds a character that is not valid Unicode at offset {exc.start}",
            source=source,
            line=text.count("\n", 0, exc.start) + 1,
        ) from exc
    if not data.strip():
        raise UrdfError(f"empty document; a {what} is an XML document", source=source)
    declaration = _DTD_DECLARATION.search(text)
    if declaration is not None:  # refused before libxml2 sees it: no entity is ever expanded
        raise UrdfError(
            f"{declaration.group(0)} declaration found; DTDs and entity declarations are not "
            f"allowed in a {what} (remove the <!DOCTYPE ...> block)",
            source=source,
            line=text.count("\n", 0, declaration.start()) + 1,
        )
    try:
        tree = etree.fromstring(data, parser=parser).getroottree()
    except etree.XMLSyntaxError as exc:
        line = exc.lineno if isinstance(exc.lineno, int) and exc.lineno > 0 else None
        msg = exc.msg or str(exc)
        raise UrdfError(f"not well-formed XML: {msg}", source=source, line=line) from exc
    if tree.docinfo.doctype or tree.docinfo.internalDTD is not None:
        raise UrdfError(
            f"the document has a DOCTYPE declaration; DTDs and entity declarations are not "
            f"allowed in a {what} (remove the <!DOCTYPE ...> block)",
            source=source,
            line=1,
        )
    root = tree.getroot()
    for el in root.iter():
        if not isinstance(el.tag, str):  # an entity reference left unexpanded
            raise UrdfError(
                f"entity reference {el!s} is not allowed in a {what}",
                source=source,
                line=el.sourceline,
            )
    return root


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
        UrdfError: The file is missing, a directory, unreadable, not UTF-8, or the URDF is
            malformed (see :func:`check_urdf`).
    """
    if isinstance(urdf, str) and looks_like_xml(urdf):
        return urdf, check_urdf(urdf)
    if isinstance(urdf, bytes):
        text = _decode(urdf, "<bytes>")
        return text, check_urdf(text, source="<bytes>")
    if not isinstance(urdf, (str, os.PathLike)):
        raise UrdfError(
            f"expected a URDF path or XML string, got {type(urdf).__name__}",
            source=repr(urdf)[:80],
        )
    path = Path(urdf)
    source = str(path)
    text = _decode(_read_bytes(path, "URDF"), source)
    return text, check_urdf(text, source=source)


# ---------------------------------------------------------------------------------------------
# Checking
# ---------------------------------------------------------------------------------------------


class _Ctx:
    """Error helper bound to one source."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.warnings: list[str] = []

    def warn(self, message: str, element: str, line: int | None) -> None:
        where = f" (line {line})" if line is not None else ""
        self.warnings.append(f"{element}{where}: {message}")

    def fail(self, reason: str, element: str = "", line: int | None = None) -> UrdfError:
        return UrdfError(reason, source=self.source, element=element, line=line)


def _tag(el: _El) -> str:
    """Element name as urdfdom (TinyXML) sees it: ``prefix:local`` or ``local``."""
    tag = el.tag
    if not tag.startswith("{"):
        return str(tag)
    local = tag.rsplit("}", 1)[1]
    return f"{el.prefix}:{local}" if el.prefix else local


def xml_children(el: _El, tag: str) -> list[_El]:
    """The child elements of ``el`` named ``tag``, in document order."""
    return [c for c in el if isinstance(c.tag, str) and _tag(c) == tag]


def _first(el: _El, tag: str) -> _El | None:
    kids = xml_children(el, tag)
    return kids[0] if kids else None


def _number(
    ctx: _Ctx, text: str, element: str, attr: str, line: int | None, what: str = "a number"
) -> float:
    if _DECIMAL.fullmatch(text):
        value = float(text)
        if math.isfinite(value):
            return value
    if _NON_FINITE.fullmatch(text.strip()) or _DECIMAL.fullmatch(text):
        raise ctx.fail(f"{attr}={text!r} is not finite; {attr} must be {what}", element, line)
    if "${" in text or "$(" in text:
        raise ctx.fail(
            f"{attr}={text!r} is an unexpanded xacro expression; run xacro to produce a URDF "
            f"({attr} must be {what})",
            element,
            line,
        )
    if _DECIMAL.fullmatch(text.strip()):
        raise ctx.fail(
            f"{attr}={text!r} has spaces around the number; write it without them "
            f"({attr} must be {what})",
            element,
            line,
        )
    raise ctx.fail(
        f"{attr}={text!r} is not a number; {attr} must be {what} (decimal, e.g. 0.5 or 1e-3)",
        element,
        line,
    )


def _attr_number(
    ctx: _Ctx,
    el: _El,
    attr: str,
    element: str,
    default: float | None = None,
    required: bool = False,
) -> float | None:
    raw = el.get(attr)
    tag = _tag(el)
    if raw is None:
        if required:
            raise ctx.fail(
                f'<{tag}> has no {attr} attribute; it needs {attr}="<finite number>"',
                element,
                el.sourceline,
            )
        return default
    return _number(ctx, raw, element, f"<{tag}> {attr}", el.sourceline, "a finite number")


def _required_number(ctx: _Ctx, el: _El, attr: str, element: str) -> float:
    value = _attr_number(ctx, el, attr, element, required=True)
    return 0.0 if value is None else value


def _vec3(ctx: _Ctx, el: _El | None, attr: str, element: str, default: Vec3) -> Vec3:
    if el is None:
        return default
    raw = el.get(attr)
    if raw is None:
        return default
    tag = _tag(el)
    parts = raw.split()
    if len(parts) != 3:
        raise ctx.fail(
            f"<{tag}> {attr}={raw!r} has {len(parts)} components; it needs 3 finite numbers "
            'separated by spaces, e.g. "0 0 1"',
            element,
            el.sourceline,
        )
    x, y, z = (
        _number(ctx, p, element, f"<{tag}> {attr}", el.sourceline, "3 finite numbers")
        for p in parts
    )
    return (x, y, z)


def _name(ctx: _Ctx, el: _El, kind: str) -> str:
    name = el.get("name")
    if name is None or not name.strip():
        raise ctx.fail(
            f'<{kind}> without a name; every {kind} needs name="..."',
            f"{kind} #{_index_of(el, kind)}",
            el.sourceline,
        )
    return name


def _index_of(el: _El, kind: str) -> int:
    parent = el.getparent()
    if parent is None:
        return 1
    return xml_children(parent, kind).index(el) + 1


_SHAPES = {
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "sphere": ("radius",),
    "mesh": ("filename",),
}


def _check_geometry(ctx: _Ctx, holder: _El, element: str) -> str | None:
    """Check a ``<visual>``/``<collision>``; return its mesh filename, if any."""
    kind = _tag(holder)
    geometry = _first(holder, "geometry")
    if geometry is None:
        raise ctx.fail(
            f"<{kind}> has no <geometry>; it needs <geometry> with one of <{'>, <'.join(_SHAPES)}>",
            element,
            holder.sourceline,
        )
    shapes = [c for c in geometry if isinstance(c.tag, str)]
    if not shapes:
        raise ctx.fail(
            f"<geometry> of <{kind}> is empty; it needs one of <{'>, <'.join(_SHAPES)}>",
            element,
            geometry.sourceline,
        )
    shape = shapes[0]
    shape_tag = _tag(shape)
    if shape_tag not in _SHAPES:
        raise ctx.fail(
            f"unknown geometry <{shape_tag}>; valid: <{'>, <'.join(_SHAPES)}>",
            element,
            shape.sourceline,
        )
    for attr in _SHAPES[shape_tag]:
        if shape.get(attr) is None:
            raise ctx.fail(
                f"<{shape_tag}> has no {attr} attribute; <{shape_tag}> needs "
                + ", ".join(f'{a}="..."' for a in _SHAPES[shape_tag]),
                element,
                shape.sourceline,
            )
    if shape_tag == "box":
        _vec3(ctx, shape, "size", element, (0.0, 0.0, 0.0))
    elif shape_tag == "mesh":
        if shape.get("scale") is not None:
            _vec3(ctx, shape, "scale", element, (1.0, 1.0, 1.0))
        filename = shape.get("filename", "")
        if not filename.strip():
            raise ctx.fail(
                "<mesh> filename is empty; it needs a path or package:// URI",
                element,
                shape.sourceline,
            )
        return filename
    else:
        for attr in _SHAPES[shape_tag]:
            _attr_number(ctx, shape, attr, element, required=True)
    return None


def _check_material(ctx: _Ctx, el: _El, element: str, *, need_name: bool) -> str:
    """Check a ``<material>``; return its name."""
    name = (el.get("name") or "").strip()
    if need_name and not name:
        raise ctx.fail('<material> without a name; it needs name="..."', element, el.sourceline)
    for color in xml_children(el, "color"):
        raw = color.get("rgba")
        if raw is None:
            continue
        parts = raw.split()
        if len(parts) not in (3, 4):
            raise ctx.fail(
                f"<color> rgba={raw!r} has {len(parts)} components; it needs 4 numbers in "
                '[0, 1], e.g. "1 0 0 1"',
                element,
                color.sourceline,
            )
        for part in parts:
            _number(ctx, part, element, "<color> rgba", color.sourceline, "numbers in [0, 1]")
    return name


def _inertia_problem(mass: float, inertia: Mat3) -> str | None:
    """Why a mass/inertia pair is not physical, or ``None`` when it is."""
    if mass < 0.0:
        return (
            f"mass {mass:g} is negative (must be > 0, or 0 with a zero inertia for a massless link)"
        )
    if mass == 0.0:
        if any(value != 0.0 for row in inertia for value in row):
            return "mass 0 with a non-zero inertia (must be > 0, or 0 with a zero inertia)"
        return None  # an explicitly massless link, like one without <inertial>
    moments = np.linalg.eigvalsh(np.array(inertia, dtype=float))
    scale = max(float(np.max(np.abs(moments))), 1e-300)
    tol = INERTIA_RTOL * scale
    shown = ", ".join(f"{m:.6g}" for m in moments)
    if moments[0] < -tol:
        return f"inertia has a negative principal moment ({shown}; all must be >= 0)"
    a, b, c = moments
    if c > a + b + tol:
        return (
            f"principal moments of inertia ({shown}) violate the triangle inequality "
            "(each must be <= the sum of the other two)"
        )
    return None


def _parse_link(ctx: _Ctx, el: _El) -> tuple[UrdfLink, str | None]:
    name = _name(ctx, el, "link")
    element = f"link {name!r}"
    line = el.sourceline
    mass = inertia = com = None
    problem: str | None = None
    inertial = _first(el, "inertial")
    if inertial is not None:
        origin = _first(inertial, "origin")
        com = _vec3(ctx, origin, "xyz", element, (0.0, 0.0, 0.0))
        _vec3(ctx, origin, "rpy", element, (0.0, 0.0, 0.0))
        mass_el = _first(inertial, "mass")
        if mass_el is None:
            raise ctx.fail(
                '<inertial> has no <mass>; it needs <mass value="..."> [kg]',
                element,
                inertial.sourceline,
            )
        mass = _required_number(ctx, mass_el, "value", element)
        inertia_el = _first(inertial, "inertia")
        if inertia_el is None:
            raise ctx.fail(
                "<inertial> has no <inertia>; it needs <inertia "
                + " ".join(f'{k}="..."' for k in _INERTIA_KEYS)
                + "/> [kg m^2]",
                element,
                inertial.sourceline,
            )
        ixx, ixy, ixz, iyy, iyz, izz = (
            _required_number(ctx, inertia_el, k, element) for k in _INERTIA_KEYS
        )
        inertia = ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))
        reason = _inertia_problem(mass, inertia)
        if reason is not None:
            where = f" (line {line})" if line is not None else ""
            problem = f"{element}{where}: {reason}"
    meshes: list[str] = []
    visual_meshes: list[str] = []
    for kind in ("visual", "collision"):
        for holder in xml_children(el, kind):
            for origin in xml_children(holder, "origin"):
                _vec3(ctx, origin, "xyz", element, (0.0, 0.0, 0.0))
                _vec3(ctx, origin, "rpy", element, (0.0, 0.0, 0.0))
            filename = _check_geometry(ctx, holder, element)
            if kind == "visual":
                for material in xml_children(holder, "material"):
                    if not _check_material(ctx, material, element, need_name=False):
                        ctx.warn(
                            "<visual> <material> has no name; Pinocchio drops this visual",
                            element,
                            material.sourceline,
                        )
            if filename is not None:
                meshes.append(filename)
                if kind == "visual":
                    visual_meshes.append(filename)
    link = UrdfLink(
        name=name,
        mass=mass,
        inertia=inertia,
        com=com,
        line=line,
        meshes=tuple(meshes),
        visual_meshes=tuple(visual_meshes),
    )
    return link, problem


def _link_ref(ctx: _Ctx, el: _El, which: str, element: str) -> str:
    ref = _first(el, which)
    if ref is None or not (ref.get("link") or "").strip():
        raise ctx.fail(
            f'no <{which} link="..."/>; every joint needs a {which} link',
            element,
            (ref if ref is not None else el).sourceline,
        )
    return str(ref.get("link"))


def _parse_joint(ctx: _Ctx, el: _El) -> UrdfJoint:
    name = _name(ctx, el, "joint")
    element = f"joint {name!r}"
    line = el.sourceline
    jtype = el.get("type")
    if jtype is None:
        raise ctx.fail(f"no type attribute; valid types: {', '.join(JOINT_TYPES)}", element, line)
    if jtype not in JOINT_TYPES:
        raise ctx.fail(
            f"unknown joint type {jtype!r}; valid types: {', '.join(JOINT_TYPES)}", element, line
        )
    parent = _link_ref(ctx, el, "parent", element)
    child = _link_ref(ctx, el, "child", element)
    origin = _first(el, "origin")
    xyz = _vec3(ctx, origin, "xyz", element, (0.0, 0.0, 0.0))
    rpy = _vec3(ctx, origin, "rpy", element, (0.0, 0.0, 0.0))
    axis_el = _first(el, "axis")
    axis = _vec3(ctx, axis_el, "xyz", element, (1.0, 0.0, 0.0))
    if jtype in AXIS_JOINT_TYPES and not any(axis):
        raise ctx.fail(
            f'<axis xyz="0 0 0"> is zero; a {jtype} joint needs a non-zero axis, e.g. "0 0 1"',
            element,
            axis_el.sourceline if axis_el is not None else line,
        )
    lower = upper = effort = velocity = None
    limit = _first(el, "limit")
    if limit is None and jtype in LIMITED_JOINT_TYPES:
        raise ctx.fail(
            f'a {jtype} joint needs <limit lower="..." upper="..." effort="..." '
            'velocity="..."/> (URDF spec; use type="continuous" for an unlimited '
            "revolute joint)",
            element,
            line,
        )
    if limit is not None:
        effort = _required_number(ctx, limit, "effort", element)
        velocity = _required_number(ctx, limit, "velocity", element)
        for attr, value in (("effort", effort), ("velocity", velocity)):
            if value < 0:
                raise ctx.fail(
                    f"<limit> {attr}={value:g} is negative; it must be >= 0",
                    element,
                    limit.sourceline,
                )
        lo = _attr_number(ctx, limit, "lower", element, default=0.0) or 0.0
        hi = _attr_number(ctx, limit, "upper", element, default=0.0) or 0.0
        if jtype in LIMITED_JOINT_TYPES:
            if lo > hi:
                raise ctx.fail(
                    f"<limit> lower={lo:g} > upper={hi:g}; it needs lower <= upper",
                    element,
                    limit.sourceline,
                )
            lower, upper = lo, hi
            if lo == hi:
                ctx.warn(
                    f"{jtype} joint with lower == upper == {lo:g}: it cannot move",
                    element,
                    limit.sourceline,
                )
    dynamics = _first(el, "dynamics")
    if dynamics is not None:
        if dynamics.get("damping") is None and dynamics.get("friction") is None:
            raise ctx.fail(
                '<dynamics> has neither damping nor friction; give damping="..." and/or '
                'friction="..." or remove it',
                element,
                dynamics.sourceline,
            )
        for attr in ("damping", "friction"):
            _attr_number(ctx, dynamics, attr, element, default=0.0)
    safety = _first(el, "safety_controller")
    if safety is not None:
        _required_number(ctx, safety, "k_velocity", element)
        for attr in ("soft_lower_limit", "soft_upper_limit", "k_position"):
            _attr_number(ctx, safety, attr, element, default=0.0)
    calibration = _first(el, "calibration")
    if calibration is not None:
        for attr in ("rising", "falling", "reference_position"):
            _attr_number(ctx, calibration, attr, element, default=0.0)
    mimic_el = _first(el, "mimic")
    mimic = None
    if mimic_el is not None:
        mimic = (mimic_el.get("joint") or "").strip() or None
        if mimic is None:
            raise ctx.fail(
                '<mimic> has no joint attribute; it needs <mimic joint="<joint name>"/>',
                element,
                mimic_el.sourceline,
            )
        for attr in ("multiplier", "offset"):
            _attr_number(ctx, mimic_el, attr, element, default=0.0)
    return UrdfJoint(
        name=name,
        type=jtype,
        parent=parent,
        child=child,
        axis=axis,
        origin_xyz=xyz,
        origin_rpy=rpy,
        lower=lower,
        upper=upper,
        effort=effort,
        velocity=velocity,
        mimic=mimic,
        line=line,
    )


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
    """
    ctx = _Ctx(source)
    if isinstance(xml, bytes):
        xml = _decode(xml, source)
    if not isinstance(xml, str):
        raise ctx.fail(f"expected URDF text (str or bytes), got {type(xml).__name__}")
    root = parse_xml_safely(xml, source, "URDF")
    root_tag = _tag(root)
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
    materials: dict[str, int | None] = {}
    for material in xml_children(root, "material"):
        name = _check_material(ctx, material, "material", need_name=True)
        if name in materials:
            raise ctx.fail(
                f"duplicate material name (first defined on line {materials[name]}); "
                "material names must be unique",
                f"material {name!r}",
                material.sourceline,
            )
        materials[name] = material.sourceline

    links: dict[str, UrdfLink] = {}
    problems: list[str] = []
    problem_links: list[str] = []
    for el in xml_children(root, "link"):
        link, problem = _parse_link(ctx, el)
        if link.name in links:
            first = links[link.name].line
            raise ctx.fail(
                f"duplicate link name (first defined on line {first}); link names must be unique",
                f"link {link.name!r}",
                link.line,
            )
        links[link.name] = link
        if problem is not None:
            problems.append(problem)
            problem_links.append(link.name)
    if not links:
        raise ctx.fail(
            "no <link> elements; a URDF needs at least one link", "robot", root.sourceline
        )

    joints: dict[str, UrdfJoint] = {}
    for el in xml_children(root, "joint"):
        joint = _parse_joint(ctx, el)
        if joint.name in joints:
            first = joints[joint.name].line
            raise ctx.fail(
                f"duplicate joint name (first defined on line {first}); joint names must be unique",
                f"joint {joint.name!r}",
                joint.line,
            )
        joints[joint.name] = joint

    _check_tree(ctx, links, joints)
    root_link = _root_link(ctx, links, joints, root.sourceline)
    _check_reachable(ctx, links, joints, root_link)

    for joint in joints.values():
        if joint.mimic is None:
            continue
        if joint.mimic == joint.name:
            raise ctx.fail(
                "<mimic> names the joint itself; it must name another joint",
                f"joint {joint.name!r}",
                joint.line,
            )
        if joint.mimic not in joints:
            raise ctx.fail(
                f"<mimic> names joint {joint.mimic!r}, which does not exist; joints: "
                + _short_list(joints),
                f"joint {joint.name!r}",
                joint.line,
            )

    return UrdfInfo(
        name=robot_name,
        source=source,
        root=root_link,
        links=MappingProxyType(links),
        joints=MappingProxyType(joints),
        dynamics_problems=tuple(problems),
        warnings=tuple(ctx.warnings),
        _problem_links=tuple(problem_links),
    )


def _short_list(names: Iterable[str], limit: int = 20) -> str:
    names = list(names)
    text = ", ".join(names[:limit])
    if len(names) > limit:
        text += f", ... ({len(names) - limit} more)"
    return text


def _check_tree(ctx: _Ctx, links: Mapping[str, UrdfLink], joints: Mapping[str, UrdfJoint]) -> None:
    parent_of: dict[str, UrdfJoint] = {}
    for joint in joints.values():
        element = f"joint {joint.name!r}"
        for which, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise ctx.fail(
                    f"{which} link {link!r} does not exist; links: {_short_list(links)}",
                    element,
                    joint.line,
                )
        if joint.parent == joint.child:
            raise ctx.fail(
                f"parent and child are the same link {joint.child!r}; a joint connects two "
                "different links",
                element,
                joint.line,
            )
        if joint.child in parent_of:
            other = parent_of[joint.child]
            raise ctx.fail(
                f"link {joint.child!r} is already the child of joint {other.name!r} "
                f"(line {other.line}); a link can be the child of only one joint",
                element,
                joint.line,
            )
        parent_of[joint.child] = joint


def _root_link(
    ctx: _Ctx, links: Mapping[str, UrdfLink], joints: Mapping[str, UrdfJoint], line: int | None
) -> str:
    children = {j.child for j in joints.values()}
    roots = [name for name in links if name not in children]
    if len(roots) == 1:
        return roots[0]
    if not roots:
        cycle = _find_cycle(joints, next(iter(links)))
        raise ctx.fail(
            "no root link: every link is the child of a joint, so the joints form a cycle "
            f"({' -> '.join(cycle)}); exactly one link must be the child of no joint",
            f"joint {cycle[0]!r}",
            joints[cycle[0]].line,
        )
    raise ctx.fail(
        f"{len(roots)} root links ({_short_list(roots)}); a URDF needs exactly one link that "
        "is the child of no joint — connect the others with joints",
        "robot",
        line,
    )


def _find_cycle(joints: Mapping[str, UrdfJoint], start: str) -> list[str]:
    """Joint names of a cycle reached by walking parents up from ``start``."""
    by_child = {j.child: j for j in joints.values()}
    seen: dict[str, int] = {}
    path: list[str] = []
    link = start
    while link in by_child and link not in seen:
        seen[link] = len(path)
        joint = by_child[link]
        path.append(joint.name)
        link = joint.parent
    cycle = path[seen[link] :] if link in seen else path
    return list(reversed(cycle))


def _check_reachable(
    ctx: _Ctx, links: Mapping[str, UrdfLink], joints: Mapping[str, UrdfJoint], root: str
) -> None:
    child_map: dict[str, list[str]] = {}
    for joint in joints.values():
        child_map.setdefault(joint.parent, []).append(joint.child)
    reached = {root}
    stack = [root]
    while stack:
        for child in child_map.get(stack.pop(), ()):
            if child not in reached:
                reached.add(child)
                stack.append(child)
    for name in links:
        if name not in reached:
            cycle = _find_cycle(joints, name)
            raise ctx.fail(
                f"the joints {' -> '.join(cycle)} form a cycle not connected to the root link "
                f"{root!r}; a URDF must be a tree",
                f"joint {cycle[0]!r}",
                joints[cycle[0]].line,
            )


def check_dynamics(
    info: UrdfInfo, links: Iterable[str] | None = None, *, joints: Iterable[str] | None = None
) -> None:
    """Raise if the mass properties needed for dynamic indices are not physical.

    Args:
        info: A checked URDF.
        links: Link names whose inertials must be physical (e.g. the arm's links); default:
            every link. Links without ``<inertial>``, or with mass 0 and a zero inertia, are
            massless and not problems by themselves.
        joints: Optional joint names (e.g. the arm's joints): each must move some mass, i.e.
            the links below it must not all be massless, else the joint-space inertia matrix
            has a zero row and column.

    Raises:
        DynamicsUnavailableError: Naming the first bad link in document order and why
            (negative mass, mass 0 with non-zero inertia, negative principal moment, triangle
            inequality violated), or the first joint that moves no mass.
        UnknownFrameError: A name in ``links`` is not a link of ``info``.
        UnknownJointError: A name in ``joints`` is not a joint of ``info``.
    """
    if links is None:
        wanted = set(info.links)
    else:
        wanted = set()
        for name in links:
            if name not in info.links:
                raise UnknownFrameError(name, info.links)
            wanted.add(name)
    for name, problem in zip(info._problem_links, info.dynamics_problems, strict=True):
        if name in wanted:
            raise DynamicsUnavailableError(
                f"{info.source}: dynamic indices are unavailable: {problem}"
            )
    for joint_name in joints or ():
        if joint_name not in info.joints:
            raise UnknownJointError(joint_name, info.joints, what="joint")
        joint = info.joints[joint_name]
        below = info.subtree_links(joint.child)
        if not any((info.links[n].mass or 0.0) > 0.0 for n in below):
            raise DynamicsUnavailableError(
                f"{info.source}: dynamic indices are unavailable: joint {joint_name!r}"
                f"{f' (line {joint.line})' if joint.line is not None else ''} moves no mass "
                f"(links {', '.join(below)} are massless); give them <inertial> with mass > 0"
            )
