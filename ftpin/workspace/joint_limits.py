"""Joint ranges of the workspace definitions: physical limits Φ_i and artificial limits A_i.

docs/theory.md §7.1: each joint i has physical limits Φ_i (the URDF's; continuous
joints and revolute joints spanning 2π, within :data:`FULL_CIRCLE_TOL`: the full circle) and
artificial limits A_i ⊆ Φ_i that the controller keeps before any failure. On a full-circle
joint any range is valid (a sub-range of the circle, also across ±180°), and one of 2π or
more is the full circle.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.workspace.errors import JointRangeError

__all__ = [
    "FULL_CIRCLE_TOL",
    "JointLimits",
    "artificial_limits",
    "parse_limits",
    "physical_limits",
]

FloatArray = NDArray[np.float64]

_TURN = 2 * math.pi

FULL_CIRCLE_TOL = 1e-4
"""A revolute range is the full circle when it spans at least 2π minus this [rad] (0.0057°).

A URDF's ±3.14159 (5.3e-6 rad short of ±π) is a full circle; a gap this small moves the tool
by at most 1e-4 m per metre of reach, far below any workspace cell. A range of 2π or more is
the full circle as well (more than a turn reaches nothing new)."""

_BOUND_TOL = 1e-9
"""Slack of the test that an artificial range lies inside a limited physical one [rad | m]."""


@dataclass(frozen=True)
class JointLimits:
    """A closed range per arm joint, as given (a UR joint's URDF range is ±2π).

    The workspace methods compute with :meth:`one_turn` and :meth:`containing`: a
    full-circle range (:attr:`full_circle`) as the turn [lower, lower + 2π].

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
        """Angular joints whose range is the whole circle (n,) (:data:`FULL_CIRCLE_TOL`)."""
        return np.array(self.angular) & (self.span >= _TURN - FULL_CIRCLE_TOL)

    def to_dict(self) -> dict[str, list[float]]:
        """``{joint: [lower, upper]}`` [rad | m], for JSON."""
        return {
            j: [float(lo), float(hi)]
            for j, lo, hi in zip(self.joint_names, self.lower, self.upper, strict=True)
        }

    def describe(self) -> str:
        """One line, angles in degrees; a full-circle joint as ``full circle`` and its range."""
        parts = []
        for k, (j, lo, hi) in enumerate(zip(self.joint_names, self.lower, self.upper, strict=True)):
            if not self.angular[k]:
                parts.append(f"{j}={lo:.4g}:{hi:.4g} m")
                continue
            text = f"{math.degrees(lo):.4g}:{math.degrees(hi):.4g} deg"
            parts.append(f"{j}=full circle ({text})" if self.full_circle[k] else f"{j}={text}")
        return ", ".join(parts)

    def replace(self, values: Mapping[int, tuple[float, float]]) -> JointLimits:
        """A copy with the ranges of the joints at the given indices replaced."""
        lo, hi = list(self.lower), list(self.upper)
        for k, (a, b) in values.items():
            lo[k], hi[k] = float(a), float(b)
        return JointLimits(self.joint_names, tuple(lo), tuple(hi), self.angular)

    def one_turn(self) -> JointLimits:
        """The ranges the workspace methods compute with: a full-circle range as the turn
        [lower, lower + 2π], the others as they are."""
        turns = {
            int(k): (self.lower[k], self.lower[k] + _TURN) for k in np.flatnonzero(self.full_circle)
        }
        return self.replace(turns)

    def centred(self, turns: NDArray[np.bool_]) -> JointLimits:
        """A copy with the ranges of the ``turns`` joints (full-circle ones) shifted by whole
        turns so that their centre lies in [-π, π): the same poses, so one arc written two
        ways (170:190°, -190:-170°) computes the same numbers."""
        c = 0.5 * (self.lo + self.hi)
        k = np.floor((c + math.pi) / _TURN)
        shift = {int(j): (self.lower[j] - k[j] * _TURN, self.upper[j] - k[j] * _TURN)
                 for j in np.flatnonzero(turns & (k != 0))}  # fmt: skip
        return self.replace(shift)

    def containing(self, art: JointLimits) -> JointLimits:
        """These (physical) limits as one turn placed to contain ``art`` (already
        :meth:`one_turn`).

        A full-circle Φ_k is the turn [c − π, c + π] about the centre c of A_k (A_k itself
        when it is the full circle), so that A_k ⊆ Φ_k holds as numbers and ranges across
        ±180° need no wrapping; the other joints are unchanged.
        """
        turns = {}
        for k in np.flatnonzero(self.full_circle):
            a, b = art.lower[k], art.upper[k]
            if b - a < _TURN - FULL_CIRCLE_TOL:
                c = 0.5 * (a + b)
                a, b = c - math.pi, c + math.pi
            turns[int(k)] = (a, b)
        return self.replace(turns)


def physical_limits(arm: Arm) -> JointLimits:
    """The URDF limits Φ of the arm's joints; continuous joints get [-π, π] (the full circle).

    A revolute range of 2π or more, or less by at most :data:`FULL_CIRCLE_TOL`, is the full
    circle (:attr:`JointLimits.full_circle`); the range is kept as the URDF gives it.

    Raises:
        JointRangeError: A prismatic joint without limits (its workspace is unbounded).
    """
    lo, hi = [], []
    for name, kind, a, b in zip(
        arm.joint_names, arm.joint_types, arm.lower, arm.upper, strict=True
    ):
        a, b = float(a), float(b)
        if kind == "continuous" or (kind == "revolute" and not (np.isfinite(a) and np.isfinite(b))):
            a, b = -math.pi, math.pi
        elif not (np.isfinite(a) and np.isfinite(b)):
            raise JointRangeError(
                f"prismatic joint {name!r} has no limits: its workspace is unbounded; "
                "give the joint <limit lower=... upper=...> in the URDF",
                name,
            )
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
        JointRangeError: Unknown or non-arm joint, non-finite, empty (lower == upper) or reversed
            range, or a range outside limited physical limits (names the joint and both
            ranges). On a full-circle joint any range is valid (a range of 2π or more is
            the full circle).
    """
    phys = physical_limits(arm)
    if limits is None:
        return phys
    if isinstance(limits, JointLimits):
        if limits.joint_names != arm.joint_names:
            raise JointRangeError(
                f"limits are for joints {', '.join(limits.joint_names)}, but the arm's joints "
                f"are {', '.join(arm.joint_names)}"
            )
        items = dict(
            zip(limits.joint_names, zip(limits.lower, limits.upper, strict=True), strict=True)
        )
    elif isinstance(limits, Mapping):
        items = dict(limits)
    else:
        raise JointRangeError(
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
            raise JointRangeError(
                f"artificial limits name {name!r}{note}; the arm's joints are "
                f"{', '.join(arm.joint_names)}",
                str(name),
            )
        k = arm.joint_names.index(name)
        try:
            a, b = (float(v) for v in rng)
        except (TypeError, ValueError):
            raise JointRangeError(
                f"limits of {name!r} must be two numbers; got {rng!r}", name
            ) from None
        unit = "rad" if phys.angular[k] else "m"
        if not (math.isfinite(a) and math.isfinite(b)):
            raise JointRangeError(f"limits of {name!r} must be finite; got {a}, {b}", name)
        if b < a:
            raise JointRangeError(
                f"limits of {name!r} are reversed: lower {a:.6g} > upper {b:.6g} {unit}", name
            )
        if b == a:
            raise JointRangeError(
                f"limits of {name!r} are empty (lower = upper = {a:.6g} {unit}); give a range", name
            )
        if not phys.full_circle[k]:  # on a full circle any range is valid
            _check_inside(name, a, b, phys.lower[k], phys.upper[k], unit)
            a, b = max(a, phys.lower[k]), min(b, phys.upper[k])
        values[k] = (a, b)
    return phys.replace(values)


def _check_inside(name: str, a: float, b: float, lo: float, hi: float, unit: str) -> None:
    """Refuse [a, b] outside the limited physical range [lo, hi] (printed with the digits
    that tell them apart)."""
    if a >= lo - _BOUND_TOL and b <= hi + _BOUND_TOL:
        return
    for digits in (6, 9, 12, 17):  # the end that is outside reads differently

        def fmt(x: float, d: int = digits) -> str:
            return f"{x:.{d}g}"

        if (a >= lo or fmt(a) != fmt(lo)) and (b <= hi or fmt(b) != fmt(hi)):
            break
    given, phys = f"[{fmt(a)}, {fmt(b)}]", f"[{fmt(lo)}, {fmt(hi)}]"
    raise JointRangeError(
        f"artificial limits of {name!r} {given} {unit} are outside its physical limits "
        f"{phys} {unit}",
        name,
    )


def parse_limits(text: str, arm: Arm, *, degrees: bool = True) -> dict[str, tuple[float, float]]:
    """Parse ``"joint1=-90:90,joint2=20:100"`` into ``{joint: (lower, upper)}`` [rad | m].

    Args:
        text: Comma list of ``NAME=LO:HI``.
        arm: The arm (tells angular from prismatic joints).
        degrees: LO and HI of angular joints are in degrees (prismatic ones always in metres).

    Raises:
        JointRangeError: Malformed text, repeated joint, or a value that is not a number.
    """
    if not isinstance(text, str):
        raise JointRangeError(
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
            raise JointRangeError(f"limits item {item!r} is not NAME=LO:HI (e.g. joint1=-90:90)")
        name = name.strip()
        if name in out:
            raise JointRangeError(f"joint {name!r} is given twice in the limits", name)
        try:
            a, b = float(lo_s), float(hi_s)
        except ValueError:
            raise JointRangeError(
                f"limits item {item!r}: LO and HI must be numbers", name
            ) from None
        if degrees and name in arm.joint_names:
            if arm.joint_types[arm.joint_names.index(name)] != "prismatic":
                a, b = math.radians(a), math.radians(b)
        out[name] = (a, b)
    if not out:
        raise JointRangeError(f"no limits in {text!r}; write NAME=LO:HI,... (e.g. joint1=-90:90)")
    return out
