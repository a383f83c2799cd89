"""Optimally fault-tolerant spherical wrists (dissertation ch. 7).

A 3 x 4 orientational Jacobian has unit columns (the joint axes, all through the wrist
centre). With r = 1 every rho_i = |n_i| of the unit null vector (7.1), so the best worst case
is rho_i = 1/2 for all i: after sign flips n = (1, 1, 1, 1)/2 and the four axes sum to zero
(7.5). With J1 = e_z (7.6) and J2 at the twist alpha (7.7), J3 and J4 are -J1 and -J2 turned
by beta about the bisector k = (0, -sin(alpha/2), cos(alpha/2)) (7.9)-(7.10), giving the
closed form (7.11)::

    J = [[0, 0,          sin(a/2) sin b,                 -sin(a/2) sin b               ],
         [0, -sin a,     sin a sin^2(b/2),                sin a cos^2(b/2)              ],
         [1, cos a,     -cos^2(b/2) - sin^2(b/2) cos a,  -sin^2(b/2) - cos^2(b/2) cos a]]

with the closed-form SVD J = U Sigma V^T (7.12): U = Rx(a/2) Rz(b/2) (7.13),
Sigma = diag(2 sin(a/2) sin(b/2), 2 sin(a/2) cos(b/2), 2 cos(a/2)) (7.14) and the Hadamard
V (7.15); w = 2 sin(a/2) sin a sin b. It is singular exactly when alpha or beta is a multiple
of 180 deg. The largest w of any 3 x 4 orientational Jacobian is 8 sqrt(3)/9 (||J||_F^2 = 4),
attained exactly at isotropy (alpha = 2 atan(sqrt 2) = 109.47 deg, beta = 90 deg), and every
isotropic one is optimally fault tolerant (dissertation sec. 7.4).

alpha = beta = 120 deg gives (7.16): singular values 3/2, 1, sqrt(3)/2, w = 3 sqrt(3)/4.
(7.19) is a 6-joint orientational Jacobian, isotropic and equally fault tolerant to two
failures: the six diagonals of the icosahedron.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from math import atan, cos, pi, radians, sin, sqrt
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.checks import float_array
from ftpin.design.design import Design, matrix_design
from ftpin.dh import DHTable
from ftpin.errors import DesignError
from ftpin.indices import singular_values
from ftpin.io.urdf.links import LinkTubes
from ftpin.tasks import Task

__all__ = [
    "SINGULAR_ANGLE_TOL",
    "WRIST_MAX_MANIPULABILITY",
    "WristSVD",
    "isotropic_wrist_angles",
    "six_joint_wrist",
    "spherical_dh",
    "wrist_design",
    "wrist_dh",
    "wrist_jacobian",
    "wrist_manipulability",
    "wrist_svd",
]

FloatArray = NDArray[np.float64]

WRIST_MAX_MANIPULABILITY: float = 8.0 * sqrt(3.0) / 9.0
"""Largest manipulability of a 3 x 4 orientational Jacobian, 8 sqrt(3)/9 = 1.5396 (the
dissertation, sec. 7.4)."""

SINGULAR_ANGLE_TOL: float = 1e-9
"""alpha or beta within this [rad] of a multiple of pi is refused as singular."""


def _number(value: object, what: str) -> float:
    """``value`` as a finite float."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise DesignError(f"{what} must be a number; got {value!r}") from None
    if not np.isfinite(x):
        raise DesignError(f"{what} must be finite; got {value!r}")
    return x


def _angles(alpha: float, beta: float, degrees: bool) -> tuple[float, float]:
    a, b = (_number(v, f"wrist {k}") for k, v in (("alpha", alpha), ("beta", beta)))
    a, b = (radians(a), radians(b)) if degrees else (a, b)
    unit = "deg" if degrees else "rad"
    for name, x, why in (
        ("alpha", a, {0: "J1 = J2 and J3 = J4 = -J1: rank 1", 1: "J1 = -J2 and J3 = -J4: rank 2"}),
        ("beta", b, {0: "J1 = -J3 and J2 = -J4: rank 2", 1: "J1 = -J4 and J2 = -J3: rank 2"}),
    ):
        k = round(x / pi)
        if abs(x - k * pi) <= SINGULAR_ANGLE_TOL:
            given = alpha if name == "alpha" else beta
            raise DesignError(
                f"wrist {name} = {given} {unit} is a singular choice ({why[k % 2]}); "
                f"{name} must not be a multiple of 180 deg (e.g. 120 deg)"
            )
    return a, b


def wrist_jacobian(alpha: float, beta: float, *, degrees: bool = False) -> FloatArray:
    """The optimally fault-tolerant 3 x 4 orientational wrist Jacobian (7.11).

    Args:
        alpha: Twist between axes 1 and 2 (and 3 and 4) [rad, deg with ``degrees``].
        beta: Rotation of the second pair about the bisector k (7.9) [rad or deg].
        degrees: Angles are in degrees.

    Returns:
        (3, 4), unit columns summing to zero; every rho_i = 1/2.

    Raises:
        DesignError: alpha or beta is a multiple of 180 deg (the Jacobian is singular).
    """
    return _jacobian(*_angles(alpha, beta, degrees))


def _jacobian(a: float, b: float) -> FloatArray:
    """(7.11) at checked angles [rad]."""
    sa, ca, s2, c2 = sin(a), cos(a), sin(b / 2) ** 2, cos(b / 2) ** 2
    return np.array(
        [
            [0.0, 0.0, sin(a / 2) * sin(b), -sin(a / 2) * sin(b)],
            [0.0, -sa, sa * s2, sa * c2],
            [1.0, ca, -c2 - s2 * ca, -s2 - c2 * ca],
        ]
    )


@dataclass(frozen=True)
class WristSVD:
    """Closed-form SVD (7.12)-(7.15) of the wrist Jacobian, J = U diag(sigma) V[:, :3]^T.

    Attributes:
        U: (3, 3) Rx(alpha/2) Rz(beta/2) (7.13).
        sigma: (3,) (7.14) in the dissertation's order and signs (may be unordered / negative).
        V: (4, 4) the orthogonal Hadamard matrix (7.15); its last column (1,1,1,1)/2 spans
            the null space.
        singular_values: (3,) ``|sigma|`` sorted descending (a regular SVD's values).
        manipulability: ``w = |2 sin(alpha/2) sin(alpha) sin(beta)|``.
    """

    U: FloatArray
    sigma: FloatArray
    V: FloatArray
    singular_values: FloatArray
    manipulability: float


def wrist_svd(alpha: float, beta: float, *, degrees: bool = False) -> WristSVD:
    """The closed-form SVD (7.12)-(7.15) of :func:`wrist_jacobian`.

    Raises:
        DesignError: alpha or beta singular (see :func:`wrist_jacobian`).
    """
    return _svd(*_angles(alpha, beta, degrees))


def _svd(a: float, b: float) -> WristSVD:
    """(7.12)-(7.15) at checked angles [rad]."""
    ha, hb = a / 2, b / 2
    U = np.array(
        [
            [cos(hb), -sin(hb), 0.0],
            [cos(ha) * sin(hb), cos(ha) * cos(hb), -sin(ha)],
            [sin(ha) * sin(hb), sin(ha) * cos(hb), cos(ha)],
        ]
    )
    sigma = np.array([2 * sin(ha) * sin(hb), 2 * sin(ha) * cos(hb), 2 * cos(ha)])
    V = 0.5 * np.array([[1, 1, 1, 1], [-1, -1, 1, 1], [1, -1, -1, 1], [-1, 1, -1, 1]], float)
    return WristSVD(
        U=U,
        sigma=sigma,
        V=V,
        singular_values=np.sort(np.abs(sigma))[::-1],
        manipulability=abs(2 * sin(ha) * sin(a) * sin(b)),
    )


def wrist_manipulability(alpha: float, beta: float, *, degrees: bool = False) -> float:
    """``w = |2 sin(alpha/2) sin(alpha) sin(beta)|`` of :func:`wrist_jacobian` (the dissertation,
    sec. 7.2)."""
    return wrist_svd(alpha, beta, degrees=degrees).manipulability


def isotropic_wrist_angles() -> tuple[float, float]:
    """(alpha, beta) [rad] of the isotropic wrist: 2 atan(sqrt 2) (= 109.47 deg) and 90 deg.

    There sigma = (2/sqrt 3, 2/sqrt 3, 2/sqrt 3) and w = 8 sqrt(3)/9, the maximum.
    """
    return 2.0 * atan(sqrt(2.0)), pi / 2


def six_joint_wrist(phase: float = 0.0) -> FloatArray:
    """A 6-joint orientational Jacobian like (7.19): isotropic, equally fault tolerant to two.

    Columns: e_z and (2/sqrt5 cos phi_k, 2/sqrt5 sin phi_k, -1/sqrt5), phi_k = phase - 144 deg k
    (k = 0..4): one direction of each of the six diagonals of an icosahedron, pairwise at
    ``|cos| = 1/sqrt 5``. J J^T = 2 I, every rho_i = 1/sqrt 2, every rho_ij = 1/sqrt 5.

    Args:
        phase: Azimuth of column 2 [rad]; the dissertation's (7.19) is phase = atan2(0.0788, -0.891)
            up to its 4-decimal rounding.

    Raises:
        DesignError: phase is not a finite number.
    """
    phase = _number(phase, "phase")
    cols = [np.array([0.0, 0.0, 1.0])]
    for k in range(5):
        phi = phase - 4.0 * pi * k / 5.0
        cols.append(np.array([2 / sqrt(5) * cos(phi), 2 / sqrt(5) * sin(phi), -1 / sqrt(5)]))
    return np.column_stack(cols)


def spherical_dh(axes: FloatArray, *, name: str = "ftpin_wrist") -> DHTable:
    """Standard DH table of a spherical wrist whose unit axes (3 x n) all meet at the origin.

    a = d = 0 throughout; frame 0 is the world (z_0 = first axis must be e_z, as (7.6));
    x_i = z_{i-1} x z_i / |z_{i-1} x z_i| (so every alpha_i in (0, 180) deg),
    theta_i = angle from x_{i-1} to x_i about z_{i-1}; the last row has alpha = 0, theta = 0
    (the tool frame's rotation about the last axis is free). The table's Jacobian at its
    nominal configuration is ``axes`` (in world axes, angular rows).

    Raises:
        DesignError: axes not unit, the first axis not e_z, or two consecutive axes parallel.
    """
    Z = float_array(axes, "wrist axes")
    if Z.ndim != 2 or Z.shape[0] != 3 or Z.shape[1] < 2:
        raise DesignError(f"wrist axes must have shape (3, n), n >= 2; got {Z.shape}")
    if not np.all(np.isfinite(Z)):
        raise DesignError("wrist axes have non-finite entries; they must be finite unit vectors")
    if np.max(np.abs(np.linalg.norm(Z, axis=0) - 1)) > 1e-9:
        raise DesignError("wrist axes must be unit vectors (the columns of an orientational J)")
    if np.linalg.norm(Z[:, 0] - [0, 0, 1]) > 1e-9:
        raise DesignError("the first wrist axis must be e_z = (0, 0, 1) (dissertation (7.6))")
    return _spherical_table(Z, name)


def _spherical_table(Z: FloatArray, name: str) -> DHTable:
    """:func:`spherical_dh` of checked unit axes, the first e_z."""
    n = Z.shape[1]
    alpha, theta = [], []
    x_prev = np.array([1.0, 0.0, 0.0])
    for i in range(1, n):
        c = np.cross(Z[:, i - 1], Z[:, i])
        s = float(np.linalg.norm(c))
        if s < 1e-9:
            raise DesignError(
                f"wrist axes {i} and {i + 1} are parallel; a spherical wrist needs "
                "consecutive axes at an angle"
            )
        x = c / s
        alpha.append(float(np.arctan2(s, Z[:, i - 1] @ Z[:, i])))
        theta.append(float(np.arctan2(np.cross(x_prev, x) @ Z[:, i - 1], x_prev @ x)))
        x_prev = x
    alpha.append(0.0)
    theta.append(0.0)
    return DHTable.standard(alpha=alpha, a=np.zeros(n), theta=theta, d=np.zeros(n), name=name)


def wrist_dh(alpha: float, beta: float, *, degrees: bool = False) -> DHTable:
    """Standard DH table (a = d = 0) of the 4-joint wrist (7.11), cf. dissertation Table 7.1.

    Its Jacobian at the nominal configuration is exactly (7.11) (angular rows; the linear
    rows are 0, every axis passes through the tool point). For alpha = beta = 120 deg,
    ``|alpha_i|`` = (120, 128.68, 120) deg as in Table 7.1.

    Raises:
        DesignError: alpha or beta singular.
    """
    return _spherical_table(wrist_jacobian(alpha, beta, degrees=degrees), "ftpin_wrist4")


def wrist_design(
    alpha: float = 120.0,
    beta: float = 120.0,
    *,
    degrees: bool = True,
    joints: int = 4,
    isotropic: bool = False,
    tubes: LinkTubes | None = None,
) -> tuple[Design, dict[str, Any]]:
    """The wrist as a :class:`ftpin.design.design.Design` plus its closed-form figures.

    Args:
        alpha, beta: Wrist angles (degrees by default) for ``joints=4``.
        degrees: Angles are in degrees.
        joints: 4 ((7.11)) or 6 ((7.19), :func:`six_joint_wrist`).
        isotropic: Use :func:`isotropic_wrist_angles` instead of alpha, beta.
        tubes: What the emitted links are made of (default
            :class:`~ftpin.io.urdf.links.LinkTubes`).

    Returns:
        (design, extra) with extra = singular values, manipulability, the maximum 8 sqrt(3)/9
        and the angles used [deg].

    Raises:
        DesignError: Singular angles or joints not 4 or 6.
    """
    if joints not in (4, 6):
        raise DesignError(f"a wrist has 4 or 6 joints here; got {joints}")
    if joints == 6:
        Z, f = six_joint_wrist(), 2
        extra: dict[str, Any] = {"wrist": "(7.19)"}
        reason = (
            "6-joint orientational Jacobian (7.19): the icosahedron's six diagonals, "
            "isotropic and equally fault tolerant to two failures"
        )
    else:
        a, b = isotropic_wrist_angles() if isotropic else _angles(alpha, beta, degrees)
        Z, svd, f = _jacobian(a, b), _svd(a, b), 1
        given = degrees and not isotropic  # the angles as given [deg]
        ad, bd = (float(alpha), float(beta)) if given else (np.degrees(a), np.degrees(b))
        extra = {
            "alpha_deg": float(ad),
            "beta_deg": float(bd),
            "closed_form_singular_values": svd.singular_values.tolist(),
            "closed_form_manipulability": svd.manipulability,
        }
        reason = (
            f"4-joint wrist (7.11), alpha = {float(ad):.4g} deg, beta = {float(bd):.4g} deg:"
            f" unit axes summing to zero, every rho_i = 1/2; w = {svd.manipulability:.6f} "
            f"(max 8 sqrt(3)/9 = {WRIST_MAX_MANIPULABILITY:.6f} at isotropy)"
        )
    extra |= {
        "singular_values": singular_values(Z).tolist(),
        "manipulability": float(np.prod(singular_values(Z))),
        "max_manipulability_3x4": WRIST_MAX_MANIPULABILITY,
    }
    table = _spherical_table(Z, f"ftpin_wrist{Z.shape[1]}")
    design = matrix_design("wrist", Task.parse("orientation"), Z, f, reason=reason, tubes=tubes)
    full = np.vstack([np.zeros_like(Z), Z])
    arm: dict[str, Any] = {"jacobian": full, "table": table, "q_nominal": table.q_nominal}
    return dataclasses.replace(design, **arm, realized=True), extra
