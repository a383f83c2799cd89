"""The value types of a checked URDF: :class:`UrdfInfo` with its :class:`UrdfJoint` and
:class:`UrdfLink` records, and the URDF joint-type sets.

:func:`ftpin.io.urdf.check.check_urdf` builds them; they are frozen and hold only what was
checked (names, tree, limits, mass properties as written).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from ftpin.errors import UnknownFrameError

__all__ = [
    "ACTUATED_JOINT_TYPES",
    "AXIS_JOINT_TYPES",
    "JOINT_TYPES",
    "LIMITED_JOINT_TYPES",
    "Mat3",
    "UrdfInfo",
    "UrdfJoint",
    "UrdfLink",
    "Vec3",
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

Vec3 = tuple[float, float, float]
"""A 3-vector as written in the URDF."""
Mat3 = tuple[Vec3, Vec3, Vec3]
"""A 3x3 matrix, row by row."""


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
        mimic_multiplier: Its ``<mimic multiplier>`` [1, or m/rad, rad/m] (URDF default 1).
        mimic_offset: Its ``<mimic offset>`` [rad | m] (URDF default 0).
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
    mimic_multiplier: float = 1.0
    mimic_offset: float = 0.0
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
        problem_links: The link named by each of :attr:`dynamics_problems`, in the same order.
    """

    name: str
    source: str
    root: str
    links: Mapping[str, UrdfLink]
    joints: Mapping[str, UrdfJoint]
    dynamics_problems: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    problem_links: tuple[str, ...] = field(default=(), repr=False, compare=False)

    def __getstate__(self) -> dict[str, object]:
        """Pickled state: the read-only mappings as plain dicts (a ``mappingproxy`` does not
        pickle)."""
        return {k: dict(v) if isinstance(v, MappingProxyType) else v for k, v in vars(self).items()}

    def __setstate__(self, state: dict[str, object]) -> None:
        """Restore :meth:`__getstate__`'s state, the mappings read-only again."""
        for k, v in state.items():
            object.__setattr__(self, k, MappingProxyType(v) if isinstance(v, dict) else v)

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
        return tuple(self.joints[j].child for j in self.child_joints(link))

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
