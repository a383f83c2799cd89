"""URDF builders for tests: the seed's planar 3R and random serial arms."""

from __future__ import annotations

import numpy as np


def _rod_inertial(mass: float, length: float, axis: str = "x") -> str:
    # uniform thin rod about its centre: I = m l^2 / 12 across it; a tiny moment along it keeps
    # the tensor positive definite without changing rotations about the other axes
    i_across = mass * length**2 / 12.0
    i_along = 1e-9
    ixx, iyy, izz = (i_along, i_across, i_across) if axis == "x" else (i_across, i_across, i_along)
    return (
        f'<inertial><origin xyz="{length / 2 if axis == "x" else 0} 0 '
        f'{length / 2 if axis == "z" else 0}"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def planar_3r_urdf(
    mass: float = 10.0, lengths: tuple[float, ...] = (1.0, 1.0, 1.0), with_inertia: bool = True
) -> str:
    """The seed's chapter 6 planar 3R: unit links along x, joints about z, 10 kg thin rods."""
    parts = ['<?xml version="1.0"?>', '<robot name="planar3r">', '<link name="base_link"/>']
    parent = "base_link"
    x = 0.0
    for k, L in enumerate(lengths, start=1):
        parts.append(
            f'<joint name="joint{k}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{k}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
            f'<limit lower="-3.14159" upper="3.14159" effort="100" velocity="2"/></joint>'
        )
        inertial = _rod_inertial(mass, L) if with_inertia else ""
        parts.append(f'<link name="link{k}">{inertial}</link>')
        parent = f"link{k}"
        x = L
    parts.append(
        f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="tool"/><origin xyz="{lengths[-1]} 0 0"/></joint>'
    )
    parts.append('<link name="tool"/>')
    parts.append("</robot>")
    return "\n".join(parts)


def random_arm_urdf(n: int, seed: int = 0, prismatic: tuple[int, ...] = ()) -> str:
    """A random serial arm: random joint origins and axes, random (physical) link inertias."""
    rng = np.random.default_rng(seed)
    parts = ['<?xml version="1.0"?>', f'<robot name="random{n}">', '<link name="base_link"/>']
    parent = "base_link"
    for k in range(1, n + 1):
        xyz = rng.uniform(-0.4, 0.4, 3)
        rpy = rng.uniform(-np.pi, np.pi, 3)
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        kind = "prismatic" if k - 1 in prismatic else "revolute"
        lim = (-0.5, 0.5) if kind == "prismatic" else (-2.5, 2.5)
        parts.append(
            f'<joint name="j{k}" type="{kind}"><parent link="{parent}"/><child link="l{k}"/>'
            f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>'
            f'<axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>'
            f'<limit lower="{lim[0]}" upper="{lim[1]}" effort="10" velocity="1"/></joint>'
        )
        m = rng.uniform(0.5, 3.0)
        p = rng.uniform(0.01, 0.05, 3)  # principal moments sum pairwise > third: use a box
        a, b, c = p
        ixx, iyy, izz = m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12
        com = rng.uniform(-0.1, 0.1, 3)
        parts.append(
            f'<link name="l{k}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}"/>'
            f'<mass value="{m}"/><inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" '
            f'iyz="0"/></inertial></link>'
        )
        parent = f"l{k}"
    parts.append(
        f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        '<child link="tool"/><origin xyz="0.1 0.05 0.2"/></joint><link name="tool"/>'
    )
    parts.append("</robot>")
    return "\n".join(parts)
