"""Mimic joints: URDF ``<mimic>`` couplings, resolved to their leaders and modelled in Pinocchio.

A mimic joint (the *follower*) moves as ``q_f = multiplier * q_leader + offset``; a mimic of a
mimic is resolved to the first joint of its chain that mimics nothing (multipliers multiply,
offsets compose). A follower of an arm joint is modelled, not held: :func:`couple` turns it
into a Pinocchio ``JointModelMimic`` (``pin.transformJointIntoMimic``), so it has no
configuration or velocity of its own, the leader's Jacobian column carries the follower's
motion, and ``crba`` gives the coupled inertia Tᵀ H T (T the mimic map, ``docs/theory.md``
§1). A follower of a held joint is held at the value its leader's gives.

Pinocchio 4.1 models a mimic only between joints of the same configuration size (a
continuous joint, stored as cos and sin, mimics only a continuous joint) and only when the
follower comes after its leader in the kinematic tree; other couplings are refused. A
Pinocchio model with mimic joints crashes the interpreter once unpickled, so ftpin pickles
the uncoupled model and couples it again (:class:`ftpin.arm.Arm` does).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import pinocchio as pin

from ftpin.errors import FtpinError
from ftpin.io.urdf.model import UrdfInfo

__all__ = ["MimicJoint", "couple", "mimic_joints"]


@dataclass(frozen=True)
class MimicJoint:
    """A follower and the joint it moves with: ``q_follower = multiplier * q_leader + offset``.

    Attributes:
        follower: The mimic joint.
        leader: The joint it follows (resolved: a joint that mimics nothing).
        multiplier: Ratio of the follower's motion to the leader's [1, or m/rad, rad/m].
        offset: The follower's value when the leader is at 0 [rad | m].
    """

    follower: str
    leader: str
    multiplier: float
    offset: float

    def value(self, leader_value: float) -> float:
        """The follower's value [rad | m] for a leader value [rad | m]."""
        return self.multiplier * leader_value + self.offset


def mimic_joints(info: UrdfInfo) -> dict[str, MimicJoint]:
    """The moving mimic joints of a checked URDF, each resolved to a leader that mimics nothing.

    A chain ``c -> b -> a`` (``c`` mimics ``b``, which mimics ``a``) gives ``c`` the leader ``a``,
    multiplier ``m_c m_b`` and offset ``m_c o_b + o_c``. Fixed joints with a ``<mimic>`` do not
    move and are left out. The URDF checker refused mimic cycles.
    """
    out: dict[str, MimicJoint] = {}
    for joint in info.joints.values():
        if joint.mimic is None or joint.type == "fixed":
            continue
        leader, mult, off = joint.mimic, joint.mimic_multiplier, joint.mimic_offset
        while (up := info.joints[leader]).mimic is not None:  # ends: no cycles
            leader, mult, off = up.mimic, mult * up.mimic_multiplier, mult * up.mimic_offset + off
        out[joint.name] = MimicJoint(joint.name, leader, mult, off)
    return out


def couple(model: pin.Model, mimics: Iterable[MimicJoint]) -> pin.Model:
    """``model`` with each follower turned into a mimic of its leader (both must be joints of
    ``model``); ``model`` itself when there is none.

    Raises:
        FtpinError: A coupling Pinocchio cannot model (names both joints and why): joints of
            different configuration sizes (continuous with revolute or prismatic), or a
            follower before its leader in the tree.
    """
    out = model
    for m in mimics:
        ids = [int(out.getJointId(name)) for name in (m.leader, m.follower)]
        lead, fol = (out.joints[i] for i in ids)
        why = ""
        if lead.nq != fol.nq or lead.nv != 1 or fol.nv != 1:
            why = (
                "their configurations differ in size (a continuous joint can mimic only a "
                "continuous joint)"
            )
        elif ids[1] < ids[0]:
            why = f"{m.follower!r} comes before {m.leader!r} in the kinematic tree"
        if why:
            raise FtpinError(
                f"mimic joint {m.follower!r} follows arm joint {m.leader!r}, but Pinocchio cannot "
                f"model that coupling: {why}; hold {m.leader!r} (--hold / hold=) or choose a "
                "tool frame whose chain does not include it"
            )
        out = pin.transformJointIntoMimic(out, ids[0], ids[1], m.multiplier, m.offset)
    return out
