"""The manipulability and acceleration ellipsoids drawn at the tool, before and after a failure.

* velocity: {J_v qd : |qd| <= 1} of the intact arm and of its working columns J_v[:, A]
  (docs/theory.md §2), translational rows of the spatial Jacobian or, on request, its
  rotational ones;
* acceleration: {J H^-1 tau : |tau| <= 1} of the intact arm and, after the failure,
  J_R (H_RR)^-1 restricted to the working joints A, R the joints that are not locked
  (docs/theory.md §3 and §8).

Each pair is drawn at one scale (the intact ellipsoid's largest semi-axis a fixed fraction of
the arm's size), translucent and without depth writes so that the arm inside and the "after"
ellipsoid inside the "before" one both stay visible.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["ELLIPSOID_SIZE", "EllipsoidPair", "acceleration_pair", "velocity_pair"]

FloatArray = NDArray[np.float64]

ELLIPSOID_SIZE = 0.16
"""Largest semi-axis of the intact ellipsoid as a fraction of the arm's size."""


@dataclass(frozen=True)
class EllipsoidPair:
    """The matrices M of the ellipsoids {M x : |x| <= 1} before and after a failure.

    Attributes:
        before: ``(3, n)`` of the intact arm.
        after: ``(3, k)`` after the failure.
        scale: Display length per unit [m per task unit], common to both.
    """

    before: FloatArray
    after: FloatArray
    scale: float


def _scale(M: FloatArray, size: float) -> float:
    smax = float(np.linalg.svd(M, compute_uv=False)[0]) if M.size else 0.0
    return size / smax if smax > 0 else 1.0


def velocity_pair(J: FloatArray, rows: slice, active: Sequence[int], size: float) -> EllipsoidPair:
    """Velocity ellipsoids of the rows ``rows`` of the spatial Jacobian ``J`` (6, n).

    Args:
        J: Spatial Jacobian at the tool.
        rows: ``slice(0, 3)`` (translational) or ``slice(3, 6)`` (rotational).
        active: Working joint columns.
        size: Largest semi-axis of the intact ellipsoid [m].
    """
    before = np.asarray(J[rows], dtype=float)
    return EllipsoidPair(before, before[:, list(active)], _scale(before, size))


def acceleration_pair(
    J: FloatArray,
    H: FloatArray,
    rows: slice,
    locked: Sequence[int],
    active: Sequence[int],
    size: float,
) -> EllipsoidPair:
    """Acceleration ellipsoids J H^-1 (intact) and J_R (H_RR)^-1 [:, A] (after).

    Args:
        J: Spatial Jacobian ``(6, n)``.
        H: Joint-space inertia ``(n, n)``.
        rows: As :func:`velocity_pair`.
        locked: Locked joint columns (taken out of the dynamics).
        active: Working joint columns.
        size: Largest semi-axis of the intact ellipsoid [m].
    """
    n = H.shape[0]
    before = np.linalg.solve(H, J.T).T[rows]  # J H^-1
    R = [i for i in range(n) if i not in set(locked)]
    act = [R.index(i) for i in active]
    HRR = H[np.ix_(R, R)]
    after = np.linalg.solve(HRR, J[:, R].T).T[rows][:, act]
    return EllipsoidPair(before, after, _scale(before, size))
