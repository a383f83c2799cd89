"""Batched linear algebra for the fault-tolerance indices, vectorised over configurations.

Most routines take the batch axis last (``..._bl``: ``(m, m, N)``), so that every step is a
contiguous row operation over the N configurations: forward substitution, Householder
tridiagonalisation, Laguerre's iteration for the extreme eigenvalues of a symmetric positive
semi-definite matrix, Cholesky factorisation; plus the wedge w(M) = sqrt(det(M M^T)) (4.1)
from a QR factorisation. Their precision is stated in :mod:`ftpin.analysis.batch_indices`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "cholesky_bl",
    "det_small",
    "extreme_eigenvalues_bl",
    "forward_solve",
    "forward_solve_bl",
    "laguerre_step",
    "tridiagonal_bl",
    "wedge",
]

FloatArray = NDArray[np.float64]


def forward_solve_bl(Lt: NDArray[Any], Bt: NDArray[Any]) -> FloatArray:
    """L^-1 B by forward substitution, batch axis last: L ``(m, m, N)``, B ``(m, k, N)``."""
    m = Lt.shape[0]
    X = np.empty(np.broadcast_shapes(Bt.shape, (m, 1, Lt.shape[-1])))
    tmp = np.empty(X.shape[1:])
    for i in range(m):
        acc = X[i]  # row i is built in place: no temporaries
        acc[...] = Bt[i]
        for k in range(i):
            acc -= np.multiply(Lt[i, k], X[k], out=tmp)
        acc /= Lt[i, i]
    return X


def tridiagonal_bl(At: NDArray[Any]) -> tuple[FloatArray, FloatArray]:
    """Householder tridiagonalisation of symmetric matrices, batch axis last.

    Args:
        At: ``(m, m, N)`` symmetric.

    Returns:
        The diagonal ``(m, N)`` and the off-diagonal ``(m - 1, N)`` of T = Q^T A Q (Q
        orthogonal; backward stable, as LAPACK's sytrd).
    """
    A = np.array(At, dtype=float)
    m, N = A.shape[0], A.shape[-1]
    off = np.empty((max(m - 1, 0), N))
    work = np.empty((2, max(m - 1, 0), max(m - 1, 0), N))  # no page faults per step
    for k in range(m - 2):
        x = A[k + 1 :, k]
        alpha = -np.copysign(np.sqrt(np.einsum("in,in->n", x, x)), x[0])
        v = x.copy()
        v[0] -= alpha  # v = x - alpha e_1, no cancellation; reflector I - 2 v v^T / |v|^2
        v2 = np.einsum("in,in->n", v, v)
        two = np.divide(2.0, v2, out=np.zeros_like(v2), where=v2 > 0)  # x = 0: identity
        off[k] = alpha
        B = A[k + 1 :, k + 1 :]
        y = np.einsum("ijn,jn->in", B, v)
        w = (y - (0.5 * two * np.einsum("in,in->n", v, y)) * v) * two
        p = m - k - 1
        vw = np.multiply(v[:, None], w[None, :], out=work[0, :p, :p])
        B -= np.add(vw, np.swapaxes(vw, 0, 1), out=work[1, :p, :p])  # stays symmetric
    if m >= 2:
        off[m - 2] = A[m - 1, m - 2]
    return np.einsum("iin->in", A).copy(), off


def laguerre_step(a: FloatArray, e2: FloatArray, x: FloatArray) -> FloatArray:
    """One step of Laguerre's method for det(T - x I) of tridiagonal T (diagonal ``a``,
    squared off-diagonal ``e2``), from the pivots d_i of T - x I = L D L^T and their first
    two derivatives in x (log-derivatives g = p'/p, h = (p'/p)'); returns the step to
    subtract from x."""
    m = a.shape[0]
    ax = a - x  # diagonal of T - x I, (m, N)
    d = ax[0]
    q = -1.0 / d  # d_i' / d_i
    qq = q * q
    c: FloatArray | float = 0.0  # d_i'' / d_i
    g = q.copy()
    h = -qq
    for i in range(1, m):
        r = e2[i - 1] / d
        d = ax[i] - r
        qn = (r * q - 1.0) / d
        c = r * (c - 2.0 * qq) / d
        q = qn
        qq = q * q
        g += q
        h += c - qq
    s = np.sqrt(np.maximum((m - 1) * (-m * h - g * g), 0.0))
    return m / (g + np.copysign(s, g))


def extreme_eigenvalues_bl(
    Gt: NDArray[Any], max_iter: int = 20
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Smallest and largest eigenvalue of symmetric positive semi-definite matrices, batch
    axis last ``(m, m, N)``, without a full eigenvalue decomposition.

    Householder tridiagonalisation, then Laguerre's method on the characteristic polynomial
    of T: started below the smallest (at -1e-10 x the Gershgorin bound) and above the largest
    eigenvalue (the Gershgorin bound of T), it converges monotonically to that eigenvalue,
    as all roots are real, cubically near a simple root. Stopped when the step is at most
    8 eps x the Gershgorin bound: an absolute error of the order of eps lambda_max, as
    ``eigvalsh``.

    A zero pivot means det(T - x I) = 0 or a leading minor of it is 0; either puts an
    eigenvalue of T (or, interlacing, of a leading block) at x, which the monotone iteration
    only reaches at the end of the spectrum it comes from: x is the result.

    Returns:
        ``(lmin, lmax, done)``, each ``(N,)``; ``done`` is False where the iteration did not
        settle within ``max_iter`` steps or the input is not finite (use ``eigvalsh`` there).
    """
    m, N = Gt.shape[0], Gt.shape[-1]
    a, e = tridiagonal_bl(Gt)
    radius = np.zeros((m, N))
    radius[:-1] += np.abs(e)
    radius[1:] += np.abs(e)
    upper = np.max(a + radius, axis=0)  # >= lambda_max (Gershgorin)
    scale = np.maximum(upper, 0.0)
    # both ends in one pass: diagonal and squared off-diagonal stacked, (2m - 1, 2N)
    AE = np.concatenate([np.concatenate([a, a], axis=1), np.concatenate([e * e, e * e], axis=1)])
    x = np.concatenate([-1e-10 * scale, upper + 1e-10 * scale])
    tol = 8.0 * np.finfo(float).eps * np.concatenate([scale, scale])
    done = np.zeros(2 * N, dtype=bool)
    # Working set: entries idx of x with their iterate xi, AE and tol there; ``active`` marks
    # the ones not settled yet. Settled entries are dropped only once they are at least half
    # of the working set (a settled entry iterated on is ignored), so the gathers are few.
    idx = np.arange(2 * N)
    xi, AEi, ti = x, AE, tol
    active = np.ones(2 * N, dtype=bool)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for _ in range(max_iter):
            step = laguerre_step(AEi[:m], AEi[m:], xi)
            finite = np.isfinite(step)  # not finite: a zero pivot, x is an eigenvalue
            xi = xi - np.where(finite, step, 0.0)
            settled = active & (~finite | (np.abs(step) <= ti))
            if not np.any(settled):
                continue
            x[idx[settled]] = xi[settled]
            done[idx[settled]] = True
            active &= ~settled
            left = int(np.count_nonzero(active))
            if left == 0:
                break
            if 2 * left <= active.size:
                keep = np.flatnonzero(active)
                idx, xi, AEi, ti = idx[keep], xi[keep], AEi[:, keep], ti[keep]
                active = np.ones(left, dtype=bool)
    done &= np.isfinite(x)
    return x[:N], x[N:], done[:N] & done[N:]


def cholesky_bl(At: NDArray[Any]) -> FloatArray:
    """Cholesky factor (lower) of SPD matrices, batch axis last: ``(m, m, N)``.

    Column by column (Cholesky-Banachiewicz, numerically the same as LAPACK's potrf up to
    the order of the sums); a non-positive pivot gives ``nan`` in that row's factor.
    """
    m = At.shape[0]
    L = np.zeros(At.shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        for j in range(m):
            d2 = At[j, j] - np.einsum("kn,kn->n", L[j, :j], L[j, :j]) if j else At[j, j]
            d = np.sqrt(np.where(d2 > 0, d2, np.nan))
            L[j, j] = d
            if j + 1 < m:
                below = At[j + 1 :, j]
                if j:
                    below = below - np.einsum("ikn,kn->in", L[j + 1 :, :j], L[j, :j])
                L[j + 1 :, j] = below / d
    return L


def forward_solve(L: NDArray[Any], B: NDArray[Any], batch_last: bool = False) -> FloatArray:
    """L^-1 B for lower-triangular L ``(N, m, m)`` and B ``(N, m, k)`` (forward substitution,
    vectorised over the batch with the batch axis last for contiguous row operations).

    Returns ``(N, m, k)``, or ``(m, k, N)`` with ``batch_last``.
    """
    N = L.shape[0]
    Lt = np.ascontiguousarray(np.moveaxis(L, 0, -1))  # (m, m, N)
    Bt = np.ascontiguousarray(np.moveaxis(np.broadcast_to(B, (N, *B.shape[-2:])), 0, -1))
    X = forward_solve_bl(Lt, Bt)
    return X if batch_last else np.moveaxis(X, -1, 0)


def wedge(M: FloatArray, rtol: float) -> FloatArray:
    """w(M) = sqrt(det(M M^T)) (4.1), ``(N, m, k)`` -> ``(N,)``, as prod |diag R| of the QR
    factorisation M^T = Q R.

    |R_ii| are the Cholesky pivots of M M^T without forming it: the relative error is about
    eps cond(M), not eps cond(M)^2 (J_A (H_AA)^-1 can have cond(M) ~ cond(J) cond(H)).
    0 where k < m or where the ratio of the smallest to the largest pivot is at most ``rtol``
    (numerically rank deficient).
    """
    N, m, k = M.shape
    if k < m or N == 0:
        return np.zeros(N)
    R = np.linalg.qr(np.swapaxes(M, 1, 2), mode="r")  # (N, m, m)
    diag = np.abs(np.diagonal(R, axis1=1, axis2=2))
    with np.errstate(invalid="ignore"):
        good = diag.min(axis=1) > rtol * diag.max(axis=1)
    return np.where(good, np.prod(diag, axis=1), 0.0)


def det_small(A: FloatArray) -> FloatArray:
    """det of a stack ``(N, k, k)`` of small matrices, in closed form for k <= 2."""
    k = A.shape[-1]
    if k == 1:
        return A[:, 0, 0]
    if k == 2:
        return A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] * A[:, 1, 0]
    return np.linalg.det(A)
