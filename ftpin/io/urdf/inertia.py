"""Does a robot's mass model look real? A check for placeholder masses and inertias.

Dynamic indices (docs/theory.md §3) scale with the inverse joint-space inertia: d = w(J H^-1)
grows like mass^-m, so masses ten times too small make d about 10^m times too large. URDFs
often carry placeholders (``mass 1e-3``, ``inertia 1e-6``) that Pinocchio accepts. This check
compares every moving body of a Pinocchio model with what a link of its size would weigh if it
were built like an emitted ftpin arm (:class:`ftpin.io.urdf.links.LinkTubes`: aluminium tubes
whose radius is :data:`~ftpin.io.urdf.links.DEFAULT_RADIUS_FRACTION` of the arm's largest
length). A body's *length* is the largest distance from its joint to a child joint or to a
frame fixed to it (e.g. the tool); the arm's size is the largest such length.

A body is reported when its mass is below 1/:data:`PLACEHOLDER_FACTOR` of that estimate, or
its largest principal moment of inertia (about its centre of mass) is below
1/:data:`PLACEHOLDER_FACTOR` of what its own mass would have spread over a tube of that size;
the whole arm is reported when its moving mass is below 1/:data:`PLACEHOLDER_TOTAL_FACTOR` of
the estimate. Measured on ftpin's examples (a 0.14 m hobby arm to a 0.64 m UR10): the lightest
body is 0.036 of its estimate (the UR10's last wrist), the lightest arm 0.26 of it (the
built-in planar 3R, thin rods); the solid water-density rods ftpin emitted before it had tubes
weighed 0.14 of it (a Panda-shaped design: d 4 10^6 times the Panda's) and are reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ftpin.errors import FtpinError
from ftpin.io.urdf.links import (
    DEFAULT_DENSITY,
    DEFAULT_RADIUS_FRACTION,
    DEFAULT_WALL_FRACTION,
    tube_inertia,
)

__all__ = [
    "PLACEHOLDER_FACTOR",
    "PLACEHOLDER_TOTAL_FACTOR",
    "PlaceholderBody",
    "expected_link_mass",
    "placeholder_inertia",
]

PLACEHOLDER_FACTOR: float = 100.0
"""A body this many times lighter (or less inertial) than its size implies is reported [-]."""

PLACEHOLDER_TOTAL_FACTOR: float = 5.0
"""An arm whose moving mass is this many times below its size's estimate is reported [-]."""


@dataclass(frozen=True)
class PlaceholderBody:
    """A body whose mass or inertia looks like a placeholder.

    Attributes:
        joint: The joint moving the body (``"(all moving bodies)"`` for the arm's total).
        mass: Its mass in the model [kg].
        expected_mass: What a link of its size would weigh [kg].
        inertia: Its largest principal moment of inertia about its centre of mass [kg m^2].
        expected_inertia: That moment for its own mass spread over a tube of its size [kg m^2].
        message: One line for a person, naming the body and the numbers.
    """

    joint: str
    mass: float
    expected_mass: float
    inertia: float
    expected_inertia: float
    message: str


def expected_link_mass(length: float, scale: float) -> float:
    """Mass [kg] of a link of ``length`` [m] in an arm whose largest length is ``scale`` [m],
    built like an emitted ftpin arm (default :class:`~ftpin.io.urdf.links.LinkTubes`): a
    joint housing (radius 1.5 R, wall 1.5 t, length 4 R) plus a tube (R, t) of that length,
    R = DEFAULT_RADIUS_FRACTION x scale and t = DEFAULT_WALL_FRACTION x R."""
    R = DEFAULT_RADIUS_FRACTION * scale
    ri = R * (1 - DEFAULT_WALL_FRACTION)
    housing = math.pi * 2.25 * (R * R - ri * ri) * 4 * R
    tube = math.pi * (R * R - ri * ri) * length
    return DEFAULT_DENSITY * (housing + tube)


def _lengths(model: pin.Model) -> list[float]:
    """Per joint 1..njoints-1 the largest distance to a child joint or an attached frame [m]."""
    out = [0.0] * model.njoints
    for j in range(1, model.njoints):
        parent = model.parents[j]
        if parent > 0:
            out[parent] = max(
                out[parent], float(np.linalg.norm(model.jointPlacements[j].translation))
            )
    for frame in model.frames:
        j = frame.parentJoint
        if j > 0:
            out[j] = max(out[j], float(np.linalg.norm(frame.placement.translation)))
    return out[1:]


def placeholder_inertia(model: pin.Model) -> tuple[PlaceholderBody, ...]:
    """The bodies of ``model`` whose masses or inertias look like placeholders (see the module
    docstring); empty when the mass model looks real.

    Args:
        model: A Pinocchio model (e.g. ``ftpin.Arm.model``); fixed joints merged as usual.

    Returns:
        One :class:`PlaceholderBody` per suspicious body, plus one for the whole arm when its
        moving mass is too small; each has a one-line ``message``.

    Raises:
        FtpinError: ``model`` is not a Pinocchio model.
    """
    if not isinstance(model, pin.Model):
        raise FtpinError(f"placeholder_inertia needs a pinocchio.Model, got {type(model).__name__}")
    if model.njoints <= 1:
        return ()
    lengths = _lengths(model)
    scale = max(max(lengths), 1e-3)
    R = DEFAULT_RADIUS_FRACTION * scale
    out: list[PlaceholderBody] = []
    total = expected_total = 0.0
    for j, length in enumerate(lengths, start=1):
        body = model.inertias[j]
        m = float(body.mass)
        m_exp = expected_link_mass(length, scale)
        own = tube_inertia(R, R * (1 - DEFAULT_WALL_FRACTION), max(length, 4 * R))
        i_exp = m * float(np.max(own))
        i_max = float(np.max(np.linalg.eigvalsh(0.5 * (body.inertia + body.inertia.T))))
        total += m
        expected_total += m_exp
        name = model.names[j]
        if m * PLACEHOLDER_FACTOR < m_exp:
            why = f"mass {m:.3g} kg, while a link {length:.3g} m long weighs about {m_exp:.3g} kg"
        elif m > 0 and i_max * PLACEHOLDER_FACTOR < i_exp:
            why = (
                f"largest moment of inertia {i_max:.3g} kg m^2, while its {m:.3g} kg spread "
                f"over a link {length:.3g} m long give about {i_exp:.3g} kg m^2"
            )
        else:
            continue
        out.append(
            PlaceholderBody(
                name, m, m_exp, i_max, i_exp, f"the body of joint {name!r} looks like a "
                f"placeholder: {why}; dynamic indices of this arm are not meaningful",
            )
        )  # fmt: skip
    if total * PLACEHOLDER_TOTAL_FACTOR < expected_total:
        out.append(
            PlaceholderBody(
                "(all moving bodies)", total, expected_total, math.nan, math.nan,
                f"the moving bodies weigh {total:.3g} kg together, while an arm {scale:.3g} m "
                f"in size weighs about {expected_total:.3g} kg: the masses look like "
                "placeholders and dynamic indices are not meaningful",
            )
        )  # fmt: skip
    return tuple(out)
