"""The arm's serial chain: which frame is the tool when nobody says, and which joints move it.

**Arm joints** of a tool frame are the moving (revolute, continuous, prismatic) joints on the
path from the root to it that mimic no other joint and are not held (:func:`arm_joints`).

**The default tool frame** (:func:`default_tip`), the rule a roboticist applies by eye:

1. A *gripper joint* is a moving joint whose name holds one of the words of
   :data:`GRIPPER_WORDS` (finger, gripper, jaw, thumb, knuckle, claw, hand); a name's words are
   split at ``_``, ``-``, ``.``, digits and lower-to-upper case changes, and a word may carry
   a suffix (``fingers``, ``Gripper2``). A gripper joint and everything below it is a
   gripper branch.
2. The arm is the chain from the root with the most arm joints outside gripper branches (the
   first in document order on a tie: e.g. a humanoid's left arm).
3. Its tool frame is a link rigidly attached to that chain's last arm joint (through fixed or
   held joints only): the first whose name holds a word of :data:`TOOL_WORDS`, in that order
   of preference (tcp, grasp, tool, eef, ee, end/effector, flange, tip), else the one with
   the most fixed joints below the last arm joint, else the first.
4. A robot whose every arm joint lies in a gripper branch (a hand, a finger robot) is taken
   as it is: its gripper joints count.
"""

from __future__ import annotations

import re
from collections.abc import Collection

from ftpin.errors import FtpinError
from ftpin.io.urdf.model import UrdfInfo

__all__ = [
    "ARM_JOINT_TYPES",
    "DEFAULT_TIP_RULE",
    "GRIPPER_WORDS",
    "TOOL_WORDS",
    "arm_joints",
    "default_tip",
    "is_gripper_joint",
    "name_words",
]

ARM_JOINT_TYPES: tuple[str, ...] = ("revolute", "continuous", "prismatic")
"""The URDF joint types an arm joint may have."""

GRIPPER_WORDS: tuple[str, ...] = ("finger", "gripper", "jaw", "thumb", "knuckle", "claw", "hand")
"""Words that make a moving joint a gripper joint (rule 1 of :func:`default_tip`)."""

TOOL_WORDS: tuple[tuple[str, ...], ...] = (
    ("tcp",),
    ("grasp", "grasping"),
    ("tool",),
    ("eef",),
    ("ee",),
    ("end", "effector"),
    ("flange",),
    ("tip",),
)
"""Words of a tool-frame name, most preferred first (rule 3 of :func:`default_tip`)."""

DEFAULT_TIP_RULE = "ftpin's default: the end of the longest chain without finger or gripper joints"
"""How the default tool frame was chosen, as :attr:`ftpin.Arm.tip_source` says it."""

_WORD = re.compile(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+")


def name_words(name: str) -> list[str]:
    """The lower-case words of a link or joint name (``jointGripper`` -> ``joint``, ``gripper``)."""
    return [w.lower() for w in _WORD.findall(name)]


def is_gripper_joint(name: str) -> bool:
    """Whether a moving joint's name makes it a gripper joint (a word of :data:`GRIPPER_WORDS`)."""
    return any(w.startswith(g) for w in name_words(name) for g in GRIPPER_WORDS)


def _is_arm_joint(info: UrdfInfo, name: str, held: Collection[str]) -> bool:
    joint = info.joints[name]
    return joint.type in ARM_JOINT_TYPES and joint.mimic is None and name not in held


def arm_joints(info: UrdfInfo, tip_link: str, held: Collection[str] = ()) -> list[str]:
    """The arm joints of ``tip_link``: moving, non-mimic, not held, on its chain, root first."""
    return [j for j in info.chain(tip_link) if _is_arm_joint(info, j, held)]


def _tool_rank(name: str) -> int:
    words = name_words(name)
    for rank, group in enumerate(TOOL_WORDS):
        if any(w.startswith(t) if len(t) > 2 else w == t for w in words for t in group):
            return rank
    return len(TOOL_WORDS)


def default_tip(info: UrdfInfo, held: Collection[str] = ()) -> tuple[str, str]:
    """The default tool frame (see the module docstring) and how it was chosen.

    Returns:
        ``(link, source)``: the link name and a sentence for :attr:`ftpin.Arm.tip_source`.

    Raises:
        FtpinError: No link is moved by an arm joint.
    """
    for grippers_count in (False, True):
        # per link: (arm joints above, joints since the last arm joint or -1 if one moves,
        # whether it is in a gripper branch, the last arm joint)
        state: dict[str, tuple[int, int, bool, str]] = {info.root: (0, 0, False, "")}
        order = [info.root]
        for link in order:  # grows as it goes: breadth first over the tree
            depth, steps, gripper, last = state[link]
            for jname in info.child_joints(link):
                joint = info.joints[jname]
                g = gripper or (joint.type != "fixed" and is_gripper_joint(jname))
                if _is_arm_joint(info, jname, held) and (grippers_count or not g):
                    state[joint.child] = (depth + 1, 0, g, jname)
                elif joint.type == "fixed" or jname in held:
                    state[joint.child] = (depth, steps + 1 if steps >= 0 else -1, g, last)
                else:
                    state[joint.child] = (depth, -1, g, last)
                order.append(joint.child)
        cands = [
            k
            for k in order
            if state[k][0] > 0 and state[k][1] >= 0 and (grippers_count or not state[k][2])
        ]
        if cands:
            break
    else:
        raise FtpinError(
            f"robot {info.name!r} has no link moved by an arm joint (revolute, continuous or "
            "prismatic, not a mimic); there is no arm to analyse"
        )
    best = max(state[k][0] for k in cands)
    chains = list(dict.fromkeys(state[k][3] for k in cands if state[k][0] == best))
    group = [k for k in cands if state[k][0] == best and state[k][3] == chains[0]]
    tip = min(group, key=lambda k: (_tool_rank(k), -state[k][1], group.index(k)))
    more = f"; the first of {len(chains)} such chains" if len(chains) > 1 else ""
    return tip, f"{DEFAULT_TIP_RULE}, {best} arm joints{more}"
