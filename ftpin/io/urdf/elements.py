"""Parsing one URDF element at a time: ``<link>`` and ``<joint>`` into :class:`UrdfLink` and
:class:`UrdfJoint`, with their origins, axes, limits, geometry, materials and inertials.

Every number is a strict finite decimal (:func:`ftpin.io.xml.parse_number`); every error is a
:class:`ftpin.errors.UrdfError` naming the element, its line and what would be valid.
"""

from __future__ import annotations

from ftpin.io.urdf.dynamics import inertia_problem
from ftpin.io.urdf.model import (
    AXIS_JOINT_TYPES,
    JOINT_TYPES,
    LIMITED_JOINT_TYPES,
    UrdfJoint,
    UrdfLink,
    Vec3,
)
from ftpin.io.xml import Element, XmlContext, first_child, parse_number, tag_name, xml_children

__all__ = [
    "INERTIA_KEYS",
    "attr_number",
    "check_geometry",
    "check_material",
    "element_name",
    "origin",
    "parse_joint",
    "parse_link",
    "required_number",
    "vec3",
]

#: The attributes of ``<inertia>``, all required by urdfdom.
INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_ZERO: Vec3 = (0.0, 0.0, 0.0)


def attr_number(
    ctx: XmlContext,
    el: Element,
    attr: str,
    element: str,
    default: float | None = None,
    required: bool = False,
) -> float | None:
    """The number in attribute ``attr`` of ``el``, or ``default`` when it is absent.

    Args:
        ctx: The document's error context.
        el: The element holding the attribute.
        attr: The attribute name.
        element: The URDF element at fault in messages, e.g. ``"joint 'j1'"``.
        default: The value of an absent attribute.
        required: Raise when the attribute is absent.

    Raises:
        UrdfError: Absent and required, or not a finite decimal number.
    """
    raw = el.get(attr)
    tag = tag_name(el)
    if raw is None:
        if required:
            raise ctx.fail(
                f'<{tag}> has no {attr} attribute; it needs {attr}="<finite number>"',
                element,
                el.sourceline,
            )
        return default
    return parse_number(ctx, raw, element, f"<{tag}> {attr}", el.sourceline, "a finite number")


def required_number(ctx: XmlContext, el: Element, attr: str, element: str) -> float:
    """The number in the required attribute ``attr`` of ``el`` (see :func:`attr_number`)."""
    value = attr_number(ctx, el, attr, element, required=True)
    return 0.0 if value is None else value


def vec3(ctx: XmlContext, el: Element | None, attr: str, element: str, default: Vec3) -> Vec3:
    """The 3-vector in attribute ``attr`` of ``el`` (``default`` when ``el`` or it is absent).

    Raises:
        UrdfError: Not exactly 3 finite decimal numbers separated by spaces.
    """
    if el is None:
        return default
    raw = el.get(attr)
    if raw is None:
        return default
    tag = tag_name(el)
    parts = raw.split()
    if len(parts) != 3:
        raise ctx.fail(
            f"<{tag}> {attr}={raw!r} has {len(parts)} components; it needs 3 finite numbers "
            'separated by spaces, e.g. "0 0 1"',
            element,
            el.sourceline,
        )
    x, y, z = (
        parse_number(ctx, p, element, f"<{tag}> {attr}", el.sourceline, "3 finite numbers")
        for p in parts
    )
    return (x, y, z)


def origin(ctx: XmlContext, el: Element | None, element: str) -> tuple[Vec3, Vec3]:
    """``(xyz, rpy)`` of an ``<origin>`` [m, rad], zeros where it or they are absent."""
    return vec3(ctx, el, "xyz", element, _ZERO), vec3(ctx, el, "rpy", element, _ZERO)


def element_name(ctx: XmlContext, el: Element, kind: str) -> str:
    """The ``name`` of a ``<link>``/``<joint>`` (``kind``).

    Raises:
        UrdfError: The name is missing or blank (the element is named by its position).
    """
    name = el.get("name")
    if name is None or not name.strip():
        raise ctx.fail(
            f'<{kind}> without a name; every {kind} needs name="..."',
            f"{kind} #{_index_of(el, kind)}",
            el.sourceline,
        )
    return name


def _index_of(el: Element, kind: str) -> int:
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


def check_geometry(ctx: XmlContext, holder: Element, element: str) -> str | None:
    """Check a ``<visual>``/``<collision>``; return its mesh filename, if any."""
    kind = tag_name(holder)
    geometry = first_child(holder, "geometry")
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
    shape_tag = tag_name(shape)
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
        vec3(ctx, shape, "size", element, _ZERO)
    elif shape_tag == "mesh":
        vec3(ctx, shape, "scale", element, (1.0, 1.0, 1.0))  # when given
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
            attr_number(ctx, shape, attr, element, required=True)
    return None


def check_material(ctx: XmlContext, el: Element, element: str, *, need_name: bool) -> str:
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
            parse_number(ctx, part, element, "<color> rgba", color.sourceline, "numbers in [0, 1]")
    return name


def parse_link(ctx: XmlContext, el: Element) -> tuple[UrdfLink, str | None]:
    """Check one ``<link>``; return it and its dynamics problem (``None`` when physical).

    Raises:
        UrdfError: A malformed inertial, origin, geometry or material.
    """
    name = element_name(ctx, el, "link")
    element = f"link {name!r}"
    line = el.sourceline
    mass = inertia = com = None
    problem: str | None = None
    inertial = first_child(el, "inertial")
    if inertial is not None:
        com, _ = origin(ctx, first_child(inertial, "origin"), element)
        mass_el = first_child(inertial, "mass")
        if mass_el is None:
            raise ctx.fail(
                '<inertial> has no <mass>; it needs <mass value="..."> [kg]',
                element,
                inertial.sourceline,
            )
        mass = required_number(ctx, mass_el, "value", element)
        inertia_el = first_child(inertial, "inertia")
        if inertia_el is None:
            raise ctx.fail(
                "<inertial> has no <inertia>; it needs <inertia "
                + " ".join(f'{k}="..."' for k in INERTIA_KEYS)
                + "/> [kg m^2]",
                element,
                inertial.sourceline,
            )
        ixx, ixy, ixz, iyy, iyz, izz = (
            required_number(ctx, inertia_el, k, element) for k in INERTIA_KEYS
        )
        inertia = ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))
        reason = inertia_problem(mass, inertia)
        if reason is not None:
            where = f" (line {line})" if line is not None else ""
            problem = f"{element}{where}: {reason}"
    meshes: list[str] = []
    visual_meshes: list[str] = []
    for kind in ("visual", "collision"):
        for holder in xml_children(el, kind):
            for placement in xml_children(holder, "origin"):
                origin(ctx, placement, element)
            filename = check_geometry(ctx, holder, element)
            if kind == "visual":
                for material in xml_children(holder, "material"):
                    if not check_material(ctx, material, element, need_name=False):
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


def _link_ref(ctx: XmlContext, el: Element, which: str, element: str) -> str:
    ref = first_child(el, which)
    if ref is None or not (ref.get("link") or "").strip():
        raise ctx.fail(
            f'no <{which} link="..."/>; every joint needs a {which} link',
            element,
            (ref if ref is not None else el).sourceline,
        )
    return str(ref.get("link"))


def _parse_limit(
    ctx: XmlContext, el: Element, jtype: str, element: str
) -> tuple[float | None, float | None, float | None, float | None]:
    """``(lower, upper, effort, velocity)`` of a joint's ``<limit>`` [rad or m, N m or N,
    rad/s or m/s]; the position limits are ``None`` unless the joint is revolute/prismatic."""
    lower = upper = effort = velocity = None
    line = el.sourceline
    limit = first_child(el, "limit")
    if limit is None and jtype in LIMITED_JOINT_TYPES:
        raise ctx.fail(
            f'a {jtype} joint needs <limit lower="..." upper="..." effort="..." '
            'velocity="..."/> (URDF spec; use type="continuous" for an unlimited '
            "revolute joint)",
            element,
            line,
        )
    if limit is not None:
        effort = required_number(ctx, limit, "effort", element)
        velocity = required_number(ctx, limit, "velocity", element)
        for attr, value in (("effort", effort), ("velocity", velocity)):
            if value < 0:
                raise ctx.fail(
                    f"<limit> {attr}={value:g} is negative; it must be >= 0",
                    element,
                    limit.sourceline,
                )
        lo = attr_number(ctx, limit, "lower", element, default=0.0) or 0.0
        hi = attr_number(ctx, limit, "upper", element, default=0.0) or 0.0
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
    return lower, upper, effort, velocity


#: The optional children of ``<joint>`` checked for numbers: (required attributes, others).
_JOINT_PARTS = {
    "dynamics": ((), ("damping", "friction")),
    "safety_controller": (("k_velocity",), ("soft_lower_limit", "soft_upper_limit", "k_position")),
    "calibration": ((), ("rising", "falling", "reference_position")),
}


def parse_joint(ctx: XmlContext, el: Element) -> UrdfJoint:
    """Check one ``<joint>`` (type, links, origin, axis, limit, dynamics, mimic); return it.

    Mimic targets and the tree are checked later (:mod:`ftpin.io.urdf.tree`).

    Raises:
        UrdfError: The first problem, naming the joint, the line and what would be valid.
    """
    name = element_name(ctx, el, "joint")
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
    xyz, rpy = origin(ctx, first_child(el, "origin"), element)
    axis_el = first_child(el, "axis")
    axis = vec3(ctx, axis_el, "xyz", element, (1.0, 0.0, 0.0))
    if jtype in AXIS_JOINT_TYPES and not any(axis):
        raise ctx.fail(
            f'<axis xyz="0 0 0"> is zero; a {jtype} joint needs a non-zero axis, e.g. "0 0 1"',
            element,
            axis_el.sourceline if axis_el is not None else line,
        )
    lower, upper, effort, velocity = _parse_limit(ctx, el, jtype, element)
    for tag, (required, optional) in _JOINT_PARTS.items():
        part = first_child(el, tag)
        if part is None:
            continue
        if tag == "dynamics" and part.get("damping") is None and part.get("friction") is None:
            raise ctx.fail(
                '<dynamics> has neither damping nor friction; give damping="..." and/or '
                'friction="..." or remove it',
                element,
                part.sourceline,
            )
        for attr in (*required, *optional):
            attr_number(ctx, part, attr, element, required=attr in required)
    mimic_el = first_child(el, "mimic")
    mimic, rule = None, (1.0, 0.0)
    if mimic_el is not None:
        mimic = (mimic_el.get("joint") or "").strip() or None
        if mimic is None:
            raise ctx.fail(
                '<mimic> has no joint attribute; it needs <mimic joint="<joint name>"/>',
                element,
                mimic_el.sourceline,
            )
        rule = tuple(  # type: ignore[assignment]
            attr_number(ctx, mimic_el, attr, element, default=default)
            for attr, default in (("multiplier", 1.0), ("offset", 0.0))
        )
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
        mimic_multiplier=rule[0],
        mimic_offset=rule[1],
        line=line,
    )
