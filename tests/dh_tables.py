"""Helpers shared by the DH / synthesis / emission tests (imported explicitly).

The Pinocchio side is deliberately written here from Pinocchio's own API, independent of
ftpin's emitter and of ftpin.Arm: build the model from XML, check that the frame exists
(an unknown frame id would crash), then the LOCAL_WORLD_ALIGNED frame Jacobian.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pinocchio as pin

from ftpin.design import LineProjectionWarning, Synthesis, synthesize
from ftpin.dh import DHTable

__all__ = [
    "deg_diff",
    "dissertation_table",
    "kabsch",
    "pin_jacobian",
    "pin_model",
    "quiet_synthesis",
    "random_lines",
    "random_table",
]


def pin_model(xml: str) -> pin.Model:
    """Pinocchio model of a URDF string."""
    return pin.buildModelFromXML(xml)


def pin_jacobian(xml_or_model: str | pin.Model, q: np.ndarray, frame: str = "tool") -> np.ndarray:
    """(6, nv) LOCAL_WORLD_ALIGNED Jacobian of ``frame`` (rows vx vy vz wx wy wz)."""
    model = pin_model(xml_or_model) if isinstance(xml_or_model, str) else xml_or_model
    assert model.existFrame(frame), f"frame {frame!r} missing"
    data = model.createData()
    q = np.asarray(q, dtype=float)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    return pin.computeFrameJacobian(
        model, data, q, model.getFrameId(frame), pin.LOCAL_WORLD_ALIGNED
    )


def kabsch(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Rotation R minimising |R A - B| (A, B: 3 x k)."""
    U, _, Vt = np.linalg.svd(B @ A.T)
    D = np.diag([1.0, 1.0, np.linalg.det(U @ Vt)])
    return U @ D @ Vt


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def random_lines(
    rng: np.random.Generator, n: int, *, prismatic: float = 0.0, special: float = 0.5
) -> tuple[np.ndarray, str]:
    """A random 6 x n spatial Jacobian of joint lines (tool point at the origin).

    With probability ``special`` a joint's axis is parallel, perpendicular-intersecting,
    intersecting or perpendicular-skew to the previous one; with probability ``prismatic``
    it is prismatic.
    """
    J = np.zeros((6, n))
    types = ""
    z_prev = p_prev = None
    for i in range(n):
        z = _unit(rng.normal(size=3))
        p = rng.normal(size=3)
        if z_prev is not None and rng.random() < special:
            kind = rng.integers(4)
            if kind == 0:  # parallel (same or opposite direction), distinct line
                z = z_prev * (1 if rng.random() < 0.5 else -1)
                p = p_prev + _unit(np.cross(z_prev, rng.normal(size=3))) * rng.uniform(0.2, 1)
            elif kind == 1:  # intersecting and perpendicular
                z = _unit(np.cross(z_prev, rng.normal(size=3)))
                p = p_prev + rng.normal() * z_prev
            elif kind == 2:  # intersecting, oblique
                p = p_prev + rng.normal() * z_prev
            else:  # perpendicular, skew
                z = _unit(np.cross(z_prev, rng.normal(size=3)))
        if rng.random() < prismatic:
            J[:3, i] = z
            types += "P"
        else:
            J[:3, i] = np.cross(p, z)
            J[3:, i] = z
            types += "R"
        z_prev, p_prev = z, p
    return J, types


def random_table(
    rng: np.random.Generator,
    n: int,
    convention: str = "standard",
    prismatic: float = 0.3,
    transforms: bool = True,
) -> DHTable:
    """A random DH table (random R/P, offsets, masses none, random base and tool)."""
    types = "".join("P" if rng.random() < prismatic else "R" for _ in range(n))
    base = tool = None
    if transforms:
        base, tool = np.eye(4), np.eye(4)
        for T in (base, tool):
            Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            T[:3, :3] = Q * np.sign(np.linalg.det(Q))
            T[:3, 3] = rng.normal(size=3)
    alpha = rng.uniform(-math.pi, math.pi, n)
    alpha[rng.random(n) < 0.3] = rng.choice([0.0, math.pi / 2, -math.pi / 2, math.pi])
    a = rng.uniform(0, 1.5, n) * (rng.random(n) > 0.2)
    d = rng.uniform(-1, 1, n) * (rng.random(n) > 0.2)
    theta = rng.uniform(-math.pi, math.pi, n)
    offset = rng.uniform(-1, 1, n) * (rng.random(n) > 0.5)
    # nominal values within default limits: theta - offset in [-pi, pi] is wrapped anyway
    build = DHTable.standard if convention == "standard" else DHTable.modified
    return build(
        alpha=alpha, a=a, theta=theta, d=d, joint_types=types, offset=offset, base=base, tool=tool
    )


def dissertation_table(rows: list[list[float]], theta: list[float] | None = None) -> DHTable:
    """Standard DH table of the dissertation's rows [alpha_deg, a, theta_deg, d]."""
    T = np.array(rows, dtype=float)
    th = T[:, 2] if theta is None else np.array(theta, dtype=float)
    return DHTable.standard(alpha=T[:, 0], a=T[:, 1], theta=th, d=T[:, 3], degrees=True)


def quiet_synthesis(J: np.ndarray, **kw: object) -> Synthesis:
    """:func:`ftpin.design.synthesis.synthesize` with its LineProjectionWarning silenced (the
    dissertation's Jacobians are rounded to 4 decimals, so their columns are projected)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LineProjectionWarning)
        return synthesize(J, **kw)  # type: ignore[arg-type]


def deg_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| [deg] wrapped into [0, 180]."""
    return np.abs((np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0)
