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
  base · A_1(q) ··· A_n(q) · tool of :mod:`ftpin.dh`;
* visuals a person can read: a cylinder along every joint axis (orange), rods along the axis
  offset d and along the common normal (grey), a box slider for prismatic joints, a pedestal
  at frame 0 and a sphere marker at the tool point (red);
* inertials from the same primitives, made of tubes of a stated material, radius and wall
  (:class:`ftpin.io.urdf.links.LinkTubes`, default aluminium tubes sized to the arm, stated
  in the URDF's comment), or scaled to the table's link masses: sums of solids, so always
  positive definite and satisfying the triangle inequality; ``tool`` is massless;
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
from pathlib import Path
from string import Template
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ftpin.checks import check_robot_name, positive_float
from ftpin.dh import DHTable
from ftpin.errors import DesignError, FtpinError
from ftpin.io.files import check_writable, write_text_atomic
from ftpin.io.urdf.elements import INERTIA_KEYS
from ftpin.io.urdf.links import (
    DEFAULT_DENSITY,
    DEFAULT_MOTOR_MASS,
    LinkTubes,
    Primitive,
    link_primitives,
    mass_properties,
    urdf_origins,
)
from ftpin.tasks import Task

if TYPE_CHECKING:  # importlib.resources.abc is Python >= 3.11; annotations only
    from importlib.abc import Traversable

__all__ = [
    "DEFAULT_DENSITY",
    "DEFAULT_EFFORT",
    "DEFAULT_VELOCITY",
    "TEMPLATE_FILES",
    "from_dh",
    "matrix_to_rpy",
    "output_paths",
    "srdf_from_dh",
    "templates_dir",
    "write",
    "write_documents",
]

FloatArray = NDArray[np.float64]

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


def _origin(T: FloatArray) -> dict[str, str]:
    """The ``xyz`` and ``rpy`` template values of a 4x4 placement."""
    return {"xyz": _vec(T[:3, 3]), "rpy": _vec(matrix_to_rpy(T[:3, :3]))}


def _check_inertia(name: str, mass: float, inertia: FloatArray) -> None:
    if not (math.isfinite(mass) and np.all(np.isfinite(inertia))):
        raise DesignError(
            f"{name}: computed mass or inertia overflows float64 (mass {mass} kg); the "
            f"table's lengths, the density or the link radius are too large for an arm"
        )
    ev = np.linalg.eigvalsh(inertia)
    if not (mass > 0 and ev[0] > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-12)):
        raise DesignError(
            f"{name}: computed inertia is not physical (mass {mass}, principal "
            f"moments {ev}); choose a positive density and link radius"
        )


# ---------------------------------------------------------------------- emission
def _visual_xml(tpl: _Templates, p: Primitive) -> str:
    placed = {"name": p.name, "material": p.material, **_origin(np.array(p.pose))}
    if p.shape == "cylinder":
        return tpl.fill(
            "visual_cylinder.xml", radius=_num(p.size[0]), length=_num(p.size[1]), **placed
        )
    if p.shape == "box":
        return tpl.fill("visual_box.xml", size=_vec(np.array(p.size)), **placed)
    return tpl.fill("visual_sphere.xml", radius=_num(p.size[0]), **placed)


def _inertial_xml(
    tpl: _Templates, name: str, prims: list[Primitive], density: float, mass: float | None
) -> str:
    try:
        m, com, inertia = mass_properties(prims, density, mass)
    except OverflowError:  # math.pi * r**2 * length of a huge primitive
        m, com, inertia = math.inf, np.full(3, math.nan), np.full((3, 3), math.nan)
    _check_inertia(name, m, inertia)
    upper = dict(zip(INERTIA_KEYS, map(_num, inertia[np.triu_indices(3)]), strict=True))
    return tpl.fill("inertial.xml", xyz=_vec(com), mass=_num(m), **upper)


def _visuals(tpl: _Templates, prims: list[Primitive]) -> str:
    return "".join(_visual_xml(tpl, p) for p in prims if p.visual)


def _iter_links(tpl: _Templates, table: DHTable, tubes: LinkTubes) -> Iterator[str]:
    base, links, tool = link_primitives(table, tubes=tubes)
    masses = [None] * table.n if table.mass is None else table.mass
    names = [f"link{i + 1}" for i in range(table.n)]
    named = [("base_link", base, None), *zip(names, links, masses, strict=True)]
    for name, prims, mass in named:
        inertial = _inertial_xml(tpl, name, prims, tubes.density, mass)
        yield tpl.fill("link.xml", name=name, visuals=_visuals(tpl, prims), inertial=inertial)
    yield tpl.fill("link.xml", name="tool", visuals=_visuals(tpl, tool), inertial="")


def from_dh(
    table: DHTable,
    *,
    name: str | None = None,
    density: float = DEFAULT_DENSITY,
    link_radius: float | None = None,
    wall: float | None = None,
    motor_mass: float = DEFAULT_MOTOR_MASS,
    effort: float = DEFAULT_EFFORT,
    velocity: float = DEFAULT_VELOCITY,
    templates: str | os.PathLike[str] | None = None,
) -> str:
    """The URDF document of a DH table (see the module docstring for its structure).

    Args:
        table: The arm.
        name: Robot name; default ``table.name``.
        density: Density of the link tubes [kg/m^3] (default aluminium; where the table has
            masses, each link is scaled to its mass).
        link_radius: Outer radius of the link tubes [m]; default
            :data:`~ftpin.io.urdf.links.DEFAULT_RADIUS_FRACTION` of the table's largest length.
        wall: Wall thickness of the tubes [m], 0 < wall <= link_radius (= link_radius: solid
            rods); default :data:`~ftpin.io.urdf.links.DEFAULT_WALL_FRACTION` of the radius.
        motor_mass: Mass of a motor in every joint housing [kg] (default none).
        effort: Joint effort limit [N m or N].
        velocity: Joint velocity limit [rad/s or m/s].
        templates: A folder with the template files instead of the shipped ones.

    Returns:
        The URDF XML text.

    Raises:
        DesignError: Non-positive density, radius, wall, effort or velocity; a negative motor
            mass; a wall thicker than the radius; a bad robot name.
        FtpinError: The template folder is incomplete.
    """
    if not isinstance(table, DHTable):
        raise DesignError(f"from_dh needs a DHTable, got {type(table).__name__}")
    positive_float(effort, "effort")
    positive_float(velocity, "velocity")
    tubes = LinkTubes(density, link_radius, wall, motor_mass)
    robot = check_robot_name(table.name if name is None else name)
    tpl = _Templates(templates_dir(templates))
    origins, tool_origin, _ = urdf_origins(table)
    lower, upper = table.limits()
    joints = []
    for i, t in enumerate(table.joint_types):
        joints.append(
            tpl.fill(
                "joint.xml",
                name=f"joint{i + 1}",
                type="revolute" if t == "R" else "prismatic",
                parent="base_link" if i == 0 else f"link{i}",
                child=f"link{i + 1}",
                lower=_num(lower[i]),
                upper=_num(upper[i]),
                effort=_num(effort),
                velocity=_num(velocity),
                **_origin(origins[i]),
            )
        )
    fixed = {"name": "tool_joint", "parent": f"link{table.n}", "child": "tool"}
    joints.append(tpl.fill("joint_fixed.xml", **fixed, **_origin(tool_origin)))
    materials = "".join(tpl.fill("material.xml", name=k, rgba=v) for k, v in _MATERIALS.items())
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused by the links
        mass_note = tubes.describe(table)
        links = "".join(_iter_links(tpl, table, tubes)).rstrip("\n")
    if table.mass is not None:
        mass_note += "; each link scaled to the table's mass"
    comment = (
        f"Generated by ftpin from a {table.convention} DH table ({table.n} joints "
        f"{table.joint_types}); inertials from the link geometry, {mass_note}; nominal "
        f"configuration in the SRDF group_state 'nominal'.\n" + _comment_safe(str(table))
    )
    return tpl.fill(
        "robot.urdf",
        name=robot,
        comment=comment,
        materials=materials.rstrip("\n"),
        links=links,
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
    robot = check_robot_name(table.name if name is None else name)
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
    output_paths(path, srdf=srdf, force=force)  # before any work
    urdf_xml = from_dh(table, **kwargs)  # type: ignore[arg-type]
    names = {k: kwargs.get(k) for k in ("name", "templates")}
    srdf_xml = srdf_from_dh(table, task=task, **names) if srdf else None  # type: ignore[arg-type]
    return write_documents(path, urdf_xml, srdf_xml, force=force)


def output_paths(
    path: str | os.PathLike[str], *, srdf: bool, force: bool
) -> tuple[Path, Path | None]:
    """The URDF path and ``<stem>.srdf`` (when ``srdf``), both checked for writability.

    Raises:
        OutputExistsError: A file exists and ``force`` is false.
        FtpinError: ``path`` ends in .srdf, or the folder is missing or not writable.
    """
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
    urdf_path, srdf_path = output_paths(path, srdf=srdf_xml is not None, force=force)
    write_text_atomic(urdf_path, urdf_xml, force=force)
    if srdf_path is not None and srdf_xml is not None:
        write_text_atomic(srdf_path, srdf_xml, force=force)
    return urdf_path, srdf_path
