"""URDF builders for tests: random serial arms (the planar 3R is ftpin.robots.planar_3r_urdf)."""

from __future__ import annotations

import numpy as np

from ftpin.robots import planar_3r_urdf

__all__ = [
    "planar_3r_closed_form",
    "planar_3r_urdf",
    "random_arm_urdf",
    "random_mixed_urdf",
    "scale_inertia",
]


def _box_link(name: str, m: float, edges: tuple[float, float, float], com: np.ndarray) -> str:
    """A link of mass ``m`` [kg]: a solid box of the given edges [m] centred at ``com`` [m],
    I = m/12 diag(b^2 + c^2, a^2 + c^2, a^2 + b^2)."""
    a, b, c = edges
    ixx, iyy, izz = m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12
    return (
        f'<link name="{name}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}"/>'
        f'<mass value="{m}"/><inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" '
        f'iyz="0"/></inertial></link>'
    )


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
        parts.append(_box_link(f"l{k}", m, (a, b, c), rng.uniform(-0.1, 0.1, 3)))
        parent = f"l{k}"
    parts.append(
        f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        '<child link="tool"/><origin xyz="0.1 0.05 0.2"/></joint><link name="tool"/>'
    )
    parts.append("</robot>")
    return "\n".join(parts)


def random_mixed_urdf(seed: int, n: int = 7) -> str:
    """A random serial arm: random axes and offsets, one continuous and one prismatic joint,
    physical box inertias."""
    rng = np.random.default_rng(seed)
    parts = ['<?xml version="1.0"?>\n<robot name="rand">\n<link name="base"/>\n']
    for k in range(n):
        m = rng.uniform(0.5, 5.0)
        a, b, c = rng.uniform(0.05, 0.4, 3)
        parts.append(_box_link(f"l{k}", m, (a, b, c), rng.uniform(-0.1, 0.1, 3)) + "\n")
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        xyz = rng.uniform(-0.3, 0.3, 3) if k else np.zeros(3)
        kind = "continuous" if k == 2 else "prismatic" if k == 4 else "revolute"
        limit = (
            ""
            if kind == "continuous"
            else (
                '<limit lower="-0.3" upper="0.3" effort="1" velocity="1"/>'
                if kind == "prismatic"
                else '<limit lower="-2.8" upper="2.8" effort="1" velocity="1"/>'
            )
        )
        parent = "base" if k == 0 else f"l{k - 1}"
        parts.append(
            f'<joint name="j{k}" type="{kind}"><parent link="{parent}"/><child link="l{k}"/>'
            f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rng.uniform(-1, 1)} 0 0"/>'
            f'<axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>{limit}</joint>\n'
        )
    parts.append(
        f'<link name="tool"/><joint name="tj" type="fixed"><parent link="l{n - 1}"/>'
        '<child link="tool"/><origin xyz="0.1 0.05 0.2"/></joint>\n</robot>\n'
    )
    return "".join(parts)


def planar_3r_closed_form(
    q: np.ndarray, lengths: tuple[float, ...] = (1.0, 1.0, 1.0), mass: float = 10.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tool position (2,), Jacobian of rows vx, vy (2, n) and joint-space inertia (n, n) of a
    planar arm of thin rods (links along x, joints about z), by hand: no Pinocchio.

    Link k is a uniform rod of ``mass`` [kg] and length l_k [m], I_zz = m l_k^2 / 12 about its
    centre; H = sum_k m Jv_k^T Jv_k + I_k Jw_k^T Jw_k with Jv_k the Jacobian of the centre
    (column j = z x (c_k - o_j)) and Jw_k = [1 .. 1 0 .. 0].
    """
    n = len(lengths)
    angles = np.cumsum(q)
    u = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # link directions
    joints = np.vstack([np.zeros(2), np.cumsum(np.asarray(lengths)[:, None] * u, axis=0)])
    tip = joints[-1]

    def jv(p: np.ndarray, upto: int) -> np.ndarray:
        out = np.zeros((2, n))
        for j in range(upto + 1):
            d = p - joints[j]
            out[:, j] = (-d[1], d[0])  # z x d
        return out

    J = jv(tip, n - 1)
    H = np.zeros((n, n))
    for k, length in enumerate(lengths):
        c = joints[k] + 0.5 * length * u[k]
        Jv = jv(c, k)
        Jw = np.array([1.0 if j <= k else 0.0 for j in range(n)])
        H += mass * Jv.T @ Jv + mass * length**2 / 12.0 * np.outer(Jw, Jw)
    return tip, J, H


def scale_inertia(xml: str, c: float) -> str:
    """Every mass and inertia tensor of a URDF times ``c`` (d then scales by c^-m)."""
    import re

    out = re.sub(
        r'<mass value="([^"]+)"', lambda mt: f'<mass value="{float(mt.group(1)) * c!r}"', xml
    )
    for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
        out = re.sub(
            rf'\b{key}="([^"]+)"', lambda mt, k=key: f'{k}="{float(mt.group(1)) * c!r}"', out
        )
    return out
