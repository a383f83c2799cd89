"""The joints an :class:`~ftpin.arm.Arm` holds still, and the values it holds them at.

An arm's joints are the actuated, non-mimic joints on the chain to its tool frame that are
not held (:mod:`ftpin.serial_chain`); every other joint of the URDF is held at a reference
value -- one given to hold it (:func:`check_hold`), else from an SRDF ``group_state``, else
the middle of its limits, and for a follower of a held joint multiplier * leader + offset
(:mod:`ftpin.mimic`) -- and removed from the model (``pin.buildReducedModel``). Followers of
arm joints are not held: :func:`ftpin.mimic.couple` models them.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.errors import ConfigurationError, FtpinError, FtpinWarning, short_list
from ftpin.io.urdf.model import UrdfInfo, UrdfJoint
from ftpin.mimic import MimicJoint
from ftpin.serial_chain import ARM_JOINT_TYPES

__all__ = [
    "apply_mimic",
    "apply_values",
    "check_hold",
    "check_state_values",
    "joint_value",
    "middle_configuration",
    "reduce_model",
    "warn_outside_limits",
]

FloatArray = NDArray[np.float64]


def reduce_model(model: pin.Model, joint_ids: Sequence[int], q: FloatArray) -> pin.Model:
    """``pin.buildReducedModel``: the joints ``joint_ids`` (ids of ``model``'s joints, as its
    callers read them from it) held at ``q``, as plain ints, with a readable error.

    Pinocchio refuses to reduce a model in which a joint's frame shares its name with a link;
    such frames (and such joints, when they are locked) are renamed ``"<name> (joint)"``
    first.
    """
    ids = [int(i) for i in joint_ids]
    names = [f.name for f in model.frames]
    if len(set(names)) < len(names):  # rename the joint frames that share a link's name
        model = model.copy()
        for k, frame in enumerate(model.frames):
            if frame.type != pin.FrameType.BODY and names.count(frame.name) > 1:
                if frame.type == pin.FrameType.JOINT and frame.parentJoint in ids:
                    model.names[frame.parentJoint] = f"{frame.name} (joint)"
                frame.name = f"{frame.name} (joint)"
                model.frames[k] = frame
    try:
        return pin.buildReducedModel(model, ids, q)
    except ValueError as exc:
        raise FtpinError(f"Pinocchio could not lock joints {ids}: {exc}") from None


def middle_configuration(full: pin.Model, info: UrdfInfo) -> FloatArray:
    """Neutral configuration of the full model with each limited 1-dof joint at the middle of
    its URDF limits."""
    q = pin.neutral(full)
    for jid in range(1, full.njoints):
        jm = full.joints[jid]
        uj = info.joints.get(full.names[jid])
        if uj is None or jm.nq != 1 or uj.type == "continuous":
            continue
        lo, hi = uj.lower, uj.upper
        if lo is not None and hi is not None and np.isfinite(lo) and np.isfinite(hi):
            q[jm.idx_q] = 0.5 * (lo + hi)
    return q


def apply_values(full: pin.Model, q: FloatArray, values: Mapping[str, float]) -> None:
    """Write joint values [rad | m] by name into a configuration ``q`` of ``full`` (in place;
    continuous joints as cos, sin; unknown names are skipped)."""
    for jname, val in values.items():
        if not full.existJointName(jname):
            continue
        jm = full.joints[int(full.getJointId(jname))]
        if jm.nq == 1:
            q[jm.idx_q] = val
        elif jm.nq == 2:
            q[jm.idx_q], q[jm.idx_q + 1] = np.cos(val), np.sin(val)


def check_state_values(
    info: UrdfInfo, states: Mapping[str, Mapping[str, Sequence[float]]], source: object
) -> None:
    """Refuse a group_state giving a 1-DOF URDF joint other than one value.

    ``states`` is :func:`ftpin.io.srdf.read_group_state_values`'s answer; the 1-DOF reading
    (:func:`ftpin.io.srdf.read_group_states`) leaves such an entry out, so the joint would sit
    at the middle of its limits without a word.

    Raises:
        FtpinError: Names the file, the group_state, the joint and its values.
    """
    for state, joints in states.items():
        for jname, values in joints.items():
            uj = info.joints.get(jname)
            if uj is not None and uj.type in ARM_JOINT_TYPES:
                if len(values) != 1:
                    shown = " ".join(f"{v:g}" for v in values)
                    raise FtpinError(
                        f"{source}: group_state {state!r}: joint {jname!r} is a {uj.type} joint "
                        f"(one value) but is given {len(values)} ({shown!r}); give one value"
                    )


def warn_outside_limits(info: UrdfInfo, values: Mapping[str, float], where: str) -> None:
    """Warn about reference values outside the URDF limits of their joints."""
    out = []
    for jname, val in values.items():
        uj = info.joints.get(jname)
        if uj is None or uj.type == "continuous" or uj.lower is None or uj.upper is None:
            continue
        if not uj.lower - 1e-9 <= val <= uj.upper + 1e-9:
            unit = "m" if uj.type == "prismatic" else "rad"
            out.append(f"{jname}={val:g} {unit} (limits {uj.lower:g}..{uj.upper:g} {unit})")
    if out:
        warnings.warn(
            f"{where} puts joints outside their URDF limits: {'; '.join(out)}",
            FtpinWarning,
            stacklevel=4,
        )


def joint_value(full: pin.Model, q: FloatArray, jname: str) -> float:
    """The value [rad | m] of joint ``jname`` in a configuration ``q`` of ``full``."""
    jm = full.joints[int(full.getJointId(jname))]
    i = jm.idx_q
    return float(np.arctan2(q[i + 1], q[i])) if jm.nq == 2 else float(q[i])


def apply_mimic(full: pin.Model, q: FloatArray, mimics: Iterable[MimicJoint]) -> None:
    """Set each mimic joint to multiplier * leader + offset in a configuration ``q`` of
    ``full`` (in place; leaders are resolved, so the order does not matter)."""
    for m in mimics:
        if full.existJointName(m.follower) and full.existJointName(m.leader):
            apply_values(full, q, {m.follower: m.value(joint_value(full, q, m.leader))})


def check_hold(
    info: UrdfInfo,
    hold: Mapping[str, float | None] | Iterable[str] | None,
    mimics: Mapping[str, MimicJoint],
) -> dict[str, float | None]:
    """The joints to hold and their values [rad | m] (``None``: the reference posture's).

    ``hold`` is a mapping joint -> value or ``None``, or an iterable of joint names.

    Raises:
        ConfigurationError: Not a moving joint of the URDF, or a mimic joint (lists the
            joints that can be held), or a value that is not a finite number or is outside
            the joint's URDF limits (names them).
    """
    if hold is None:
        return {}
    if isinstance(hold, str) or not isinstance(hold, (Mapping, Iterable)):
        raise ConfigurationError(
            f"hold is a mapping joint -> value [rad | m] (or None), or a list of joint names; "
            f"got {hold!r:.80}"
        )
    items = dict(hold) if isinstance(hold, Mapping) else dict.fromkeys(hold)
    movable = [j.name for j in info.joints.values() if j.type in ARM_JOINT_TYPES]
    out: dict[str, float | None] = {}
    for name, value in items.items():
        joint = info.joints.get(name) if isinstance(name, str) else None
        movable_joint = joint is not None and joint.is_actuated and joint.type in ARM_JOINT_TYPES
        why = "" if movable_joint else "is not a revolute, continuous or prismatic joint of"
        why = why if joint is not None else "is not a joint of"
        if isinstance(name, str) and name in mimics:
            why = f"mimics {mimics[name].leader!r} (hold that joint and it follows) in"
        if why or joint is None:
            raise ConfigurationError(
                f"cannot hold {name!r:.80}: it {why} robot {info.name!r}; the joints that can "
                f"be held are: {short_list([j for j in movable if j not in mimics]) or '(none)'}"
            )
        out[name] = None if value is None else _held_value(joint, value)
    return out


def _held_value(joint: UrdfJoint, value: object) -> float:
    unit = "m" if joint.type == "prismatic" else "rad"
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        v = math.nan
    if isinstance(value, bool) or not math.isfinite(v):
        raise ConfigurationError(
            f"hold value of joint {joint.name!r} must be a finite number [{unit}]; got {value!r}"
        )
    lo, hi = joint.lower, joint.upper
    if joint.type != "continuous" and lo is not None and hi is not None:
        if not lo - 1e-9 <= v <= hi + 1e-9:
            raise ConfigurationError(
                f"hold value {v:g} {unit} of joint {joint.name!r} is outside its URDF limits "
                f"[{lo:g}, {hi:g}] {unit}; give a value within them"
            )
    return v
