"""An arm as read from its robot description: what :class:`ftpin.Arm` is built from.

:func:`describe_arm` reads a URDF (file, text, or ``.urdf.xacro`` expanded by
:mod:`ftpin.io.xacro`) and its SRDF, chooses the tool frame (given, else the SRDF end
effector that ends the longest arm and lies beyond no gripper joint, else
:func:`ftpin.serial_chain.default_tip`), the arm joints (the moving, non-mimic,
not held joints on its chain), the reference posture (given, else an SRDF ``group_state``,
else the middle of the joint limits), holds every other joint there (:mod:`ftpin.held_joints`)
and couples the followers of arm joints to their leaders (:mod:`ftpin.mimic`).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.errors import (
    DynamicsUnavailableError,
    FtpinError,
    FtpinWarning,
    UnknownFrameError,
    UrdfError,
)
from ftpin.held_joints import (
    apply_mimic,
    apply_values,
    check_hold,
    check_state_values,
    joint_value,
    middle_configuration,
    reduce_model,
    warn_outside_limits,
)
from ftpin.io.files import as_path, shown_path
from ftpin.io.srdf import (
    find_srdf_for,
    read_design_task,
    read_end_effectors,
    read_group_state_values,
    read_group_states,
)
from ftpin.io.urdf.check import check_urdf, read_urdf
from ftpin.io.urdf.dynamics import check_dynamics
from ftpin.io.urdf.meshes import package_dir_list, safe_package_dirs_for
from ftpin.io.urdf.model import UrdfInfo
from ftpin.io.xacro import is_xacro, read_xacro
from ftpin.io.xml import looks_like_xml
from ftpin.mimic import MimicJoint, couple, mimic_joints
from ftpin.serial_chain import ARM_JOINT_TYPES, arm_joints, default_tip, is_gripper_joint

__all__ = ["ArmDescription", "describe_arm", "dynamics_problem", "frame_id", "frame_names"]

FloatArray = NDArray[np.float64]

_REFERENCE_NAMES = ("nominal", "default", "home", "ready")
_FRAME_PREFERENCE = (
    pin.FrameType.BODY,
    pin.FrameType.OP_FRAME,
    pin.FrameType.FIXED_JOINT,
    pin.FrameType.JOINT,
    pin.FrameType.SENSOR,
)


@dataclass(frozen=True)
class ArmDescription:
    """Everything an :class:`ftpin.Arm` is built from (see its attributes of the same names).

    Attributes:
        plain_model: Pinocchio model of the arm joints and the followers of arm joints, the
            followers still ordinary joints (:func:`ftpin.mimic.couple` couples them).
        mimics: The followers of arm joints.
        held: The joints held by request and the values [rad | m] they are held at.
        tip_source: How the tool frame was chosen.
    """

    name: str
    plain_model: pin.Model
    mimics: tuple[MimicJoint, ...]
    full_model: pin.Model
    q_full_ref: FloatArray
    joint_names: tuple[str, ...]
    tip: str
    tip_source: str
    held: Mapping[str, float]
    q_ref: FloatArray
    urdf_xml: str
    urdf_path: Path | None
    package_dirs: tuple[Path, ...]
    info: UrdfInfo
    reference_source: str
    dynamics_problem: str | None
    default_task: str


def frame_names(model: pin.Model) -> list[str]:
    """The distinct frame names of ``model``, in order."""
    return list(dict.fromkeys(f.name for f in model.frames))


def frame_id(model: pin.Model, name: str) -> int:
    """Index of the frame called ``name``; a body frame wins over a joint frame of that name.

    ``Model.getFrameId`` raises when several frames share a name (a link and its joint) and
    returns ``nframes`` for a missing one, which crashes Jacobian routines: never pass a name
    through it unchecked.

    Raises:
        UnknownFrameError: No frame of that name (lists the frames).
    """
    matches = [(k, f.type) for k, f in enumerate(model.frames) if f.name == name]
    if not matches:
        raise UnknownFrameError(name, frame_names(model))
    rank = {t: i for i, t in enumerate(_FRAME_PREFERENCE)}
    return int(min(matches, key=lambda kt: rank.get(kt[1], len(rank)))[0])


def describe_arm(
    urdf: str | bytes | os.PathLike[str],
    tip: str | None = None,
    *,
    srdf: str | os.PathLike[str] | None = None,
    reference: str | None = None,
    package_dirs: Sequence[str | os.PathLike[str]] | None = None,
    name: str | None = None,
    hold: Mapping[str, float | None] | Iterable[str] | None = None,
    xacro_args: Mapping[str, str] | None = None,
    posture: Sequence[float] | None = None,
) -> ArmDescription:
    """Read a robot description into an :class:`ArmDescription` (the arguments are those of
    :meth:`ftpin.Arm.from_urdf`; ``posture``: values [rad | m] of the arm joints, before any is
    held, that replace the SRDF's reference posture).

    Raises:
        UrdfError: Unreadable or malformed URDF, xacro or SRDF (names the element and line).
        UnknownFrameError: ``tip`` is not a frame of the model (lists the frames).
        ConfigurationError: A joint to hold that is not a joint, or a value outside its limits.
        FtpinError: Any other impossible request (names it).
    """
    for value, what in (
        (tip, "tip (a frame name)"),
        (reference, "reference (an SRDF group_state name)"),
        (name, "name"),
    ):
        if value is not None and not isinstance(value, str):
            raise FtpinError(
                f"{what} must be a string; got {value!r} of type {type(value).__name__}"
            )
    dirs = package_dir_list(package_dirs)
    path: Path | None = None
    if not (isinstance(urdf, bytes) or (isinstance(urdf, str) and looks_like_xml(urdf))):
        path = as_path(urdf, "URDF", error=lambda m: UrdfError(m, source=shown_path(str(urdf))))
    xacro = path is not None and is_xacro(path)
    if not xacro:
        xml, info = read_urdf(urdf if path is None else path)  # checks the path, unresolved
        if xacro_args:
            raise FtpinError("xacro_args apply to a .xacro file; this robot is a URDF")
    if path is not None:
        path = path.resolve()
        dirs = dirs or [*safe_package_dirs_for(path), path.parent]  # ROS: the package's parent
    if xacro and path is not None:
        xml = read_xacro(path, package_dirs=dirs, args=xacro_args)
        info = check_urdf(xml, source=shown_path(path))
    for message in info.warnings:
        warnings.warn(message, FtpinWarning, stacklevel=3)
    try:
        full = pin.buildModelFromXML(xml)
    except Exception as exc:  # pinocchio's message is generic; ours ran first
        raise UrdfError(
            f"Pinocchio could not build a model: {exc}", source=str(path or "<string>")
        ) from None
    srdf_path = as_path(srdf, "SRDF") if srdf is not None else None
    if srdf_path is None and path is not None:
        srdf_path = find_srdf_for(path)
    states: dict[str, dict[str, float]] = {}
    ends: list[str] = []
    task: str | None = None
    if srdf_path is not None:
        states = read_group_states(srdf_path)
        check_state_values(info, read_group_state_values(srdf_path), srdf_path)
        ends = [e.parent_link for e in read_end_effectors(srdf_path)]
        task = read_design_task(srdf_path)
    if reference is not None and reference not in states:
        raise FtpinError(
            f"no group_state {reference!r} in {srdf_path if srdf_path else '(no SRDF)'}; "
            f"available: {', '.join(states) or '(none)'}"
        )
    mimics = mimic_joints(info)
    held = check_hold(info, hold, mimics)
    if tip is not None:
        tip_source = "given"
    elif ends := [  # the SRDF end effector that ends the longest arm, not beyond a gripper
        e for e in ends if e in info.links and not _beyond_gripper(info, e)
    ]:
        tip = max(ends, key=lambda e: (len(arm_joints(info, e, held)), -ends.index(e)))
        tip_source = "the SRDF's end effector" + (" (of the longest arm)" if len(ends) > 1 else "")
    else:
        tip, tip_source = default_tip(info, held)
    if not full.existFrame(tip):
        raise UnknownFrameError(tip, frame_names(full))
    chain = _chain_joints(full, info, tip, source=str(path or "<string>"))
    q_full, ref_source = _reference(full, info, chain, states, reference, posture)
    apply_values(full, q_full, {k: v for k, v in held.items() if v is not None})
    apply_mimic(full, q_full, mimics.values())
    joints = [j for j in chain if j not in held]
    if not joints:
        raise FtpinError(
            f"every arm joint between the root and frame {tip!r} is held "
            f"({', '.join(chain)}); hold fewer joints"
        )
    coupled = tuple(m for m in mimics.values() if m.leader in joints)
    keep = {*joints, *(m.follower for m in coupled)}
    lock = [j for j in range(1, full.njoints) if full.names[j] not in keep]
    plain = reduce_model(full, lock, q_full) if lock else full.copy()
    return ArmDescription(
        name=name or info.name or "robot",
        plain_model=plain,
        mimics=coupled,
        full_model=full,
        q_full_ref=q_full,
        joint_names=tuple(joints),
        tip=tip,
        tip_source=tip_source,
        held={k: joint_value(full, q_full, k) for k in held},
        q_ref=np.array([joint_value(full, q_full, j) for j in joints]),
        urdf_xml=xml,
        urdf_path=path,
        package_dirs=tuple(dirs),
        info=info,
        reference_source=ref_source,
        dynamics_problem=dynamics_problem(plain, info, joints, coupled),
        default_task=task or "spatial",
    )


def _beyond_gripper(info: UrdfInfo, link: str) -> bool:
    """Whether a moving joint of ``link``'s chain is a gripper joint."""
    return any(is_gripper_joint(j) for j in info.chain(link) if info.joints[j].type != "fixed")


def _chain_joints(full: pin.Model, info: UrdfInfo, tip: str, *, source: str) -> list[str]:
    """The moving, non-mimic joints on the chain to ``tip``, root first (held ones included).

    Raises:
        FtpinError: A joint on the chain of another type (planar, floating), or none at all.
    """
    chain: list[str] = []
    j = int(full.frames[frame_id(full, tip)].parentJoint)
    while j > 0:
        uj = info.joints.get(full.names[j])
        if uj is None:
            raise UrdfError(
                f"joint {full.names[j]!r} of the Pinocchio model is not in the URDF", source=source
            )
        if uj.mimic is None:
            if uj.type not in ARM_JOINT_TYPES:
                raise FtpinError(
                    f"joint {uj.name!r} on the chain to {tip!r} is of type {uj.type!r}; ftpin "
                    f"analyses fixed-base arms whose joints are {', '.join(ARM_JOINT_TYPES)}"
                )
            chain.append(uj.name)
        j = int(full.parents[j])
    if not chain:
        raise FtpinError(
            f"no actuated joint between the root and frame {tip!r}; choose another tool frame"
        )
    return chain[::-1]


def _reference(
    full: pin.Model,
    info: UrdfInfo,
    chain: Sequence[str],
    states: Mapping[str, Mapping[str, float]],
    reference: str | None,
    posture: Sequence[float] | None,
) -> tuple[FloatArray, str]:
    """The reference configuration of ``full`` and where it came from: ``posture`` (values of
    the ``chain`` joints), else the SRDF group_state ``reference`` or the first of
    nominal/default/home/ready, else the middle of the joint limits."""
    q = middle_configuration(full, info)
    if posture is not None:
        apply_values(full, q, dict(zip(chain, posture, strict=True)))
        return q, "ftpin's reference posture"
    name = reference or next((s for s in _REFERENCE_NAMES if s in states), None)
    if name is None:
        return q, "middle of the joint limits"
    values = states[name]
    warn_outside_limits(info, values, f"SRDF group_state {name!r}")
    apply_values(full, q, values)
    source = f"SRDF group_state {name!r}"
    missing = [j for j in chain if j not in values]
    if missing:
        source += f" (joints {', '.join(missing)} at the middle of their limits)"
    return q, source


def dynamics_problem(
    model: pin.Model, info: UrdfInfo, joints: Sequence[str], mimics: Sequence[MimicJoint] = ()
) -> str | None:
    """Why the arm's inertia is not physical, or None (``model``: the uncoupled arm model)."""
    moving = [f.name for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint > 0]
    try:
        check_dynamics(info, [m for m in moving if m in info.links], joints=joints)
    except DynamicsUnavailableError as exc:
        return str(exc)
    coupled = couple(model, mimics)
    H = pin.crba(coupled, coupled.createData(), pin.neutral(coupled))
    H = np.triu(H) + np.triu(H, 1).T
    try:
        np.linalg.cholesky(H)
    except np.linalg.LinAlgError:
        return (
            "the joint-space inertia matrix is singular: some joint moves no mass "
            "(links without <inertial>)"
        )
    return None
