"""The joints an :class:`~ftpin.arm.Arm` holds still, and the values it holds them at.

An arm's joints are the actuated, non-mimic joints on the chain to its tool frame; every
other joint of the URDF is held at a reference value -- from an SRDF ``group_state``, else the
middle of its limits, and for a mimic joint multiplier * leader + offset of its leader's
(URDF ``<mimic>``) -- and removed from the model (``pin.buildReducedModel``).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.errors import FtpinError, FtpinWarning
from ftpin.io.urdf.check import UrdfInfo, parse_xml_safely, xml_children

__all__ = [
    "apply_mimic",
    "apply_values",
    "arm_values",
    "check_state_values",
    "joint_value",
    "middle_configuration",
    "mimic_rules",
    "reduce_model",
    "warn_outside_limits",
]

FloatArray = NDArray[np.float64]


def reduce_model(model: pin.Model, joint_ids: Sequence[int], q: FloatArray) -> pin.Model:
    """``pin.buildReducedModel``: the joints ``joint_ids`` held at ``q`` (ids checked, as plain
    ints, and a readable error)."""
    ids = [int(i) for i in joint_ids]
    bad = [i for i in ids if not 0 < i < model.njoints]
    if bad:  # pinocchio would silently ignore them
        raise FtpinError(f"internal: joint ids {bad} out of range 1..{model.njoints - 1}")
    try:
        return pin.buildReducedModel(model, ids, q)
    except ValueError as exc:
        clash = [
            model.names[i] for i in ids if sum(f.name == model.names[i] for f in model.frames) > 1
        ]
        if clash:
            raise FtpinError(
                f"cannot lock joint(s) {', '.join(clash)}: each shares its name with a link, "
                "which Pinocchio's reduced models do not support; rename the joint in the URDF"
            ) from None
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
            if uj is not None and uj.type in ("revolute", "continuous", "prismatic"):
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


def mimic_rules(xml: str) -> dict[str, tuple[str, float, float]]:
    """Mimic joint -> (leader, multiplier, offset) from the URDF's ``<mimic>`` elements.

    The URDF was checked already (numbers are finite decimals); the URDF defaults are
    multiplier 1 and offset 0.
    """
    rules: dict[str, tuple[str, float, float]] = {}
    for joint in xml_children(parse_xml_safely(xml), "joint"):
        for mimic in xml_children(joint, "mimic"):
            rules[str(joint.get("name", "")).strip()] = (
                str(mimic.get("joint", "")).strip(),
                float(mimic.get("multiplier", "1")),
                float(mimic.get("offset", "0")),
            )
    return rules


def joint_value(full: pin.Model, q: FloatArray, jname: str) -> float:
    """The value [rad | m] of joint ``jname`` in a configuration ``q`` of ``full``."""
    jm = full.joints[int(full.getJointId(jname))]
    i = jm.idx_q
    return float(np.arctan2(q[i + 1], q[i])) if jm.nq == 2 else float(q[i])


def apply_mimic(
    full: pin.Model,
    q: FloatArray,
    info: UrdfInfo,
    rules: Mapping[str, tuple[str, float, float]],
    arm_joints: Sequence[str],
) -> None:
    """Set each held mimic joint to multiplier * leader + offset (URDF ``<mimic>``), leaders
    first (a mimic of a mimic follows the resolved value).

    ``info`` comes from the URDF checker, which refuses mimic cycles with the one message for
    that rule.

    Warns:
        FtpinWarning: A mimic joint whose leader is an arm joint: it is held at the value for
            the reference configuration (the coupling is not modelled as the arm moves).
    """
    done: set[str] = set()
    coupled: list[str] = []

    def resolve(jname: str, path: tuple[str, ...]) -> None:
        if jname in done or jname not in rules:
            return
        if jname in path:  # a cycle: the URDF checker (io.urdf.tree.check_mimics) refuses it
            return
        leader, mult, offset = rules[jname]
        resolve(leader, (*path, jname))
        done.add(jname)
        if not (full.existJointName(jname) and full.existJointName(leader)):
            return
        value = mult * joint_value(full, q, leader) + offset
        apply_values(full, q, {jname: value})
        if leader in arm_joints:
            coupled.append(f"{jname} (mimics {leader})")

    for jname in rules:
        resolve(jname, ())
    if coupled:
        warnings.warn(
            f"mimic joint(s) {', '.join(coupled)} follow an arm joint; ftpin holds them at "
            "their value for the reference configuration (the coupling is not modelled)",
            FtpinWarning,
            stacklevel=4,
        )


def arm_values(full: pin.Model, q_full: FloatArray, names: Sequence[str]) -> FloatArray:
    """The values [rad | m] of the joints ``names`` in a configuration of ``full``."""
    out = np.empty(len(names))
    for k, jname in enumerate(names):
        jm = full.joints[int(full.getJointId(jname))]
        i = jm.idx_q
        out[k] = np.arctan2(q_full[i + 1], q_full[i]) if jm.nq == 2 else q_full[i]
    return out
