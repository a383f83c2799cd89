"""The links of an arm emitted from a DH table: where they sit, their shapes, and their mass.

Every link is built from a few primitives in its own frame (see :func:`link_primitives`): a
joint housing along the joint axis, rods along the axis offset and along the common normal to
the next joint (or to the tool point), a box slider for a prismatic joint. The rods and the
housing are **tubes** of one material (:class:`LinkTubes`: density, outer radius, wall
thickness), so an emitted arm weighs what an arm of its size would: aluminium tubes whose outer
radius is :data:`DEFAULT_RADIUS_FRACTION` of the arm's largest length and whose wall is
:data:`DEFAULT_WALL_FRACTION` of that radius, unless given. A motor of a stated mass may sit in
every joint housing (a solid cylinder filling it).

Mass properties are exact for these solids: a thick-walled cylinder of outer radius R, inner
radius r_i = R - t and length h has volume pi (R^2 - r_i^2) h and, per unit mass, the moments
(R^2 + r_i^2) / 2 about its axis and (3 (R^2 + r_i^2) + h^2) / 12 about a diameter through its
centre; a hollow box is the outer box minus the inner one. A link's inertia about its centre of
mass is the sum over its primitives with the parallel-axis theorem
I = sum_k (I_k + m_k (|c_k|^2 E - c_k c_k^T)), c_k the primitive's centre relative to the
link's centre of mass. Sums of solids are positive definite and satisfy the triangle inequality.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.checks import positive_float
from ftpin.dh import DHTable, rot_x, rot_z, trans_x, trans_z
from ftpin.errors import DesignError

__all__ = [
    "DEFAULT_DENSITY",
    "DEFAULT_MOTOR_MASS",
    "DEFAULT_RADIUS_FRACTION",
    "DEFAULT_WALL_FRACTION",
    "LinkTubes",
    "Primitive",
    "arm_scale",
    "link_primitives",
    "mass_properties",
    "tube_inertia",
    "urdf_origins",
]

FloatArray = NDArray[np.float64]

DEFAULT_DENSITY: float = 2700.0
"""Density of the link tubes [kg/m^3]: aluminium."""

DEFAULT_RADIUS_FRACTION: float = 0.11
"""Default outer radius of the link tubes as a fraction of the arm's largest length [-].

With :data:`DEFAULT_WALL_FRACTION` and aluminium, a design with the Panda's kinematics weighs
11 kg (the Panda: 17 kg with its hand) and its dynamic manipulability at the Panda's reference
posture is 0.92 times the Panda's (tests/test_links.py)."""

DEFAULT_WALL_FRACTION: float = 0.1
"""Default wall thickness of the link tubes as a fraction of their outer radius [-]."""

DEFAULT_MOTOR_MASS: float = 0.0
"""Default motor mass in every joint housing [kg] (none: the tubes alone)."""

SMALLEST_SCALE: float = 0.5
"""Largest length [m] assumed when every length of a table is below 1e-6 m."""


@dataclass(frozen=True)
class LinkTubes:
    """What the emitted links are made of: tubes of one material, and optional motors.

    Attributes:
        density: Density of the tubes [kg/m^3] (default aluminium, 2700).
        radius: Outer radius of the link tubes [m]; None: :data:`DEFAULT_RADIUS_FRACTION` of
            the arm's largest length (:func:`arm_scale`). Joint housings are the tube scaled
            by 1.5 (radius and wall).
        wall: Wall thickness [m], 0 < wall <= radius (wall = radius: solid rods); None:
            :data:`DEFAULT_WALL_FRACTION` of the radius.
        motor_mass: Mass of the motor in every joint housing [kg], >= 0.

    Raises:
        DesignError: A value that is not a positive finite number (motor mass: non-negative),
            or a wall thicker than the radius.
    """

    density: float = DEFAULT_DENSITY
    radius: float | None = None
    wall: float | None = None
    motor_mass: float = DEFAULT_MOTOR_MASS

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "density", positive_float(self.density, "density"))
        if self.radius is not None:
            set_(self, "radius", positive_float(self.radius, "link_radius"))
        if self.wall is not None:
            set_(self, "wall", positive_float(self.wall, "wall"))
        set_(self, "motor_mass", positive_float(self.motor_mass, "motor_mass", zero=True))
        if self.radius is not None and self.wall is not None and self.wall > self.radius:
            raise DesignError(
                f"wall {self.wall} m is thicker than the tube radius {self.radius} m; "
                "need 0 < wall <= radius (wall = radius: solid rods)"
            )

    def dimensions(self, table: DHTable) -> tuple[float, float]:
        """(outer radius [m], wall [m]) of the tubes of ``table``'s links."""
        r = self.radius if self.radius is not None else DEFAULT_RADIUS_FRACTION * arm_scale(table)
        w = self.wall if self.wall is not None else DEFAULT_WALL_FRACTION * r
        if w > r:
            raise DesignError(
                f"wall {w} m is thicker than the tube radius {r} m; need 0 < wall <= radius"
            )
        return r, w

    def describe(self, table: DHTable) -> str:
        """One line stating the material and the tube dimensions used for ``table``."""
        r, w = self.dimensions(table)
        shape = "solid rods" if w >= r else "tubes"
        text = (
            f"links: {shape} of density {self.density:g} kg/m^3, outer radius {r:.4g} m, "
            f"wall {w:.4g} m (joint housings: the tube scaled by 1.5)"
        )
        if self.motor_mass > 0:
            text += f", a {self.motor_mass:g} kg motor in every joint"
        return text

    def to_dict(self, table: DHTable | None = None) -> dict[str, Any]:
        """JSON-ready: density [kg/m^3], radius and wall [m] (resolved for ``table`` when
        given, else None for "from the arm's size"), motor_mass [kg]."""
        r, w = (self.radius, self.wall) if table is None else self.dimensions(table)
        return {"density": self.density, "radius": r, "wall": w, "motor_mass": self.motor_mass}

    def emit_options(self) -> dict[str, Any]:
        """The keyword arguments of :func:`ftpin.io.urdf.emit.from_dh` that build these tubes."""
        return {
            "density": self.density,
            "link_radius": self.radius,
            "wall": self.wall,
            "motor_mass": self.motor_mass,
        }


# ---------------------------------------------------------------------- kinematic split
def urdf_origins(table: DHTable) -> tuple[list[FloatArray], FloatArray, list[FloatArray]]:
    """The fixed transforms of the emitted chain (see :mod:`ftpin.io.urdf.emit`).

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


def arm_scale(table: DHTable) -> float:
    """The arm's largest length [m]: max |d_i| and link-to-next-joint distances (including
    the tool point); :data:`SMALLEST_SCALE` when all are below 1e-6 m."""
    _, _, outgoing = urdf_origins(table)
    lengths = [abs(x) for x in table.d] + [float(np.linalg.norm(T[:3, 3])) for T in outgoing]
    s = max(lengths, default=0.0)
    return s if s > 1e-6 else SMALLEST_SCALE


# ---------------------------------------------------------------------- geometry
def tube_inertia(outer: float, inner: float, length: float) -> FloatArray:
    """(3, 3) inertia per unit mass [m^2] of a thick-walled cylinder about its centre, axis z.

    diag((3 (R^2 + r^2) + h^2) / 12, same, (R^2 + r^2) / 2) with R = ``outer``,
    r = ``inner`` (0: a solid cylinder) and h = ``length``.
    """
    s = outer * outer + inner * inner
    t = (3 * s + length * length) / 12
    return np.diag([t, t, s / 2])


def _box_inertia(x: float, y: float, z: float) -> FloatArray:
    return np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) / 12


@dataclass(frozen=True)
class Primitive:
    """A primitive of a link, in the link frame.

    Attributes:
        shape: ``"cylinder"`` (along its local z), ``"box"`` or ``"sphere"``.
        size: cylinder (radius, length); box (x, y, z); sphere (radius,) [m].
        pose: 4x4 pose in the link frame, as row tuples.
        material: Material name.
        name: Visual name.
        solid: Part of the link's mass (False: a visual-only indicator, e.g. the axis line).
        wall: Wall thickness [m] of a hollow cylinder (inner radius = radius - wall) or box
            (open along z); None: a solid body.
        mass: Fixed mass [kg] (e.g. a motor) instead of density x volume.
        visual: Drawn in the URDF's visuals (False: mass only, e.g. a motor in a housing).
    """

    shape: str
    size: tuple[float, ...]
    pose: tuple[tuple[float, ...], ...]
    material: str
    name: str
    solid: bool = True
    wall: float | None = None
    mass: float | None = None
    visual: bool = True

    def _inner(self) -> tuple[float, ...]:
        """Size of the hollow inside (zeros for a solid body)."""
        w = self.wall
        if self.shape == "cylinder":
            return (0.0 if w is None else max(self.size[0] - w, 0.0), self.size[1])
        if self.shape == "box":
            if w is None:
                return (0.0, 0.0, self.size[2])
            return (max(self.size[0] - 2 * w, 0.0), max(self.size[1] - 2 * w, 0.0), self.size[2])
        return (0.0,)

    @property
    def volume(self) -> float:
        """Volume of material [m^3]."""
        if self.shape == "cylinder":
            ri = self._inner()[0]
            return math.pi * (self.size[0] ** 2 - ri * ri) * self.size[1]
        if self.shape == "box":
            xi, yi, zi = self._inner()
            return self.size[0] * self.size[1] * self.size[2] - xi * yi * zi
        return 4.0 / 3.0 * math.pi * self.size[0] ** 3

    def inertia_per_mass(self) -> FloatArray:
        """(3, 3) rotational inertia per unit mass about the centre, link axes [m^2]."""
        if self.shape == "cylinder":
            local = tube_inertia(self.size[0], self._inner()[0], self.size[1])
        elif self.shape == "box":
            x, y, z = self.size
            xi, yi, zi = self._inner()
            vo, vi = x * y * z, xi * yi * zi
            local = (vo * _box_inertia(x, y, z) - vi * _box_inertia(xi, yi, zi)) / (vo - vi)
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


def _rod(r: float, w: float, seg: FloatArray, start: FloatArray, name: str) -> Primitive:
    """A tube of radius r and wall w from ``start`` along ``seg``."""
    return Primitive(
        "cylinder",
        (r, float(np.linalg.norm(seg))),
        _pose(_frame_along(seg), start + seg / 2),
        "ftpin_link",
        name,
        wall=w,
    )


def _joint_prims(table: DHTable, i: int, r: float, w: float, motor: float) -> list[Primitive]:
    """Housing (tube 1.5 r x 4 r, wall 1.5 w), motor, axis line and the offset rod or slider
    of joint i."""
    eye, o = np.eye(3), np.zeros(3)
    n = f"joint{i + 1}"
    prims = [
        Primitive(
            "cylinder",
            (1.5 * r, 4 * r),
            _pose(eye, o),
            "ftpin_joint",
            f"{n}_motor",
            wall=1.5 * w,
        ),
        Primitive("cylinder", (0.25 * r, 8 * r), _pose(eye, o), "ftpin_axis", f"{n}_axis", False),
    ]
    if motor > 0:
        prims.append(
            Primitive(
                "cylinder", (1.5 * r, 4 * r), _pose(eye, o), "ftpin_joint", f"{n}_drive",
                mass=motor, visual=False,
            )
        )  # fmt: skip
    d = table.d[i]
    if table.joint_types[i] == "R":
        if abs(d) > 1e-9:
            centre = np.array([0, 0, -d / 2])
            prims.append(
                Primitive(
                    "cylinder", (r, abs(d)), _pose(eye, centre), "ftpin_link",
                    f"link{i + 1}_offset", wall=w,
                )
            )  # fmt: skip
    else:
        length = max(abs(d), 4 * r)
        centre = np.array([0, 0, -math.copysign(length, d or 1.0) / 2])
        prims.append(
            Primitive(
                "box", (1.6 * r, 1.6 * r, length), _pose(eye, centre), "ftpin_link",
                f"link{i + 1}_slider", wall=w,
            )
        )  # fmt: skip
    return prims


def link_primitives(
    table: DHTable, *, tubes: LinkTubes
) -> tuple[list[Primitive], list[list[Primitive]], list[Primitive]]:
    """Visual and inertial primitives of base_link, link1..n and tool.

    Link i: a joint housing along z at the link origin (a tube of radius 1.5 r, wall 1.5 w,
    length 4 r, holding the motor when ``tubes.motor_mass`` > 0), a thin visual-only line
    along the joint axis (radius r/4, length 8 r, so intersecting axes of a wrist stay
    distinguishable), a tube along the axis offset from z = -d_i to 0 (a hollow box slider of length
    max(|d_i|, 4 r) for a prismatic joint) and a tube from the origin to the next joint (the
    common normal, or the tool point for the last link). The base has a pedestal under
    joint 1. r and the wall come from ``tubes``.

    Returns:
        (base primitives, per-link primitives, tool primitives).

    Raises:
        DesignError: A radius or wall that is not a positive length, or wall > radius.
    """
    r, w = tubes.dimensions(table)
    _, _, outgoing = urdf_origins(table)
    eye = np.eye(3)
    T0 = table.base_matrix
    pedestal = _pose(T0[:3, :3], T0[:3, 3] - T0[:3, 2] * (2.5 * r))
    base = [Primitive("cylinder", (3 * r, r), pedestal, "ftpin_base", "pedestal")]
    if table.convention == "modified":
        start = T0[:3, 3]
        seg = (T0 @ rot_x(table.alpha[0]) @ trans_x(table.a[0]))[:3, 3] - start
        if np.linalg.norm(seg) > 1e-9:
            base.append(_rod(r, w, seg, start, "normal0"))
    links: list[list[Primitive]] = []
    for i in range(table.n):
        prims = _joint_prims(table, i, r, w, tubes.motor_mass)
        seg = outgoing[i][:3, 3]
        if np.linalg.norm(seg) > 1e-9:
            prims.append(_rod(r, w, seg, np.zeros(3), f"link{i + 1}_normal"))
        links.append(prims)
    tool = [Primitive("sphere", (1.5 * r,), _pose(eye, np.zeros(3)), "ftpin_tool", "tool_marker")]
    return base, links, tool


def mass_properties(
    prims: list[Primitive], density: float, mass: float | None = None
) -> tuple[float, FloatArray, FloatArray]:
    """Mass [kg], centre of mass [m] and inertia about it [kg m^2] of a link's solid primitives.

    Each primitive weighs its fixed ``mass`` or ``density`` x volume; the inertia is the sum
    of the primitives' own inertias moved to the centre of mass (parallel-axis theorem).
    ``mass`` [kg], when given, rescales the whole link to that mass (the table's masses).
    """
    prims = [p for p in prims if p.solid]
    masses = np.array([p.mass if p.mass is not None else density * p.volume for p in prims])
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
