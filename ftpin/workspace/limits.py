"""Joint ranges of the workspace definitions: physical limits Φ_i and artificial limits A_i.

docs/theory.md §7.1: each joint i has physical limits Φ_i (the URDF's; continuous
joints and revolute joints spanning 2π: the full circle) and artificial limits A_i ⊆ Φ_i that
the controller keeps before any failure.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.errors import FtpinError

__all__ = [
    "FULL_CIRCLE_TOL",
    "JointLimits",
    "LimitsError",
    "artificial_limits",
    "parse_limits",
    "physical_limits",
]

FloatArray = NDArray[np.float64]

FULL_CIRCLE_TOL = 1e-6
"""A revolute range counts as the full circle when it spans at least 2π minus this [rad]."""


class LimitsError(FtpinError, ValueError):
    """Artificial joint limits are malformed, empty, reversed or outside the physical ones.

    Attributes:
        joint: The joint at fault (empty when the whole specification is).
    """

    def __init__(self, message: str, joint: str = "") -> None:
        super().__init__(message)
        self.joint = joint


@dataclass(frozen=True)
class JointLimits:
    """A closed range per arm joint.

    Attributes:
        joint_names: The arm's joints, root to tip.
        lower: Lower bounds [rad | m], one per joint.
        upper: Upper bounds [rad | m], one per joint.
        angular: True for revolute and continuous joints.
    """

    joint_names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    angular: tuple[bool, ...]

    @property
    def lo(self) -> FloatArray:
        """Lower bounds as an array (n,)."""
        return np.array(self.lower, dtype=float)

    @property
    def hi(self) -> FloatArray:
        """Upper bounds as an array (n,)."""
        return np.array(self.upper, dtype=float)

    @property
    def span(self) -> FloatArray:
        """upper - lower (n,)."""
        return self.hi - self.lo

    @property
    def full_circle(self) -> NDArray[np.bool_]:
        """Angular joints whose range is the whole circle (n,)."""
        return np.array(self.angular) & (self.span >= 2 * math.pi - FULL_CIRCLE_TOL)

    def to_dict(self) -> dict[str, list[float]]:
        """``{joint: [lower, upper]}`` [rad | m], for JSON."""
        return {
            j: [float(lo), float(hi)]
            for j, lo, hi in zip(self.joint_names, self.lower, self.upper, strict=True)
        }

    def describe(self) -> str:
        """One line, angles in degrees."""
        parts = []
        for j, lo, hi, ang in zip(
            self.joint_names, self.lower, self.upper, self.angular, strict=True
        ):
            if ang:
                parts.append(f"{j}={math.degrees(lo):.4g}:{math.degrees(hi):.4g} deg")
            else:
                parts.append(f"{j}={lo:.4g}:{hi:.4g} m")
        return ", ".join(parts)

    def replace(self, values: Mapping[int, tuple[float, float]]) -> JointLimits:
        """A copy with the ranges of the joints at the given indices replaced."""
        lo, hi = list(self.lower), list(self.upper)
        for k, (a, b) in values.items():
            lo[k], hi[k] = float(a), float(b)
        return JointLimits(self.joint_names, tuple(lo), tuple(hi), self.angular)


def physical_limits(arm: Arm) -> JointLimits:
    """The URDF limits Φ of the arm's joints; continuous joints get [-π, π] (the full circle).

    Raises:
        LimitsError: A prismatic joint without limits (its workspace is unbounded).
    """
    lo, hi = [], []
    for k, (name, kind) in enumerate(zip(arm.joint_names, arm.joint_types, strict=True)):
        a, b = float(arm.lower[k]), float(arm.upper[k])
        if kind == "continuous" or (kind == "revolute" and not (np.isfinite(a) and np.isfinite(b))):
            a, b = -math.pi, math.pi
        elif not (np.isfinite(a) and np.isfinite(b)):
            raise LimitsError(
                f"prismatic joint {name!r} has no limits: its workspace is unbounded; "
                "give the joint <limit lower=... upper=...> in the URDF",
                name,
            )
        if kind != "prismatic" and b - a > 2 * math.pi:
            b = a + 2 * math.pi  # more than a turn reaches nothing new
        lo.append(a)
        hi.append(b)
    angular = tuple(t != "prismatic" for t in arm.joint_types)
    return JointLimits(arm.joint_names, tuple(lo), tuple(hi), angular)


def artificial_limits(
    arm: Arm, limits: JointLimits | Mapping[str, tuple[float, float]] | None = None
) -> JointLimits:
    """Checked artificial limits A ⊆ Φ: the given ranges, the physical ones for other joints.

    Args:
        arm: The arm.
        limits: ``{joint name: (lower, upper)}`` [rad | m] for some joints, or a full
            :class:`JointLimits`; ``None``: A = Φ.

    Raises:
        LimitsError: Unknown or non-arm joint, non-finite, empty (lower == upper) or reversed
            range, or a range outside the physical limits (names the joint and both ranges).
    """
    phys = physical_limits(arm)
    if limits is None:
        return phys
    if isinstance(limits, JointLimits):
        if limits.joint_names != arm.joint_names:
            raise LimitsError(
                f"limits are for joints {', '.join(limits.joint_names)}, but the arm's joints "
                f"are {', '.join(arm.joint_names)}"
            )
        items = dict(
            zip(limits.joint_names, zip(limits.lower, limits.upper, strict=True), strict=True)
        )
    elif isinstance(limits, Mapping):
        items = dict(limits)
    else:
        raise LimitsError(
            f"limits must be a JointLimits or a mapping {{joint name: (lower, upper)}}; got "
            f"{limits!r:.80} of type {type(limits).__name__} (parse_limits reads the text form)"
        )
    values: dict[int, tuple[float, float]] = {}
    for name, rng in items.items():
        if name not in arm.joint_names:
            note = (
                " (a URDF joint, but not an actuated joint on the chain to the tool)"
                if name in arm.info.joints
                else ""
            )
            raise LimitsError(
                f"artificial limits name {name!r}{note}; the arm's joints are "
                f"{', '.join(arm.joint_names)}",
                str(name),
            )
        k = arm.joint_names.index(name)
        try:
            a, b = (float(v) for v in rng)
        except (TypeError, ValueError):
            raise LimitsError(
                f"limits of {name!r} must be two numbers; got {rng!r}", name
            ) from None
        unit = "rad" if phys.angular[k] else "m"
        if not (math.isfinite(a) and math.isfinite(b)):
            raise LimitsError(f"limits of {name!r} must be finite; got {a}, {b}", name)
        if b < a:
            raise LimitsError(
                f"limits of {name!r} are reversed: lower {a:.6g} > upper {b:.6g} {unit}", name
            )
        if b == a:
            raise LimitsError(
                f"limits of {name!r} are empty (lower = upper = {a:.6g} {unit}); give a range", name
            )
        plo, phi = phys.lower[k], phys.upper[k]
        tol = 1e-9
        if a < plo - tol or b > phi + tol:
            raise LimitsError(
                f"artificial limits of {name!r} [{a:.6g}, {b:.6g}] {unit} are outside its "
                f"physical limits [{plo:.6g}, {phi:.6g}] {unit}",
                name,
            )
        values[k] = (max(a, plo), min(b, phi))
    return phys.replace(values)


def parse_limits(text: str, arm: Arm, *, degrees: bool = True) -> dict[str, tuple[float, float]]:
    """Parse ``"joint1=-90:90,joint2=20:100"`` into ``{joint: (lower, upper)}`` [rad | m].

    Args:
        text: Comma list of ``NAME=LO:HI``.
        arm: The arm (tells angular from prismatic joints).
        degrees: LO and HI of angular joints are in degrees (prismatic ones always in metres).

    Raises:
        LimitsError: Malformed text, repeated joint, or a value that is not a number.
    """
    if not isinstance(text, str):
        raise LimitsError(
            f"limits text must be a string NAME=LO:HI,...; got {text!r:.80} of type "
            f"{type(text).__name__}"
        )
    out: dict[str, tuple[float, float]] = {}
    for item in (s.strip() for s in text.split(",")):
        if not item:
            continue
        name, eq, rng = item.partition("=")
        lo_s, colon, hi_s = rng.partition(":")
        if not eq or not colon or not name.strip():
            raise LimitsError(f"limits item {item!r} is not NAME=LO:HI (e.g. joint1=-90:90)")
        name = name.strip()
        if name in out:
            raise LimitsError(f"joint {name!r} is given twice in the limits", name)
        try:
            a, b = float(lo_s), float(hi_s)
        except ValueError:
            raise LimitsError(f"limits item {item!r}: LO and HI must be numbers", name) from None
        if degrees and name in arm.joint_names:
            if arm.joint_types[arm.joint_names.index(name)] != "prismatic":
                a, b = math.radians(a), math.radians(b)
        out[name] = (a, b)
    if not out:
        raise LimitsError(f"no limits in {text!r}; write NAME=LO:HI,... (e.g. joint1=-90:90)")
    return out
