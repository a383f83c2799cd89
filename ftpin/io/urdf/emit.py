"""Emit a DH table as URDF (and SRDF) from the templates in ``urdf_templates/``.

Structure of the emitted robot (n joints):

* links ``base_link``, ``link1`` .. ``linkN``, ``tool``; joints ``joint1`` .. ``jointN``
  (``revolute`` or ``prismatic`` about/along their local z) and the fixed ``tool_joint``;
* ``base_link`` is the world (design) frame: the table's ``base`` transform is written into
  ``joint1``'s origin, so Pinocchio's ``LOCAL_WORLD_ALIGNED`` Jacobian of frame ``tool`` at the
  nominal configuration equals ``table.jacobian()`` (for a synthesised table: the design
  Jacobian itself);
* link i's frame lies on joint axis i at the foot of the common normal to the next axis,
  x along that normal. With B the base (modified DH: base · Rx(alpha_0) Tx(a_0)) and
  N_i = Tx(a) Rx(alpha) the normal after joint i (standard: row i; modified: row i+1;
  the last: identity), the joint origins are ``B · P_1``, ``N_{i-1} · P_i`` and the tool
  origin ``N_n · tool``, where P_i = Rz(offset_i) Tz(d_i) (revolute) or
  Rz(theta_i) Tz(offset_i) (prismatic). The chain is then exactly the DH product
  base · A_1(q) ··· A_n(q) · tool of :mod:`ftpin.design.dh`;
* visuals a person can read: a cylinder along every joint axis (orange), rods along the axis
  offset d and along the common normal (grey), a box slider for prismatic joints, a pedestal
  at frame 0 and a sphere marker at the tool point (red);
* inertials from the same primitives as solid bodies of a stated density (default
  :data:`DEFAULT_DENSITY`), or scaled to the table's link masses: sums of solid primitives,
  so always positive definite and satisfying the triangle inequality; ``tool`` is massless;
* joint limits from the table (default ±pi, prismatic ±max(1, 2|q_nominal|) m);
* the SRDF has group ``arm`` (chain base_link -> tool), end effector ``tool`` and the
  ``group_state`` ``nominal`` holding the table's nominal joint values.

Numbers are written with Python's shortest round-trip ``repr``, so nothing is lost.
"""

from __future__ import annotations

import importlib.resources
import math
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from string import Template
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ftpin.design.dh import DHTable, rot_x, rot_z, trans_x, trans_z
from ftpin.errors import DesignError, FtpinError
from ftpin.io.files import check_writable, write_text_atomic
from ftpin.tasks import Task

if TYPE_CHECKING:  # importlib.resources.abc is Python >= 3.11; annotations only
    from importlib.abc import Traversable

__all__ = [
    "DEFAULT_DENSITY",
    "DEFAULT_EFFORT",
    "DEFAULT_VELOCITY",
    "TEMPLATE_FILES",
    "Primitive",
    "from_dh",
    "link_primitives",
    "matrix_to_rpy",
    "srdf_from_dh",
    "templates_dir",
    "urdf_origins",
    "write",
    "write_documents",
]

FloatArray = NDArray[np.float64]

DEFAULT_DENSITY: float = 1000.0
"""Density [kg/m^3] of the link primitives when the table has no masses (water)."""

DEFAULT_EFFORT: float = 100.0
"""Joint effort limit written to the URDF [N m or N]."""

DEFAULT_VELOCITY: float = 2.0
"""Joint velocity limit written to the URDF [rad/s or m/s]."""

TEMPLATE_FILES: tuple[str, ...] = (
    "robot.urdf",
    "material.xml",
    "link.xml",
    "visual_cylinder.xml",
    "visual_box.xml",
    "visual_sphere.xml",
    "inertial.xml",
    "joint.xml",
    "joint_fixed.xml",
    "robot.srdf",
    "srdf_joint_value.xml",
)
"""Files the emitter reads from the template folder."""

_MATERIALS = {
    "ftpin_joint": "0.95 0.55 0.1 1",
    "ftpin_link": "0.6 0.62 0.66 1",
    "ftpin_base": "0.25 0.27 0.3 1",
    "ftpin_tool": "0.85 0.1 0.1 1",
    "ftpin_axis": "0.45 0.25 0.05 1",
}


# ---------------------------------------------------------------------- templates
def templates_dir(templates: str | os.PathLike[str] | None = None) -> Traversable:
    """The folder holding the URDF templates.

    Order: ``templates`` if given; the installed package data ``ftpin.urdf_templates``
    (wheel or editable install); the ``urdf_templates/`` folder of a source checkout.

    Raises:
        FtpinError: The folder (or one of :data:`TEMPLATE_FILES`) is missing.
    """
    if templates is not None:
        folder: Traversable = Path(templates)
    else:
        try:
            folder = importlib.resources.files("ftpin.urdf_templates")
        except ModuleNotFoundError:
            folder = Path(__file__).resolve().parents[3] / "urdf_templates"
    missing = [f for f in TEMPLATE_FILES if not folder.joinpath(f).is_file()]
    if missing:
        raise FtpinError(
            f"URDF template folder {folder} lacks {', '.join(missing)}; "
            f"it needs {', '.join(TEMPLATE_FILES)}"
        )
    return folder


class _Templates:
    def __init__(self, folder: Traversable) -> None:
        self._t = {
            f: Template(folder.joinpath(f).read_text(encoding="utf-8")) for f in TEMPLATE_FILES
        }

    def fill(self, template: str, /, **values: object) -> str:
        try:
            return self._t[template].substitute(**values)
        except (KeyError, ValueError) as exc:
            raise FtpinError(
                f"URDF template {template} has a placeholder this ftpin does not fill: {exc}"
            ) from None


# ---------------------------------------------------------------------- numbers
def _is_real(value: object) -> bool:
    """A real number (bool excluded), i.e. something ``math.isfinite`` accepts."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _num(x: float) -> str:
    x = float(x)
    if abs(x) < 1e-15:
        return "0"
    return repr(x)


def _comment_safe(text: str) -> str:
    """Text that can sit inside an XML comment (no "--")."""
    while "--" in text:
        text = text.replace("--", "- -")
    return text


def _vec(v: FloatArray) -> str:
    return " ".join(_num(x) for x in v)


def matrix_to_rpy(R: FloatArray) -> FloatArray:
    """URDF roll-pitch-yaw of a rotation matrix: R = Rz(yaw) Ry(pitch) Rx(roll) [rad].

    Pitch and yaw come from the first column; roll from the residual Ry^T Rz^T R, which keeps
    the product accurate to round-off even near pitch = ±90 deg (gimbal lock).
    """
    R = np.asarray(R, dtype=float)
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if math.hypot(R[0, 0], R[1, 0]) < 1e-12:
        yaw = 0.0
    else:
        yaw = math.atan2(R[1, 0], R[0, 0])
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    Ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    M = Ry.T @ Rz.T @ R
    roll = math.atan2(M[2, 1], M[1, 1])
    return np.array([roll, pitch, yaw])


def _origin(T: FloatArray) -> tuple[str, str]:
    return _vec(T[:3, 3]), _vec(matrix_to_rpy(T[:3, :3]))


# ---------------------------------------------------------------------- kinematic split
def urdf_origins(table: DHTable) -> tuple[list[FloatArray], FloatArray, list[FloatArray]]:
    """The fixed transforms of the emitted chain (see the module docstring).

    Returns:
        ``(joint_origins, tool_origin, normals)``: n 4x4 joint origins (parent link frame ->
        joint frame at q = 0), the tool joint origin (link n -> tool), and the n outgoing
        transforms N_i (link i frame -> start of the next joint's P, the last including
        the tool).
    """
    n = table.n
    al, a = table.alpha, table.a
    base = table.base_matrix
    if table.convention == "modified":
        base = base @ rot_x(al[0]) @ trans_x(a[0])
        normals = [rot_x(al[i + 1]) @ trans_x(a[i + 1]) for i in range(n - 1)] + [np.eye(4)]
    else:
        normals = [trans_x(a[i]) @ rot_x(al[i]) for i in range(n)]
    pre = []
    for i, t in enumerate(table.joint_types):
        if t == "R":
            pre.append(rot_z(table.offset[i]) @ trans_z(table.d[i]))
        else:
            pre.append(rot_z(table.theta[i]) @ trans_z(table.offset[i]))
    origins = [base @ pre[0]] + [normals[i - 1] @ pre[i] for i in range(1, n)]
    tool = normals[-1] @ table.tool_matrix
    outgoing = [*normals[:-1], tool]
    return origins, tool, outgoing


# ---------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class Primitive:
    """A solid primitive of a link, in the link frame.

    Attributes:
        shape: ``"cylinder"`` (along its local z), ``"box"`` or ``"sphere"``.
        size: cylinder (radius, length); box (x, y, z); sphere (radius,) [m].
        pose: 4x4 pose in the link frame, as row tuples.
        material: Material name.
        name: Visual name.
        solid: Part of the link's mass (False: a visual-only indicator, e.g. the axis line).
    """

    shape: str
    size: tuple[float, ...]
    pose: tuple[tuple[float, ...], ...]
    material: str
    name: str
    solid: bool = True

    @property
    def volume(self) -> float:
        """Volume [m^3]."""
        if self.shape == "cylinder":
            return math.pi * self.size[0] ** 2 * self.size[1]
        if self.shape == "box":
            return self.size[0] * self.size[1] * self.size[2]
        return 4.0 / 3.0 * math.pi * self.size[0] ** 3

    def inertia_per_mass(self) -> FloatArray:
        """(3, 3) rotational inertia per unit mass about the centre, link axes [m^2]."""
        if self.shape == "cylinder":
            r, h = self.size
            local = np.diag([(3 * r * r + h * h) / 12, (3 * r * r + h * h) / 12, r * r / 2])
        elif self.shape == "box":
            x, y, z = self.size
            local = np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) / 12
        else:
            local = np.eye(3) * 0.4 * self.size[0] ** 2
        R = np.array(self.pose)[:3, :3]
        return R @ local @ R.T


def _pose(R: FloatArray, p: FloatArray) -> tuple[tuple[float, ...], ...]:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return tuple(tuple(float(x) for x in row) for row in T)


def _frame_along(v: FloatArray) -> FloatArray:
    """A rotation whose z axis is along v (unit)."""
    z = v / np.linalg.norm(v)
    k = int(np.argmin(np.abs(z)))
    e = np.zeros(3)
    e[k] = 1.0
    x = np.cross(e, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _scale(table: DHTable, outgoing: list[FloatArray]) -> float:
    lengths = [abs(x) for x in table.d] + [float(np.linalg.norm(T[:3, 3])) for T in outgoing]
    s = max(lengths, default=0.0)
    return s if s > 1e-6 else 0.5


def link_primitives(
    table: DHTable, *, link_radius: float | None = None
) -> tuple[list[Primitive], list[list[Primitive]], list[Primitive]]:
    """Visual (and inertial) primitives of base_link, link1..n and tool.

    Link i: a joint cylinder along z at the link origin (radius 1.5 r, length 4 r), a thin
    visual-only line along the joint axis (radius r/4, length 8 r, so intersecting axes of a
    wrist stay distinguishable), a rod along the axis offset from z = -d_i to 0 (a box slider
    of length max(|d_i|, 4 r) for a prismatic joint) and a rod from the origin to the next
    joint (the common normal, or the tool point for the last link). The base has a pedestal
    under joint 1. r = ``link_radius``, default 4 % of the largest length in the table
    (0.02 m when all are zero).

    Returns:
        (base primitives, per-link primitives, tool primitives).
    """
    _, _, outgoing = urdf_origins(table)
    r = link_radius if link_radius is not None else 0.04 * _scale(table, outgoing)
    if not (_is_real(r) and math.isfinite(r) and r > 0):
        raise DesignError(f"link_radius must be a positive length [m], got {link_radius!r}")
    eye = np.eye(3)
    T0 = table.base_matrix
    base = [
        Primitive(
            "cylinder",
            (3 * r, r),
            _pose(T0[:3, :3], T0[:3, 3] - T0[:3, 2] * (2.5 * r)),
            "ftpin_base",
            "pedestal",
        )
    ]
    if table.convention == "modified":
        start = T0[:3, 3]
        seg = (T0 @ rot_x(table.alpha[0]) @ trans_x(table.a[0]))[:3, 3] - start
        if np.linalg.norm(seg) > 1e-9:
            base.append(
                Primitive(
                    "cylinder",
                    (r, float(np.linalg.norm(seg))),
                    _pose(_frame_along(seg), start + seg / 2),
                    "ftpin_link",
                    "normal0",
                )
            )
    links: list[list[Primitive]] = []
    for i, t in enumerate(table.joint_types):
        prims = [
            Primitive(
                "cylinder",
                (1.5 * r, 4 * r),
                _pose(eye, np.zeros(3)),
                "ftpin_joint",
                f"joint{i + 1}_motor",
            ),
            Primitive(
                "cylinder",
                (0.25 * r, 8 * r),
                _pose(eye, np.zeros(3)),
                "ftpin_axis",
                f"joint{i + 1}_axis",
                solid=False,
            ),
        ]
        d = table.d[i]
        if t == "R":
            if abs(d) > 1e-9:
                prims.append(
                    Primitive(
                        "cylinder",
                        (r, abs(d)),
                        _pose(eye, np.array([0, 0, -d / 2])),
                        "ftpin_link",
                        f"link{i + 1}_offset",
                    )
                )
        else:
            length = max(abs(d), 4 * r)
            prims.append(
                Primitive(
                    "box",
                    (1.6 * r, 1.6 * r, length),
                    _pose(eye, np.array([0, 0, -math.copysign(length, d or 1.0) / 2])),
                    "ftpin_link",
                    f"link{i + 1}_slider",
                )
            )
        seg = outgoing[i][:3, 3]
        if np.linalg.norm(seg) > 1e-9:
            prims.append(
                Primitive(
                    "cylinder",
                    (r, float(np.linalg.norm(seg))),
                    _pose(_frame_along(seg), seg / 2),
                    "ftpin_link",
                    f"link{i + 1}_normal",
                )
            )
        links.append(prims)
    tool = [Primitive("sphere", (1.5 * r,), _pose(eye, np.zeros(3)), "ftpin_tool", "tool_marker")]
    return base, links, tool


def _mass_properties(
    prims: list[Primitive], density: float, mass: float | None
) -> tuple[float, FloatArray, FloatArray]:
    """Mass [kg], centre of mass [m] and inertia about it [kg m^2] of solid primitives."""
    prims = [p for p in prims if p.solid]
    masses = np.array([density * p.volume for p in prims])
    total = float(masses.sum())
    centres = np.array([np.array(p.pose)[:3, 3] for p in prims])
    com = (masses[:, None] * centres).sum(axis=0) / total
    inertia = np.zeros((3, 3))
    for mk, p, c in zip(masses, prims, centres, strict=True):
        r = c - com
        inertia += mk * (p.inertia_per_mass() + (r @ r) * np.eye(3) - np.outer(r, r))
    if mass is not None:
        inertia *= mass / total
        total = mass
    inertia = 0.5 * (inertia + inertia.T)
    return total, com, inertia


def _check_inertia(name: str, mass: float, inertia: FloatArray) -> None:
    ev = np.linalg.eigvalsh(inertia)
    if not (mass > 0 and ev[0] > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-12)):
        raise DesignError(
            f"{name}: computed inertia is not physical (mass {mass}, principal "
            f"moments {ev}); choose a positive density and link radius"
        )


# ---------------------------------------------------------------------- emission
def _visual_xml(tpl: _Templates, p: Primitive) -> str:
    xyz, rpy = _origin(np.array(p.pose))
    if p.shape == "cylinder":
        return tpl.fill(
            "visual_cylinder.xml",
            name=p.name,
            xyz=xyz,
            rpy=rpy,
            radius=_num(p.size[0]),
            length=_num(p.size[1]),
            material=p.material,
        )
    if p.shape == "box":
        return tpl.fill(
            "visual_box.xml",
            name=p.name,
            xyz=xyz,
            rpy=rpy,
            size=_vec(np.array(p.size)),
            material=p.material,
        )
    return tpl.fill(
        "visual_sphere.xml",
        name=p.name,
        xyz=xyz,
        rpy=rpy,
        radius=_num(p.size[0]),
        material=p.material,
    )


def _inertial_xml(
    tpl: _Templates, name: str, prims: list[Primitive], density: float, mass: float | None
) -> str:
    m, com, inertia = _mass_properties(prims, density, mass)
    _check_inertia(name, m, inertia)
    return tpl.fill(
        "inertial.xml",
        xyz=_vec(com),
        mass=_num(m),
        ixx=_num(inertia[0, 0]),
        ixy=_num(inertia[0, 1]),
        ixz=_num(inertia[0, 2]),
        iyy=_num(inertia[1, 1]),
        iyz=_num(inertia[1, 2]),
        izz=_num(inertia[2, 2]),
    )


def _iter_links(
    tpl: _Templates, table: DHTable, density: float, link_radius: float | None
) -> Iterator[str]:
    base, links, tool = link_primitives(table, link_radius=link_radius)
    yield tpl.fill(
        "link.xml",
        name="base_link",
        visuals="".join(_visual_xml(tpl, p) for p in base),
        inertial=_inertial_xml(tpl, "base_link", base, density, None),
    )
    for i, prims in enumerate(links):
        mass = table.mass[i] if table.mass is not None else None
        yield tpl.fill(
            "link.xml",
            name=f"link{i + 1}",
            visuals="".join(_visual_xml(tpl, p) for p in prims),
            inertial=_inertial_xml(tpl, f"link{i + 1}", prims, density, mass),
        )
    yield tpl.fill(
        "link.xml", name="tool", visuals="".join(_visual_xml(tpl, p) for p in tool), inertial=""
    )


def _robot_name(table: DHTable, name: str | None) -> str:
    """``name`` (default ``table.name``), checked to be usable as an XML attribute value."""
    robot = table.name if name is None else str(name)
    if not robot or any(c in robot for c in "<>&\"'"):
        raise DesignError(f"robot name {robot!r} must be non-empty and contain none of < > & \" '")
    return robot


def from_dh(
    table: DHTable,
    *,
    name: str | None = None,
    density: float = DEFAULT_DENSITY,
    link_radius: float | None = None,
    effort: float = DEFAULT_EFFORT,
    velocity: float = DEFAULT_VELOCITY,
    templates: str | os.PathLike[str] | None = None,
) -> str:
    """The URDF document of a DH table (see the module docstring for its structure).

    Args:
        table: The arm.
        name: Robot name; default ``table.name``.
        density: Density of the link primitives [kg/m^3] (ignored where the table has masses).
        link_radius: Radius of the link rods [m]; default 4 % of the table's largest length.
        effort: Joint effort limit [N m or N].
        velocity: Joint velocity limit [rad/s or m/s].
        templates: A folder with the template files instead of the shipped ones.

    Returns:
        The URDF XML text.

    Raises:
        DesignError: Non-positive density, radius, effort or velocity; a bad robot name.
        FtpinError: The template folder is incomplete.
    """
    if not isinstance(table, DHTable):
        raise DesignError(f"from_dh needs a DHTable, got {type(table).__name__}")
    for what, value in (("density", density), ("effort", effort), ("velocity", velocity)):
        if not (_is_real(value) and math.isfinite(value) and value > 0):
            raise DesignError(f"{what} must be a positive finite number, got {value!r}")
    robot = _robot_name(table, name)
    tpl = _Templates(templates_dir(templates))
    origins, tool_origin, _ = urdf_origins(table)
    lower, upper = table.limits()
    joints = []
    for i, t in enumerate(table.joint_types):
        xyz, rpy = _origin(origins[i])
        joints.append(
            tpl.fill(
                "joint.xml",
                name=f"joint{i + 1}",
                type="revolute" if t == "R" else "prismatic",
                parent="base_link" if i == 0 else f"link{i}",
                child=f"link{i + 1}",
                xyz=xyz,
                rpy=rpy,
                lower=_num(lower[i]),
                upper=_num(upper[i]),
                effort=_num(effort),
                velocity=_num(velocity),
            )
        )
    xyz, rpy = _origin(tool_origin)
    joints.append(
        tpl.fill(
            "joint_fixed.xml",
            name="tool_joint",
            parent=f"link{table.n}",
            child="tool",
            xyz=xyz,
            rpy=rpy,
        )
    )
    materials = "".join(tpl.fill("material.xml", name=k, rgba=v) for k, v in _MATERIALS.items())
    mass_note = "table masses" if table.mass is not None else f"density {density:g} kg/m^3"
    comment = (
        f"Generated by ftpin from a {table.convention} DH table ({table.n} joints "
        f"{table.joint_types}); inertials from {mass_note}; nominal configuration in "
        f"the SRDF group_state 'nominal'.\n" + _comment_safe(str(table))
    )
    return tpl.fill(
        "robot.urdf",
        name=robot,
        comment=comment,
        materials=materials.rstrip("\n"),
        links="".join(_iter_links(tpl, table, density, link_radius)).rstrip("\n"),
        joints="".join(joints).rstrip("\n"),
    )


def srdf_from_dh(
    table: DHTable,
    *,
    name: str | None = None,
    templates: str | os.PathLike[str] | None = None,
    task: str | Sequence[str] | Task | None = None,
) -> str:
    """The SRDF of an emitted table: group ``arm``, end effector ``tool`` and the
    ``group_state`` ``nominal`` with ``table.q_nominal`` [rad, m].

    Args:
        table: The arm.
        name: Robot name (default ``table.name``).
        templates: Another templates folder.
        task: The task the design was made for; recorded as ``<ftpin task="vx,vy,..."/>``
            so that :class:`ftpin.Arm` (and ``ftpin analyze``) analyse that task by default.
            SRDF readers ignore the element.
    """
    robot = _robot_name(table, name)
    tpl = _Templates(templates_dir(templates))
    task_element = ""
    if task is not None:
        rows = ",".join(Task.parse(task).rows)
        task_element = f'  <ftpin task="{rows}"/>\n'

    values = "".join(
        tpl.fill("srdf_joint_value.xml", name=f"joint{i + 1}", value=_num(q))
        for i, q in enumerate(table.q_nominal)
    )
    comment = f"Generated by ftpin: nominal configuration of the {table.n}-joint design"
    return tpl.fill(
        "robot.srdf", name=robot, comment=comment, joint_values=values, task_element=task_element
    )


def write(
    table: DHTable,
    path: str | os.PathLike[str],
    *,
    force: bool = False,
    srdf: bool = True,
    task: str | Sequence[str] | Task | None = None,
    **kwargs: object,
) -> tuple[Path, Path | None]:
    """Write ``table`` as URDF to ``path`` and its SRDF next to it (``<stem>.srdf``).

    Both files are checked for writability first and each is written atomically (a failed
    run leaves no partial file and never touches an existing one without ``force``).

    Args:
        table: The arm.
        path: URDF path (``.urdf``).
        force: Overwrite existing files.
        srdf: Also write the SRDF (default True; :class:`ftpin.Arm` reads its ``nominal``).
        task: The design's task, recorded in the SRDF (see :func:`srdf_from_dh`).
        **kwargs: Passed to :func:`from_dh` (``name``, ``density``, ``link_radius``, ...).

    Returns:
        (URDF path, SRDF path or None).

    Raises:
        OutputExistsError: A file exists and ``force`` is false.
        FtpinError: The folder is missing or not writable.
    """
    urdf_path, srdf_path = _output_paths(path, srdf=srdf, force=force)
    name = kwargs.get("name")
    templates = kwargs.get("templates")
    urdf_xml = from_dh(table, **kwargs)  # type: ignore[arg-type]
    srdf_xml = (
        srdf_from_dh(table, name=name, templates=templates, task=task)  # type: ignore[arg-type]
        if srdf_path is not None
        else None
    )
    return write_documents(urdf_path, urdf_xml, srdf_xml, force=force)


def _output_paths(
    path: str | os.PathLike[str], *, srdf: bool, force: bool
) -> tuple[Path, Path | None]:
    """The URDF path and ``<stem>.srdf`` (when ``srdf``), both checked for writability."""
    urdf_path = Path(path)
    if urdf_path.suffix.lower() == ".srdf":
        raise FtpinError(
            f"{urdf_path}: the URDF path must not end in .srdf (the SRDF is written "
            f"next to it as <stem>.srdf)"
        )
    srdf_path = urdf_path.with_suffix(".srdf") if srdf else None
    check_writable(urdf_path, force=force)
    if srdf_path is not None:
        check_writable(srdf_path, force=force)
    return urdf_path, srdf_path


def write_documents(
    path: str | os.PathLike[str],
    urdf_xml: str,
    srdf_xml: str | None = None,
    *,
    force: bool = False,
) -> tuple[Path, Path | None]:
    """Write an already emitted URDF to ``path`` and its SRDF (if given) as ``<stem>.srdf``.

    For callers that need the documents' text as well as the files (e.g. ``ftpin dh
    --json -o``), so the table is emitted once. Both paths are checked first and each
    file is written atomically, as in :func:`write`.

    Returns:
        (URDF path, SRDF path or None).

    Raises:
        OutputExistsError: A file exists and ``force`` is false.
        FtpinError: The folder is missing or not writable, or ``path`` ends in .srdf.
    """
    urdf_path, srdf_path = _output_paths(path, srdf=srdf_xml is not None, force=force)
    write_text_atomic(urdf_path, urdf_xml, force=force)
    if srdf_path is not None and srdf_xml is not None:
        write_text_atomic(srdf_path, srdf_xml, force=force)
    return urdf_path, srdf_path
