"""The planar nR arm of the tutorials: its URDF, its joint positions, its drawing, the
velocity or acceleration ellipse a 2 x k map draws, and a map over (θ₂, θ₃).

The tutorials import this module from their own folder (``from planar import ...``); it is
not part of ftpin. The arm is the dissertation's chapter-6 example when called with the
defaults: three unit links along x, joints about z, each link a uniform thin rod of 10 kg
(I = m l² / 12 about its centre), tool frame ``tool`` at the tip.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes
from mpl_toolkits.mplot3d import Axes3D
from numpy.typing import ArrayLike, NDArray

import ftpin
from ftpin.analysis import ConfigurationMap, configuration_map

__all__ = [
    "brute_force_ftw",
    "draw_arm",
    "draw_ranking",
    "draw_theta23_surface",
    "ellipse",
    "joint_points",
    "planar_urdf",
    "theta23_map",
]


def planar_urdf(lengths: Sequence[float] = (1.0, 1.0, 1.0), mass: float = 10.0) -> str:
    """URDF text of a planar nR arm: links along x, joints about z, uniform thin rods.

    Args:
        lengths: Link lengths l₁ … lₙ [m].
        mass: Mass of every link [kg].

    Returns:
        The URDF, with joints ``joint1`` … ``jointN`` and the tool frame ``tool``.
    """
    parts = [f'<robot name="planar{len(lengths)}r">', '<link name="base_link"/>']
    parent, x = "base_link", 0.0
    for k, length in enumerate(lengths, start=1):
        rod = mass * length**2 / 12.0  # I = m l^2 / 12 about the rod's centre [kg m^2]
        parts.append(
            f'<joint name="joint{k}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{k}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
            '<limit lower="-3.1416" upper="3.1416" effort="100" velocity="2"/></joint>'
        )
        parts.append(
            f'<link name="link{k}"><inertial><origin xyz="{length / 2} 0 0"/>'
            f'<mass value="{mass}"/><inertia ixx="1e-9" iyy="{rod}" izz="{rod}" '
            'ixy="0" ixz="0" iyz="0"/></inertial></link>'
        )
        parent, x = f"link{k}", length
    parts.append(
        f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="tool"/><origin xyz="{x} 0 0"/></joint><link name="tool"/></robot>'
    )
    return "\n".join(parts)


def joint_points(arm: ftpin.Arm, q: ArrayLike) -> NDArray[np.float64]:
    """World (x, y) positions of the joints and then of the tool [m], from Pinocchio.

    Args:
        arm: A planar arm.
        q: One value per arm joint [rad].

    Returns:
        An (n + 1, 2) array: joint 1 … joint n, then the tool point.
    """
    pin.framesForwardKinematics(arm.model, arm.data, arm.to_pinocchio(q))
    pts = [arm.data.oMi[arm.model.getJointId(j)].translation[:2] for j in arm.joint_names]
    pts.append(arm.data.oMf[arm.tip_id].translation[:2])
    return np.array(pts)


def ellipse(
    M: ArrayLike, centre: ArrayLike, scale: float = 1.0, n: int = 200
) -> NDArray[np.float64]:
    """Image of the unit circle under the 2 × k map M (k ≥ 1), scaled and moved to centre.

    The boundary of {M u : ‖u‖ ≤ 1}, the ellipse with semi-axes the singular values of M
    along the left singular vectors; a rank-1 M gives a segment (docs/theory.md §2).

    Args:
        M: A 2 × k matrix, e.g. a Jacobian [m/rad] or J H⁻¹.
        centre: Where to draw it, (x, y) [m].
        scale: Drawing scale [m per unit of M's output].
        n: Points on the curve.

    Returns:
        An (n, 2) array of points.
    """
    U, s, _ = np.linalg.svd(np.asarray(M, dtype=float))
    t = np.linspace(0, 2 * np.pi, n)
    s = np.pad(s, (0, 2 - len(s)))
    circle = s[:, None] * np.vstack([np.cos(t), np.sin(t)])
    return np.asarray(centre, dtype=float) + scale * (U @ circle).T


def draw_arm(
    ax: Axes,
    arm: ftpin.Arm,
    q: ArrayLike,
    failed: Sequence[int] = (),
    colour: str = "k",
    label: str | None = None,
) -> NDArray[np.float64]:
    """Draw a planar arm at q: links as lines, joints as circles (failed ones red), the tool
    as a square, with equal axes labelled in metres.

    Args:
        ax: The axes to draw on.
        arm: A planar arm.
        q: One value per arm joint [rad].
        failed: 0-based indices of the joints to mark as failed.
        colour: Colour of the links.
        label: Legend label of the links.

    Returns:
        The points drawn, as :func:`joint_points` returns them [m].
    """
    P = joint_points(arm, q)
    ax.plot(P[:, 0], P[:, 1], "-", color=colour, lw=3, label=label)
    for k, p in enumerate(P[:-1]):
        face = "tab:red" if k in failed else "w"
        ax.plot(*p, "o", ms=10, mfc=face, mec=colour, mew=2)
    ax.plot(*P[-1], "s", color=colour, ms=6)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return P


def theta23_map(
    arm: ftpin.Arm, index: str, q: Sequence[float] = (0.0, 0.0, 0.0), grid: int = 121
) -> ConfigurationMap:
    """An index of the planar 3R's task ``vx,vy`` over (θ₂, θ₃) ∈ [−π, π]², θ₁ from q.

    Args:
        arm: The planar 3R.
        index: A map index of :func:`ftpin.configuration_map` (``"min_relative"``, ...).
        q: The configuration the map starts from; joints 2 and 3 vary [rad].
        grid: Points per axis.

    Returns:
        The map: ``values[i, j]`` at (θ₂, θ₃) = (``x[j]``, ``y[i]``).
    """
    return configuration_map(
        arm,
        index,
        ["joint2", "joint3"],
        grid=grid,
        x_range=(-np.pi, np.pi),
        y_range=(-np.pi, np.pi),
        q=np.asarray(q, dtype=float),
        task="vx,vy",
        progress=False,
    )


def draw_theta23_surface(
    ax: Axes, T2: ArrayLike, T3: ArrayLike, Z: ArrayLike, title: str, unit: str
) -> None:
    """Draw a map over (θ₂, θ₃) as a surface on 3-D axes, the angles in degrees.

    Args:
        ax: Axes made with ``projection="3d"``.
        T2: θ₂ at every grid point [rad] (``np.meshgrid(map.x, map.y)``).
        T3: θ₃ at every grid point [rad].
        Z: The values at the grid points.
        title: The axes' title.
        unit: The vertical axis' label, with its unit.
    """
    ax3 = cast(Axes3D, ax)
    ax3.plot_surface(np.degrees(T2), np.degrees(T3), Z, cmap="viridis", rstride=3, cstride=3, lw=0)
    ax3.set_title(title, fontsize=9)
    ax3.set_xlabel(r"$\theta_2$ [deg]")
    ax3.set_ylabel(r"$\theta_3$ [deg]")
    ax3.set_zlabel(unit)


def _inside(x: NDArray[np.float64], a: float, b: float) -> NDArray[np.bool_]:
    """x ∈ [a, b] on the circle (angles [rad], b − a ≤ 2π)."""
    return np.asarray(np.mod(x - a, 2 * np.pi) <= (b - a) + 1e-12)


def brute_force_ftw(
    lengths: Sequence[float],
    limits: Sequence[tuple[float, float]],
    h: float,
    step: float = 1e-3,
) -> tuple[float, NDArray[np.float64]]:
    """The planar 3R's FTW area on square pixels of edge h, by brute force.

    A check made without ftpin (docs/theory.md §7.1–§7.2 define the sets): θ1 is the direction
    of link 1, θ2, θ3 relative, every physical range the full circle. A pixel centre p is
    tolerant to joint k when it lies in the post-failure annulus of every lock angle of a scan
    of A_k at ``step`` (W_1(θ): |l2 − l3| ≤ |p − l1 e^{iθ}| ≤ l2 + l3; W_2(θ), W_3(θ): rings
    about joint 1 of radii ||c| − l3| … |c| + l3, c = l1 + l2 e^{iθ}, and |l1 − L| … l1 + L,
    L = |l2 + l3 e^{iθ}|). It is in W when, for some θ1 of a scan of A_1 at ``step``, the
    remaining 2R's inverse kinematics (either elbow) gives θ2 ∈ A_2 and θ3 ∈ A_3 (tested on
    the tolerant pixels only). A point whose valid θ1 lie between two scanned ones is
    missed: the FTW is a lower bound that grows towards the pixels' value as ``step`` shrinks.

    Args:
        lengths: l1, l2, l3 [m].
        limits: The artificial limits (a_k, b_k) of θ1, θ2, θ3 [rad].
        h: Pixel edge [m].
        step: Largest step of the angle scans [rad].

    Returns:
        (FTW area [m²], the FTW's pixel centres as an (N, 2) array [m]).
    """
    l1, l2, l3 = lengths
    (a2, b2), (a3, b3) = limits[1:]
    scan = [np.linspace(a, b, max(2, int(np.ceil((b - a) / step)) + 1)) for a, b in limits]
    n = int(np.ceil((l1 + l2 + l3) / h)) + 1
    c = (np.arange(-n, n) + 0.5) * h
    p = (c[:, None] + 1j * c[None, :]).reshape(-1)
    r = np.abs(p)
    tol = np.ones(p.size, dtype=bool)
    for th in scan[0]:  # joint 1 locked at th: the 2R's annulus about the elbow e^{i th}
        d = np.abs(p - l1 * np.exp(1j * th))
        tol &= (d >= abs(l2 - l3)) & (d <= l2 + l3)
    cc = np.abs(l1 + l2 * np.exp(1j * scan[1]))  # joint 2 locked: rings about joint 1
    LL = np.abs(l2 + l3 * np.exp(1j * scan[2]))  # joint 3 locked
    tol &= (r >= np.max(np.abs(cc - l3))) & (r <= np.min(cc + l3))
    tol &= (r >= np.max(np.abs(l1 - LL))) & (r <= l1 + np.min(LL))
    ftw = np.zeros(p.size, dtype=bool)
    rot = np.exp(-1j * scan[0])
    todo = np.flatnonzero(tol)
    for s in range(0, todo.size, 2000):
        q = p[todo[s : s + 2000]][:, None] * rot[None, :] - l1  # the 2R's target, link 1 at θ1
        cos3 = (np.abs(q) ** 2 - l2**2 - l3**2) / (2 * l2 * l3)
        ok = np.abs(cos3) <= 1
        for sign in (1.0, -1.0):
            t3 = sign * np.arccos(np.clip(cos3, -1, 1))
            t2 = np.angle(q) - np.arctan2(l3 * np.sin(t3), l2 + l3 * np.cos(t3))
            hit = ok & _inside(t2, a2, b2) & _inside(t3, a3, b3)
            ftw[todo[s : s + 2000]] |= hit.any(axis=1)
    return float(ftw.sum() * h * h), np.column_stack([p[ftw].real, p[ftw].imag])


def draw_ranking(
    ax: Axes,
    labels: Sequence[str],
    exact: Sequence[float],
    sampled: Sequence[float],
    bands: Sequence[float],
    title: str,
) -> None:
    """Bars of the exact FTW areas of ranked arms, with the sampled method's areas and their
    boundary bands as error bars, axes labelled with units.

    Args:
        ax: The axes to draw on.
        labels: One label per arm, in rank order.
        exact: Their FTW areas by the exact method [m²].
        sampled: Their FTW areas by the sampled method [m²].
        bands: The sampled method's boundary bands [m²].
        title: The axes' title.
    """
    ax.bar(labels, exact, color="tab:green", label="exact method")
    ax.errorbar(labels, sampled, yerr=bands, fmt="ko", capsize=4, label="sampled method ± its band")
    ax.set_xlabel("structure (joint order)")
    ax.set_ylabel("FTW area [m²]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
