"""Mass properties of a checked URDF: which inertials are physical, and
:func:`check_dynamics` for the links and joints an arm needs.

A mass/inertia pair is physical when the mass is > 0 and the rotational inertia is positive
semi-definite with principal moments obeying the triangle inequality (each <= the sum of the
other two, as for every rigid body), both to the relative tolerance :data:`INERTIA_RTOL`;
mass 0 with an all-zero inertia is an explicitly massless link. The dynamic indices that need
these mass properties are those of docs/theory.md §3.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

import ftpin.limits as limits
from ftpin.errors import (
    DynamicsUnavailableError,
    UnknownFrameError,
    UnknownJointError,
    UrdfError,
)
from ftpin.io.urdf.model import Mat3, UrdfInfo

__all__ = ["INERTIA_RTOL", "check_dynamics", "inertia_problem"]

#: Relative tolerance on principal moments of inertia (negativity, triangle inequality).
INERTIA_RTOL = 1e-9


def inertia_problem(mass: float, inertia: Mat3) -> str | None:
    """Why a mass/inertia pair is not physical (or not usable), or ``None`` when it is.

    Args:
        mass: The link's mass [kg].
        inertia: Its rotational inertia about the centre of mass [kg m^2].

    Returns:
        ``None``, or the reason: negative mass, mass 0 with a non-zero inertia, a mass or an
        inertia entry over :data:`ftpin.limits.MAX_LINK_MASS` /
        :data:`ftpin.limits.MAX_LINK_INERTIA`, a negative principal moment, or principal
        moments violating the triangle inequality.
    """
    if mass < 0.0:
        return (
            f"mass {mass:g} is negative (must be > 0, or 0 with a zero inertia for a massless link)"
        )
    if mass > limits.MAX_LINK_MASS:
        return (
            f"mass {mass:g} kg is over the limit of {limits.MAX_LINK_MASS:g} kg "
            "(ftpin.limits.MAX_LINK_MASS; such values overflow the dynamic indices)"
        )
    largest = max(abs(value) for row in inertia for value in row)
    if largest > limits.MAX_LINK_INERTIA:
        return (
            f"inertia entry {largest:g} kg m^2 is over the limit of {limits.MAX_LINK_INERTIA:g} "
            "kg m^2 (ftpin.limits.MAX_LINK_INERTIA; such values overflow the dynamic indices)"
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
        UrdfError: ``info`` is not a :class:`UrdfInfo`, or ``links``/``joints`` is one string.
    """
    if not isinstance(info, UrdfInfo):
        raise UrdfError(f"expected the UrdfInfo of check_urdf, got {type(info).__name__}")
    for name, given in (("links", links), ("joints", joints)):
        if isinstance(given, str):
            raise UrdfError(f"{name} must be a list of names, not the string {given[:80]!r}")
    wanted = list(info.links if links is None else links)  # links may be an iterator
    if unknown := [name for name in wanted if name not in info.links]:
        raise UnknownFrameError(unknown[0], info.links)
    for name, problem in zip(info.problem_links, info.dynamics_problems, strict=True):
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
