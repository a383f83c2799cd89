"""The fault-tolerance measures a motion maximises, and their gradients in joint space.

docs/theory.md §10.3. Two measures of a configuration, each a worst case over the failure sets
S of f locked joints:

* ``"relative"``: the worst-case relative manipulability min_S rho_S (ftpin's index, §2),
  rho_S^2 = det(P_N[S, S]) with P_N = I - J^+ J;
* ``"sigma"``: the worst-case post-failure smallest singular value min_S sigma_min(J_{-S})
  (Groom, Maciejewski & Balakrishnan 1999; J_{-S} is J without the columns S; in the units of
  J, so it mixes [m] and [rad] on a spatial task).

Their gradients come from the kinematic Hessian, which for a serial chain follows from the
columns (v_i, w_i) of the world-aligned tool Jacobian alone: dJ_i/dq_k = (w_k x v_i, w_k x w_i)
for k <= i and (w_i x v_k, 0) for k > i (w = 0 for a prismatic joint). With D_k = dJ/dq_k:

* d(P_N) = -(J^+ D_k P_N + (J^+ D_k P_N)^T), J^+ = J^T (J J^T)^-1 from a Cholesky factor, and
  d rho_S = (rho_S / 2) tr(P_N[S, S]^-1 dP_N[S, S]) (for f = 1: d rho_i = dP_N[i, i] / (2 rho_i));
* d sigma_min = u^T D_k[:, A] v with u, v the singular vectors of sigma_min(J_A) (simple).

The minimum over the sets is not smooth where two sets tie, so the gradient returned is that of
the **smooth minimum** m_p = (sum_S m_S^-p)^(-1/p) with p = :data:`SMOOTH_POWER`:
C^-1/p min_S m_S <= m_p <= min_S m_S for C sets (0.95 min for the Panda's 7 single failures),
scale-free (m_p of c m_S is c m_p), and its gradient sum_S (m_p / m_S)^(p+1) grad m_S tends
to the gradient of the minimising set (a subgradient) where one set is clearly the worst.

Where the worst case is 0 (rho_S <= :data:`ftpin.indices.INTOLERANT_TOL`, or sigma_min <=
:data:`ftpin.indices.SINGULAR_RTOL` sigma_max, as in :mod:`ftpin.indices`) m_p and its gradient
are 0, yet the measure grows at once along some directions: it is not differentiable there,
but has one-sided slopes. For f = 1, rho_i = ||P_N e_i|| and P_N e_i = 0 give
rho_i(q + t d) = t ||B_i d|| + O(t^2), column k of B_i being P_N D_k^T J^+T e_i; a simple zero
sigma_min grows as t |u^T D(d) v|. The gradient returned there is c d, d a unit direction
whose smallest slope c = min_S ||B_S d|| over the sets at 0 is as large as a short search
finds (:func:`_ascent`): a one-sided ascent direction, the worst case growing as c t along
t d (and along -t d). For f >= 2 and ``"relative"`` (the square root
of a determinant with a zero eigenvalue needs the rotation of its eigenvectors too) the
gradient stays 0.

The planner and :class:`ftpin.pink.FaultToleranceTask` both use :func:`measure_gradient`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations

import numpy as np
from numpy.typing import NDArray

from ftpin.errors import FtpinError
from ftpin.indices import (
    INTOLERANT_TOL,
    SINGULAR_RTOL,
    failure_sets,
    min_singular_value,
    relative_manipulabilities,
)

__all__ = [
    "ASCENT_ROUNDS",
    "MEASURES",
    "SMOOTH_POWER",
    "Measure",
    "check_measure",
    "jacobian_derivatives",
    "measure_gradient",
    "measure_values",
]

FloatArray = NDArray[np.float64]
_Derivatives = tuple[FloatArray, FloatArray, dict[int, FloatArray]]
"""m_S (C,), their gradients (C, n), and the one-sided slopes B_S (r, n) of sets at 0."""

MEASURES: tuple[str, ...] = ("relative", "sigma")
"""The measures: worst-case relative manipulability, worst-case post-failure sigma_min."""

SMOOTH_POWER = 40.0
"""Exponent p of the smooth minimum whose gradient is followed."""


def check_measure(measure: object) -> str:
    """``measure`` if it is one of :data:`MEASURES`.

    Raises:
        FtpinError: Any other value (names the valid ones).
    """
    if measure not in MEASURES:
        raise FtpinError(f"unknown measure {measure!r}; use one of {', '.join(MEASURES)}")
    return str(measure)


def jacobian_derivatives(J6: FloatArray) -> FloatArray:
    """dJ/dq_k of a serial chain's world-aligned spatial tool Jacobian, from its columns.

    Args:
        J6: ``(6, n)``: rows vx vy vz wx wy wz, columns root to tip [m/rad | m/m; 1/rad].

    Returns:
        ``(n, 6, n)``: entry ``[k]`` is dJ6/dq_k (module docstring).
    """
    v, w = J6[:3].T, J6[3:].T  # (n, 3)
    n = J6.shape[1]
    wv = np.cross(w[:, None, :], v[None, :, :])  # [k, i] = w_k x v_i
    ww = np.cross(w[:, None, :], w[None, :, :])  # [k, i] = w_k x w_i
    before = np.tril(np.ones((n, n), dtype=bool)).T  # [k, i]: k <= i
    lin = np.where(before[:, :, None], wv, np.swapaxes(wv, 0, 1))  # k > i: w_i x v_k
    ang = np.where(before[:, :, None], ww, 0.0)
    D = np.empty((n, 6, n))
    D[:, :3, :] = np.swapaxes(lin, 1, 2)
    D[:, 3:, :] = np.swapaxes(ang, 1, 2)
    return D


def measure_values(J: FloatArray, measure: str, failures: int = 1) -> FloatArray:
    """m_S for every set S of ``failures`` joints (lexicographic), batched over leading axes.

    Args:
        J: Task Jacobians ``(..., m, n)``.
        measure: ``"relative"`` (rho_S, :func:`ftpin.indices.relative_manipulabilities`) or
            ``"sigma"`` (sigma_min of J without the columns S; 0 when fewer than m remain).

    Returns:
        ``(..., C(n, f))``; NaN where J is singular (``"relative"``).
    """
    check_measure(measure)
    if measure == "relative":
        return relative_manipulabilities(J, failures)
    n = J.shape[-1]
    cols = [[j for j in range(n) if j not in S] for S in combinations(range(n), failures)]
    return np.stack([min_singular_value(J[..., :, c]) for c in cols], axis=-1)


@dataclass(frozen=True)
class Measure:
    """A fault-tolerance measure at one configuration, with its gradient.

    Attributes:
        name: ``"relative"`` or ``"sigma"``.
        value: The worst case min_S m_S [1 | units of J].
        smooth: The smooth minimum m_p <= value (module docstring).
        gradient: d m_p / dq, shape ``(n,)`` [per rad | per m].
        values: m_S for every set, ``(C,)``.
        worst: The set attaining the worst case (joint indices).
    """

    name: str
    value: float
    smooth: float
    gradient: FloatArray
    values: FloatArray
    worst: tuple[int, ...]


def _intolerant(rho: FloatArray) -> FloatArray:
    """rho with the values at or below :data:`ftpin.indices.INTOLERANT_TOL` set to 0 (their
    round-off floor is sqrt(eps) ~ 1e-8: P_N[i, i] of an intolerant joint is ~ eps)."""
    return np.where(rho <= INTOLERANT_TOL, 0.0, rho)


def _relative(J: FloatArray, D: FloatArray, sets: NDArray[np.intp]) -> _Derivatives:
    """rho_S and d rho_S / dq (C, n) from the Cholesky factor of J J^T, all sets at once;
    the one-sided slopes of the sets at 0 for f = 1 (module docstring)."""
    n = J.shape[1]
    L = np.linalg.cholesky(J @ J.T)
    Y = np.linalg.solve(L, J)  # J^+ J = Y^T Y
    Jp = np.linalg.solve(L.T, Y).T  # J^+ = J^T L^-T L^-1 = Y^T L^-1, (n, m)
    P = np.eye(n) - Y.T @ Y
    if sets.shape[1] == 1:  # rho_i = sqrt(P_ii), d rho_i = -[J^+ D_k P_N]_ii / rho_i
        i = sets[:, 0]
        rho = _intolerant(np.sqrt(np.clip(P[i, i], 0.0, 1.0)))
        G = np.einsum("im,kmj,ji->ik", Jp[i], D, P[:, i])  # (C, n)
        with np.errstate(divide="ignore", invalid="ignore"):
            grads = np.where(rho[:, None] > 0.0, -G / rho[:, None], 0.0)
        # where rho_i = ||P_N e_i|| = 0: rho_i(q + t d) = t ||B_i d|| + O(t^2), column k of
        # B_i being P_N D_k^T J^+T e_i
        zero = np.flatnonzero(rho == 0.0).tolist()
        slopes = np.einsum("jl,kml,cm->cjk", P, D, Jp[i[zero]]) if zero else []
        return rho, grads, dict(zip(zero, slopes, strict=True))
    G = np.einsum("im,kmj,jl->kil", Jp, D, P)  # J^+ D_k P_N, (n, n, n)
    dP = -(G + np.swapaxes(G, 1, 2))
    PS = P[sets[:, :, None], sets[:, None, :]]  # (C, f, f)
    rho = _intolerant(np.sqrt(np.clip(np.linalg.det(PS), 0.0, 1.0)))
    dPS = dP[:, sets[:, :, None], sets[:, None, :]]  # (n, C, f, f)
    ok = rho > 0.0
    grads = np.zeros((len(sets), n))
    if np.any(ok):
        inv = np.linalg.inv(PS[ok])
        grads[ok] = 0.5 * rho[ok, None] * np.einsum("cij,kcji->ck", inv, dPS[:, ok])
    return rho, grads, {}


def _sigma(J: FloatArray, D: FloatArray, sets: NDArray[np.intp]) -> _Derivatives:
    """sigma_min(J_{-S}) and its gradient (C, n) from the singular vectors, all sets at once;
    at a simple sigma_min = 0 the slope |u^T D(d) v| of the same vectors."""
    m, n = J.shape
    keep = np.array([[j for j in range(n) if j not in S] for S in sets], dtype=np.intp)
    if keep.shape[1] < m:
        return np.zeros(len(sets)), np.zeros((len(sets), n)), {}
    U, s, Vt = np.linalg.svd(J[:, keep].transpose(1, 0, 2))  # (C, m, n - f)
    sig = np.where(s[:, m - 1] <= SINGULAR_RTOL * s[:, 0], 0.0, s[:, m - 1])
    u, v = U[:, :, m - 1], Vt[:, m - 1, :]  # (C, m), (C, n - f)
    DA = D[:, :, keep]  # (n, m, C, n - f)
    grads = np.einsum("ci,kicj,cj->ck", u, DA, v)
    simple = s[:, m - 2] > SINGULAR_RTOL * s[:, 0] if m > 1 else np.ones(len(sets), dtype=bool)
    slopes = {int(c): grads[c][None] for c in np.flatnonzero((sig == 0.0) & simple)}
    return sig, np.where(sig[:, None] > 0.0, grads, 0.0), slopes


ASCENT_ROUNDS = 16
"""Rounds of the multiplicative-weights search for the ascent direction at a zero worst case."""


def _ascent(B: list[FloatArray]) -> FloatArray:
    """c d for the sets at 0, whose values grow as t ||B_S d|| along t d (t >= 0): the unit
    direction d, of those met, whose smallest slope c = min_S ||B_S d|| is largest.

    max_d min_S d^T A_S d (A_S = B_S^T B_S) is a game between d and weights w on the sets:
    each round d is the top eigenvector of sum_S w_S A_S and the sets d serves well lose
    weight (w_S <- w_S exp(-2 d^T A_S d / max_S d^T A_S d)), for :data:`ASCENT_ROUNDS` rounds.
    The sign of d makes its largest entry positive."""
    A = np.array([b.T @ b for b in B])
    w = np.full(len(B), 1.0 / len(B))
    best, d_best = -1.0, np.zeros(A.shape[1])
    for _ in range(ASCENT_ROUNDS):
        d = np.linalg.eigh(np.tensordot(w, A, 1))[1][:, -1]
        v = np.einsum("i,sij,j->s", d, A, d)
        if v.min() > best:
            best, d_best = float(v.min()), d
        if not v.max() > 0.0:
            break
        w = w * np.exp(-2.0 * v / v.max())
        w /= w.sum()
    return np.sqrt(max(best, 0.0)) * d_best * np.sign(d_best[np.argmax(np.abs(d_best))])


def measure_gradient(
    J6: FloatArray, rows: Sequence[int] | NDArray[np.intp], measure: str, failures: int = 1
) -> Measure:
    """The measure and the gradient of its smooth minimum at one configuration.

    Args:
        J6: The world-aligned spatial tool Jacobian ``(6, n)`` of a serial chain.
        rows: The task rows (indices into vx vy vz wx wy wz).
        measure: ``"relative"`` or ``"sigma"``.
        failures: f, the size of the failure sets (1 <= f < n).

    Returns:
        The :class:`Measure`. Where the worst case is 0 its gradient is the one-sided ascent
        direction of the module docstring (0 where the task Jacobian is singular, or where a
        set of f >= 2 joints is at 0 for ``"relative"``).
    """
    check_measure(measure)
    rows = list(rows)
    J = J6[rows]
    D = jacobian_derivatives(J6)[:, rows, :]
    m, n = J.shape
    sets = failure_sets(n, failures)
    slopes: dict[int, FloatArray] = {}
    vals, grads = np.zeros(len(sets)), np.zeros((len(sets), n))
    if measure == "sigma" or failures <= n - m:  # else every rho_S is 0 (f > r)
        try:
            vals, grads, slopes = (_relative if measure == "relative" else _sigma)(J, D, sets)
        except np.linalg.LinAlgError:  # J J^T not positive definite: singular
            pass
    k = int(np.argmin(vals))
    low = float(vals[k])
    worst = tuple(int(j) for j in sets[k])
    if low == 0.0:
        zero = np.flatnonzero(vals == 0.0)
        ascent = np.zeros(n)
        if all(int(c) in slopes for c in zero):
            ascent = _ascent([slopes[int(c)] for c in zero])
        return Measure(measure, low, 0.0, ascent, vals, worst)
    r = low / vals
    smooth = low * float(np.sum(r**SMOOTH_POWER)) ** (-1.0 / SMOOTH_POWER)
    weights = (smooth / vals) ** (SMOOTH_POWER + 1.0)
    return Measure(measure, low, smooth, weights @ grads, vals, worst)
