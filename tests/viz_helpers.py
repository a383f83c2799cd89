"""Helpers of the viz tests (imported by hand): a small primitive-geometry arm written as a
URDF, a generic configuration, an independent Pinocchio model of an arm, and a scene drawn
with its warnings recorded."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ftpin.viz import FailureScene, VizWarning

if TYPE_CHECKING:  # pragma: no cover
    from ftpin.arm import Arm

__all__ = [
    "chain_urdf",
    "drawn_with_warnings",
    "full_q",
    "generic_q",
    "independent_tool",
    "visual_count",
    "write_chain",
]

_AXES = {"z": "0 0 1", "y": "0 1 0", "x": "1 0 0"}


def chain_urdf(
    axes: Sequence[str] = ("z", "y", "y", "z", "y", "z", "y", "z"),
    length: float = 0.25,
    *,
    mesh: str | None = None,
    name: str = "chain",
) -> str:
    """A serial arm: revolute joints about the given local axes, links ``length`` [m] along z.

    Each link is a cylinder (visual) with the inertia of a solid cylinder of 1 kg; the tool
    frame ``tool`` sits ``length`` above the last joint. ``mesh`` (a filename) adds a mesh
    visual to the first link, to test mesh resolution.
    """
    r = 0.04
    m = 1.0
    ixx = m * (3 * r * r + length * length) / 12
    izz = m * r * r / 2
    parts = [
        f'<robot name="{name}">',
        '<link name="base"><visual><geometry><box size="0.2 0.2 0.05"/></geometry></visual></link>',
    ]
    parent = "base"
    for k, ax in enumerate(axes, start=1):
        z0 = 0.025 if k == 1 else length
        mesh_xml = (
            f'<visual><geometry><mesh filename="{mesh}"/></geometry></visual>'
            if mesh and k == 1
            else ""
        )
        parts.append(
            f'<link name="link{k}">'
            f'<visual><origin xyz="0 0 {length / 2}"/><geometry>'
            f'<cylinder radius="{r}" length="{length}"/></geometry>'
            f'<material name="m{k}"><color rgba="0.9 0.5 0.1 1"/></material></visual>{mesh_xml}'
            f'<inertial><origin xyz="0 0 {length / 2}"/><mass value="{m}"/>'
            f'<inertia ixx="{ixx}" iyy="{ixx}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial>'
            f"</link>"
            f'<joint name="joint{k}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{k}"/><origin xyz="0 0 {z0}"/><axis xyz="{_AXES[ax]}"/>'
            f'<limit lower="-3.1" upper="3.1" effort="100" velocity="2"/></joint>'
        )
        parent = f"link{k}"
    parts.append('<link name="tool"/>')
    parts.append(
        f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="tool"/><origin xyz="0 0 {length}"/></joint>'
    )
    parts.append("</robot>")
    return "\n".join(parts)


def write_chain(folder: Path, **kwargs: object) -> Path:
    """Write :func:`chain_urdf` to ``folder/chain.urdf``."""
    path = folder / "chain.urdf"
    path.write_text(chain_urdf(**kwargs))  # type: ignore[arg-type]
    return path


def generic_q(n: int, seed: int = 3) -> np.ndarray:
    """A reproducible configuration away from singularities."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.2, 1.2, n)


def independent_tool(arm: Arm, frame: str = "tool") -> tuple[pin.Model, pin.Data, int]:
    """A Pinocchio model of the arm built anew from its URDF text, its data and ``frame``'s id."""
    model = pin.buildModelFromXML(arm.urdf_xml)  # not arm.model: built anew from the text
    return model, model.createData(), int(model.getFrameId(frame))


def full_q(model: pin.Model, arm: Arm, q: np.ndarray) -> np.ndarray:
    """The arm's configuration ``q`` as a configuration of the full ``model`` (others neutral)."""
    out = pin.neutral(model)
    for k, name in enumerate(arm.joint_names):
        out[model.joints[model.getJointId(name)].idx_q] = q[k]
    return out


def drawn_with_warnings(arm: Arm) -> tuple[FailureScene, list[str]]:
    """The scene of ``arm`` at :func:`generic_q` (no animation) and the messages of the
    :class:`~ftpin.viz.VizWarning` s given while it was drawn."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = FailureScene(arm, generic_q(arm.n), animate=False)
    return scene, [str(w.message) for w in caught if issubclass(w.category, VizWarning)]


def visual_count(scene: FailureScene) -> int:
    """How many visual objects the scene holds (the chain: its base box and 8 links)."""
    return len([p for p in scene.object_paths() if "/visual" in p])
