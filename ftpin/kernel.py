"""The index kernel: every fault-tolerance index of a stack of Jacobians and inertias, compiled.

One routine answers one configuration and a million (docs/theory.md §2, §3): for each J
(m x n) and H (n x n) of a stack it computes, in one pass compiled by numba,

* a Householder QR of Jᵀ with column pivoting, Jᵀ P = Q R: w = prod |R_ii| (4.1), the
  orthonormal null-space basis N = the last r = n - m columns of Q, and the singular values of
  R by one-sided Jacobi rotations (relative accuracy; sixteen configurations rotate side by
  side, each exactly as alone);
* the singularity decision sigma_min <= rtol sigma_max (the one rank decision);
* with H: its Cholesky factor, d = w(J) w(Nᵀ H) / det H (4.9) from a QR of H N, whose Q
  spans null(J H⁻¹) (4.19);
* for every failure (L locked, F free, A the joints that work, R = A u F) the unit-free
  relative index rho = rho_L rho^u_F from orthonormal bases only: rho_L = w(N[L, :]) (4.33)
  from a QR of N[L, :]ᵀ, whose complement C spans null(N[L, :]), so that N_R = N[R, :] C is an
  orthonormal basis of null(J_R); rho^u_F = w(Ñ[F, :]) with Ñ an orthonormal basis of
  H_RR N_R = null(J_R H_RR⁻¹). The failure is fault-intolerant when rho <= tol (the one
  tolerance decision): then every index of it is exactly 0. Otherwise w_L = rho_L w (4.4),
  d^l = w_L w(N_Rᵀ H_RR) / det H_RR with det H_RR = det H det((H⁻¹)_LL), the free-swinging
  and mixed index d^l rho^u_F, and the dissertation's forms with the Schur complement
  H_RR - H_RL H_LL⁻¹ H_LR (det = det H / det H_LL) in place of H_RR (docs/theory.md §3).

H is scaled by a power of two (exact) and determinants are kept as mantissa and exponent, so
no index over- or underflows in between. numba is imported, and the kernel compiled (or
loaded from numba's cache), on first use.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.errors import ConfigurationError, DynamicsUnavailableError, MatrixError

__all__ = ["BLOCK", "KernelResult", "evaluate"]

FloatArray = NDArray[np.float64]

BLOCK: int = 16
"""Configurations whose Jacobi rotations run side by side (their results do not depend on it)."""

_SWEEPS = 60  # Jacobi sweeps at most (5 to 8 are needed; a sweep without a rotation ends it)
_ORTH = 1e-15  # rows p, q count as orthogonal when |x_p . x_q| <= _ORTH |x_p| |x_q|
_POW2 = np.ldexp(1.0, np.arange(-1000, 1001))  # 2^e for |e| <= 1000, exact


# --------------------------------------------------------------------------- compiled parts
# Plain Python here; :func:`_compiled` jit-compiles them (numba, nopython) on first use.
def _house(A: Any, p: int, q: int, tau: Any, pivot: bool) -> None:
    """In-place Householder QR of A[:p, :q] (p >= q), reflectors below the diagonal (LAPACK's
    dgeqrf layout, v_0 = 1); with ``pivot`` the largest remaining column is taken first."""
    for k in range(q):
        if pivot:
            best, big = k, -1.0
            for j in range(k, q):
                s = 0.0
                for i in range(k, p):
                    s += A[i, j] * A[i, j]
                if s > big:
                    best, big = j, s
            for i in range(p):
                A[i, k], A[i, best] = A[i, best], A[i, k]
        alpha = A[k, k]
        xn = 0.0
        for i in range(k + 1, p):
            xn += A[i, k] * A[i, k]
        if xn == 0.0:
            tau[k] = 0.0
            continue
        beta = -math.copysign(math.sqrt(alpha * alpha + xn), alpha)
        t = (beta - alpha) / beta
        tau[k] = t
        sc = 1.0 / (alpha - beta)
        for i in range(k + 1, p):
            A[i, k] *= sc
        A[k, k] = beta
        for j in range(k + 1, q):
            _reflect(A, k, p, t, A, j)


def _reflect(A: Any, k: int, p: int, t: float, B: Any, j: int) -> None:
    """Column j of B (rows k..p-1) times the reflector I - t v vᵀ, v = (1, A[k+1:p, k])."""
    s = B[k, j]
    for i in range(k + 1, p):
        s += A[i, k] * B[i, j]
    s *= t
    B[k, j] -= s
    for i in range(k + 1, p):
        B[i, j] -= s * A[i, k]


def _q_columns(A: Any, p: int, q: int, tau: Any, c0: int, c1: int, out: Any) -> None:
    """out[:p, :c1 - c0] = columns c0..c1-1 of Q = H_0 ... H_{q-1} (the reflectors of _house)."""
    for c in range(c1 - c0):
        for i in range(p):
            out[i, c] = 0.0
        out[c0 + c, c] = 1.0
        for k in range(q - 1, -1, -1):
            if tau[k] != 0.0:
                _reflect(A, k, p, tau[k], out, c)


def _mul(mant: float, expo: int, x: float) -> tuple[float, int]:
    """(mant 2^expo) x, renormalised by a power of two when it leaves [1e-100, 1e100]: the
    rounding of a plain product, without its overflow or underflow."""
    v = mant * x
    if 1e-100 < abs(v) < 1e100 or v == 0.0:
        return v, expo
    f, e = math.frexp(v)
    return f, expo + int(e)


def _ldexp(v: float, e: int) -> float:
    """v 2^e, as math.ldexp (one rounding, where the result is subnormal), by a table."""
    if e == 0:
        return v
    if -1000 <= e <= 1000:
        return v * _POW2[e + 1000]
    return math.ldexp(v, e)


def _wedge(A: Any, p: int, q: int, tau: Any) -> tuple[float, int]:
    """w(A[:p, :q]ᵀ) = prod |R_ii| of a QR of A (p >= q), (mantissa, exponent); A overwritten."""
    _house(A, p, q, tau, False)
    mant, expo = 1.0, 0
    for i in range(q):
        mant, expo = _mul(mant, expo, abs(A[i, i]))
    return mant, expo


def _rows_wedge(Q: Any, rows: Any, nr: int, cols: int, W: Any, tau: Any) -> float:
    """min(1, w(Q[rows[:nr], :cols])), nr <= cols: a row norm, or a QR of the rows' transpose."""
    if nr == 1:
        s = 0.0
        for j in range(cols):
            s += Q[rows[0], j] * Q[rows[0], j]
        return min(math.sqrt(s), 1.0)
    for j in range(cols):
        for i in range(nr):
            W[j, i] = Q[rows[i], j]
    mant, expo = _wedge(W, cols, nr, tau)
    return min(_ldexp(mant, expo), 1.0)


def _hwedge(
    M: Any, rows: Any, nr: int, B: Any, cols: int, out: Any, e: Any, erows: Any, tau: Any
) -> tuple[float, int]:
    """w(outᵀ) (mantissa, exponent) of out[:nr, :cols] = M[rows, rows] @ B[:nr, :cols], row i
    divided by e[erows[i]]: the torque scales E⁻¹ applied to a product H X (none when ``e``
    has length 0); out is overwritten by the QR (:func:`_wedge`)."""
    scaled = e.shape[0] > 0
    for i in range(nr):
        for j in range(cols):
            t = 0.0
            for q in range(nr):
                t += M[rows[i], rows[q]] * B[q, j]
            out[i, j] = t / e[erows[i]] if scaled else t
    return _wedge(out, nr, cols, tau)


def _factor(Jk: Any, m: int, n: int, A: Any, tau: Any, X: Any, nrm: Any, b: int, Nk: Any) -> float:
    """QR of Jᵀ with pivoting (of J if n < m): R into lane b of X (its squared row norms into
    nrm), the null-space basis into Nk; returns w = prod |R_ii|, or -1 if J is not finite."""
    tall = n >= m
    p, k = (n, m) if tall else (m, n)
    finite = True
    for i in range(p):
        for j in range(k):
            v = Jk[j, i] if tall else Jk[i, j]
            finite = finite and math.isfinite(v)
            A[i, j] = v
    if not finite:
        for i in range(k):
            nrm[i, b] = 0.0
            for j in range(k):
                X[i, j, b] = 0.0
        return -1.0
    _house(A, p, k, tau, True)
    mant, expo = 1.0, 0
    for i in range(k):
        mant, expo = _mul(mant, expo, abs(A[i, i]))
        s = 0.0
        for j in range(k):
            v = A[i, j] if j >= i else 0.0
            X[i, j, b] = v
            s += v * v
        nrm[i, b] = s
    if tall and n > m:
        _q_columns(A, p, k, tau, k, p, Nk)
    return _ldexp(mant, expo)


def _jacobi(X: Any, nrm: Any, k: int, lanes: int, cs: Any, sn: Any, c: Any) -> None:
    """One-sided Jacobi: rotate the rows X[:, :, b] of each lane b < lanes until they are
    orthogonal; their norms are then the singular values. A lane rotates exactly as it would
    alone (a skipped pair is the identity), so the lanes change no result; written without
    branches so that the lanes run in SIMD registers."""
    for _ in range(_SWEEPS):
        turned = 0
        for p in range(k - 1):
            for q in range(p + 1, k):
                for b in range(lanes):
                    c[b] = 0.0
                for j in range(k):
                    for b in range(lanes):
                        c[b] += X[p, j, b] * X[q, j, b]
                rotations = 0
                for b in range(lanes):
                    a = nrm[p, b]
                    bb = nrm[q, b]
                    cc = c[b]
                    keep = abs(cc) > _ORTH * math.sqrt(a * bb)
                    zeta = (bb - a) / (2.0 * (cc if keep else 1.0))
                    t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                    t = t if keep else 0.0
                    rotations += 1 if keep else 0
                    co = 1.0 / math.sqrt(1.0 + t * t)
                    cs[b] = co
                    sn[b] = co * t
                    nrm[p, b] = a - t * cc
                    nrm[q, b] = bb + t * cc
                if rotations == 0:
                    continue
                turned += rotations
                for j in range(k):
                    for b in range(lanes):
                        x = X[p, j, b]
                        y = X[q, j, b]
                        X[p, j, b] = cs[b] * x - sn[b] * y
                        X[q, j, b] = sn[b] * x + cs[b] * y
        if turned == 0:
            return


def _cholesky(M: Any, idx: Any, k: int, L: Any) -> tuple[bool, float, int]:
    """L = the Cholesky factor of M[idx[:k], idx[:k]] (lower); returns (positive definite,
    its determinant as mantissa and exponent)."""
    dm, de = 1.0, 0
    for j in range(k):
        d = M[idx[j], idx[j]]
        for q in range(j):
            d -= L[j, q] * L[j, q]
        if not d > 0.0:
            return False, 1.0, 0
        d = math.sqrt(d)
        L[j, j] = d
        dm, de = _mul(dm, de, d)
        dm, de = _mul(dm, de, d)
        for i in range(j + 1, k):
            t = M[idx[i], idx[j]]
            for q in range(j):
                t -= L[i, q] * L[j, q]
            L[i, j] = t / d
    return True, dm, de


def _inertia(Hk: Any, n: int, Hs: Any, L: Any, Li: Any, every: Any) -> tuple[int, int, float, int]:
    """H scaled by 2^-he (max diagonal in [0.5, 1)) into Hs, its Cholesky factor L and L^-1;
    returns (status, he, det Hs as mantissa and exponent), status 2 not finite, 3 not PD."""
    hmax = 0.0
    for i in range(n):
        for j in range(n):
            if not math.isfinite(Hk[i, j]):
                return 2, 0, 1.0, 0
        hmax = max(hmax, abs(Hk[i, i]))
    he = int(math.frexp(hmax)[1]) if hmax > 0.0 else 0
    two = math.ldexp(1.0, -he)  # a power of two: the products are exact
    for i in range(n):
        for j in range(n):
            Hs[i, j] = Hk[i, j] * two
    ok, dm, de = _cholesky(Hs, every, n, L)
    if not ok:
        return 3, 0, 1.0, 0
    for j in range(n):
        for i in range(j):
            Li[i, j] = 0.0
        Li[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, n):
            t = 0.0
            for q in range(j, i):
                t -= L[i, q] * Li[q, j]
            Li[i, j] = t / L[i, i]
    return 0, he, dm, de


def _locked_basis(
    Nk: Any, r: int, lock: Any, fl: int, rest: Any, nr: int, W: Any, T: Any, tau: Any, NR: Any
) -> float:
    """rho_L = w(N[L, :]) (4.33) from a QR of N[L, :]ᵀ, and NR = N[R, :] C, C the rest of its Q
    (an orthonormal basis of null(J_R), r - fl columns)."""
    for j in range(r):
        for i in range(fl):
            W[j, i] = Nk[lock[i], j]
    _house(W, r, fl, tau, False)
    rho = 1.0
    for i in range(fl):
        rho *= abs(W[i, i])
    rr = r - fl
    if rr > 0 and rho > 0.0:
        _q_columns(W, r, fl, tau, fl, r, T)
        for i in range(nr):
            for j in range(rr):
                t = 0.0
                for q in range(r):
                    t += Nk[rest[i], q] * T[q, j]
                NR[i, j] = t
    return min(rho, 1.0)


def _schur(
    Hs: Any, lock: Any, fl: int, rest: Any, nr: int, W: Any, V: Any, S: Any, full: bool
) -> tuple[float, int]:
    """det H_LL (mantissa, exponent) from its Cholesky factor; with ``full`` also the Schur
    complement S = H_RR - H_RL H_LL^-1 H_LR = ((H⁻¹)_RR)⁻¹."""
    _, lm, lx = _cholesky(Hs, lock, fl, W)  # a principal block of H: positive definite
    if full:
        for c in range(nr):
            for i in range(fl):
                t = Hs[lock[i], rest[c]]
                for q in range(i):
                    t -= W[i, q] * V[q, c]
                V[i, c] = t / W[i, i]
        for i in range(nr):
            for j in range(i + 1):
                t = Hs[rest[i], rest[j]]
                for q in range(fl):
                    t -= V[q, i] * V[q, j]
                S[i, j] = t
                S[j, i] = t
    return lm, lx


def _evaluate(
    J: Any,
    H: Any,
    table: Any,
    rtol: float,
    tol: float,
    summary: Any,
    fail: Any,
    sv: Any,
    null: Any,
    status: Any,
    escale: Any,
    edet: Any,
    eexp: Any,
) -> None:
    """Every index of every configuration (formulas: the module docstring). One function on
    purpose: a call with the many work arrays per failure costs more than its arithmetic.

    Args:
        J: (N, m, n). H: (N, n, n), or (0, n, n) without dynamics.
        table: per failure, the numbers of its locked joints, free joints and joints R that
            are not locked, then its locked columns, the positions of its free joints in R
            and R itself (ascending), each padded with -1 (:func:`_failure_table`).
        summary: out (N, 5): w, sigma_min, cond, singular (0/1), d.
        fail: out (N, K, 4): rho, w_L, dynamic index, the dissertation's form of it.
        sv: out (N, min(m, n)) singular values, descending, or (0, k) for none.
        null: out (N, n, r) null-space basis, or (0, n, r) for none.
        status: out (N,): 0, or 1 J not finite, 2 H not finite, 3 H not positive definite,
            4 an index overflows float64, 5 J too large for float64.
        escale: (n,) torque scales e (every dynamic index is then w(J_R H_RR⁻¹ E_R)...,
            docs/theory.md §3 *Limit-weighted indices*), or (0,) for none.
        edet, eexp: (K + 1,) det E_R of each failure as mantissa and exponent, the last
            det E (ignored without scales).
    """
    N, m, n = J.shape
    K = table.shape[0]
    width = (table.shape[1] - 3 - n) // 2
    dyn = H.shape[0] > 0
    k = min(m, n)
    r = max(n - m, 0)
    r1 = max(r, 1)
    big = max(n, m) + 1
    A, W, T, S = (
        np.empty((big, big)),
        np.empty((big, big)),
        np.empty((big, big)),
        np.empty((big, big)),
    )
    tau = np.empty(big)
    sing = np.empty(k)
    Nb = np.empty((BLOCK, n, r1))
    wR = np.empty(BLOCK)
    X = np.zeros((k, k, BLOCK))
    nrm = np.zeros((k, BLOCK))
    cs, sn, cc = np.empty(BLOCK), np.empty(BLOCK), np.empty(BLOCK)
    Hs, L, Li = np.empty((n, n)), np.empty((n, n)), np.empty((n, n))
    Nt, NR, KR, QR = np.empty((n, r1)), np.empty((n, r1)), np.empty((n, r1)), np.empty((n, r1))
    rows, lk, rs = np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n, np.int64)
    every = np.arange(n)
    for k0 in range(0, N, BLOCK):
        lanes = min(BLOCK, N - k0)
        for b in range(lanes):
            wR[b] = _factor(J[k0 + b], m, n, A, tau, X, nrm, b, Nb[b])
        _jacobi(X, nrm, k, lanes, cs, sn, cc)
        for b in range(lanes):
            g = k0 + b
            if wR[b] < 0.0:
                status[g] = 1
                continue
            smax, smin = 0.0, math.inf
            for i in range(k):
                s = 0.0
                for j in range(k):
                    s += X[i, j, b] * X[i, j, b]
                s = math.sqrt(s)
                sing[i] = s
                smax, smin = max(smax, s), min(smin, s)
            if not (math.isfinite(smax) and math.isfinite(wR[b])):
                status[g] = 5  # J too large for float64 (its Gram entries overflow)
                continue
            singular = n < m or smax == 0.0 or smin <= rtol * smax
            if sv.shape[0] > 0:  # descending, by insertion (k is small)
                for i in range(k):
                    v, j = sing[i], i - 1
                    while j >= 0 and sv[g, j] < v:
                        sv[g, j + 1] = sv[g, j]
                        j -= 1
                    sv[g, j + 1] = v
            if null.shape[0] > 0:
                for i in range(n):
                    for j in range(r):
                        null[g, i, j] = math.nan if singular else Nb[b, i, j]
            w = 0.0 if singular else wR[b]
            summary[g, 0] = w
            summary[g, 1] = 0.0 if singular else smin
            summary[g, 2] = math.inf if singular else smax / smin
            summary[g, 3] = 1.0 if singular else 0.0
            summary[g, 4] = 0.0
            for f in range(K):
                fail[g, f, 0] = math.nan if singular else 0.0
                fail[g, f, 1] = fail[g, f, 2] = fail[g, f, 3] = 0.0
            he, dm, de, km, ke = 0, 1.0, 0, 1.0, 0
            if dyn:
                st, he, dm, de = _inertia(H[g], n, Hs, L, Li, every)
                if st != 0:
                    status[g] = st
                    continue
            if singular:
                continue
            Nk = Nb[b]
            if dyn:  # d = w(J) w(Nᵀ H) / det H (4.9); Q of H N spans null(J H⁻¹)
                if r > 0:
                    km, ke = _hwedge(Hs, every, n, Nk, r, T, escale, every, tau)
                    _q_columns(T, n, r, tau, 0, r, Nt)
                if escale.shape[0] > 0:  # w(J H⁻¹ E) = w(J) w(Nᵀ H E⁻¹) det E / det H
                    km, ke = _mul(km, ke, edet[K])
                    ke += eexp[K]
                d = _ldexp(w * km / dm, ke - de - he * m)
                summary[g, 4] = d
                if not math.isfinite(d):
                    status[g] = 4
                    continue
            for f in range(K):
                fl, ff, nr = table[f, 0], table[f, 1], table[f, 2]
                if fl + ff > r:
                    continue  # fewer working joints than task rows
                for i in range(fl):
                    lk[i] = table[f, 3 + i]
                for i in range(ff):
                    rows[i] = table[f, 3 + width + i]
                rr = r - fl
                for i in range(nr if rr > 0 else 0):  # R is needed where J_R has a null space
                    rs[i] = table[f, 3 + 2 * width + i]
                rho_l = 1.0
                if fl == 1 and rr == 0:  # r = 1: |n_i| of the unit null vector (4.30)
                    rho_l = min(abs(Nk[lk[0], 0]), 1.0)
                elif fl > 0:
                    rho_l = _locked_basis(Nk, r, lk, fl, rs, nr, W, T, tau, NR)
                if rho_l <= tol or (ff > 0 and not dyn):
                    continue  # fault-intolerant (rho <= rho_l), or free joints without H
                wl = rho_l * w
                if not dyn:
                    fail[g, f, 0], fail[g, f, 1] = rho_l, wl
                    continue
                # physical: the reduced system (J_R, H_RR); det H_RR = det H det((H⁻¹)_LL)
                hm, hx, xm, xe = dm, de, km, ke
                if fl == 1:  # (H⁻¹)_ii = |column i of L⁻¹|², rows i.. (L⁻¹ is lower triangular)
                    t = 0.0
                    for i in range(lk[0], n):
                        t += Li[i, lk[0]] * Li[i, lk[0]]
                    hm, hx = _mul(dm, de, t)
                elif fl > 1:
                    for i in range(n):
                        for j in range(fl):
                            W[i, j] = Li[i, lk[j]]
                    gm, gx = _wedge(W, n, fl, tau)
                    hm, hx = _mul(dm, de, gm)
                    hm, hx = _mul(hm, hx, gm)
                    hx += 2 * gx
                if fl > 0:
                    xm, xe = 1.0, 0
                    if rr > 0:
                        xm, xe = _hwedge(Hs, rs, nr, NR, rr, KR, escale, rs, tau)
                        if ff > 0:
                            _q_columns(KR, nr, rr, tau, 0, rr, QR)
                    if escale.shape[0] > 0:  # det E_R
                        xm, xe = _mul(xm, xe, edet[f])
                        xe += eexp[f]
                dl = _ldexp(wl * xm / hm, xe - hx - he * m)
                rho = rho_l
                if ff > 0:
                    if fl == 0:
                        rho_u = _rows_wedge(Nt, rows, ff, rr, W, tau)
                    else:
                        rho_u = _rows_wedge(QR, rows, ff, rr, W, tau)
                    rho = rho_l * rho_u
                    if rho <= tol:
                        continue
                    dl *= rho_u
                # the dissertation's: S = ((H⁻¹)_RR)⁻¹ for H_RR, det S = det H / det H_LL
                dp = dl
                if fl > 0:
                    if fl == 1 and rr == 0:  # det H_LL = H_ii
                        lm, lx = Hs[lk[0], lk[0]], 0
                    else:
                        lm, lx = _schur(Hs, lk, fl, rs, nr, W, A, S, rr > 0)
                    sm, sx = 1.0, 0
                    if rr > 0:
                        sm, sx = _hwedge(S, every, nr, NR, rr, KR, escale, rs, tau)
                    if escale.shape[0] > 0:
                        sm, sx = _mul(sm, sx, edet[f])
                        sx += eexp[f]
                    dp = _ldexp(wl * sm * lm / dm, sx + lx - de - he * m)
                    if ff > 0:
                        _q_columns(KR, nr, rr, tau, 0, rr, QR)
                        dp *= _rows_wedge(QR, rows, ff, rr, W, tau)
                fail[g, f, 0] = rho
                fail[g, f, 1] = wl if ff == 0 else 0.0
                fail[g, f, 2] = dl
                fail[g, f, 3] = dp
                if not (math.isfinite(dl) and math.isfinite(dp)):
                    status[g] = 4


_HELPERS = (
    "_reflect",
    "_house",
    "_q_columns",
    "_mul",
    "_ldexp",
    "_wedge",
    "_rows_wedge",
    "_hwedge",
    "_cholesky",
    "_factor",
    "_jacobi",
    "_inertia",
    "_locked_basis",
    "_schur",
)
_COMPILED: dict[str, Callable[..., Any]] = {}


def _compiled() -> Callable[..., Any]:
    """The compiled kernel: numba is imported and the routines jit-compiled on first use (or
    loaded from numba's on-disk cache); one specialisation for float64 and int64 arrays."""
    if not _COMPILED:
        import numba

        jit = numba.njit(cache=True, error_model="numpy", nogil=True)
        g = globals()
        for name in _HELPERS:
            g[name] = jit(g[name])
        _COMPILED["evaluate"] = jit(g["_evaluate"])
    return _COMPILED["evaluate"]


# --------------------------------------------------------------------------- Python side
def _field(array: str, i: int, doc: str) -> Any:
    """A read-only view of entry ``i`` of the last axis of ``array``, as a property."""
    return property(lambda self: getattr(self, array)[..., i], doc=doc)


@dataclass(frozen=True)
class KernelResult:
    """The kernel's output for a stack of N configurations and K failures.

    Attributes:
        summary: (N, 5): w, sigma_min, cond, singular (1.0 or 0.0), d, as the properties.
        fail: (N, K, 4): rho, w_L, the dynamic index and its published form, as the properties.
        singular_values: (N, min(m, n)) descending, or ``None``.
        null_space: (N, n, r), ``nan`` where singular, or ``None``.
    """

    summary: FloatArray
    fail: FloatArray
    singular_values: FloatArray | None = None
    null_space: FloatArray | None = None

    @classmethod
    def allocate(cls, N: int, K: int) -> KernelResult:
        """Room for the results of N configurations and K failures (:func:`evaluate` ``out``)."""
        return cls(np.empty((N, 5)), np.empty((N, K, 4)))

    manipulability = _field("summary", 0, "(N,) w (4.1); 0 where singular.")
    min_singular_value = _field("summary", 1, "(N,) sigma_min; 0 where singular.")
    condition_number = _field("summary", 2, "(N,) sigma_max / sigma_min (6.7); inf where singular.")
    dynamic_manipulability = _field("summary", 4, "(N,) d (4.8); 0 where singular or without H.")
    relative = _field("fail", 0, "(N, K) each failure's rho (nan: singular, 0: intolerant).")
    reduced = _field("fail", 1, "(N, K) w_L = rho_L w (locked-only failures; 0 otherwise).")
    dynamic = _field("fail", 2, "(N, K) the physical dynamic index of each failure (0 without H).")
    published = _field("fail", 3, "(N, K) the dissertation's form of it.")

    @property
    def singular(self) -> NDArray[np.bool_]:
        """(N,) sigma_min <= rtol sigma_max (or n < m)."""
        return self.summary[:, 3] > 0

    def over_d(self, v: FloatArray) -> FloatArray:
        """``v`` (one row per configuration) over d: a relative dynamic index (``nan`` where
        d = 0: J singular, or no H)."""
        d = self.dynamic_manipulability.reshape(-1, *(1,) * (np.ndim(v) - 1))
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(d > 0, v / d, np.nan)


@lru_cache(maxsize=64)
def _failure_table(
    n: int, failures: tuple[tuple[tuple[int, ...], tuple[int, ...]], ...]
) -> NDArray[np.int64]:
    """The failures as the kernel's index table (see :func:`_evaluate`)."""
    width = max([1] + [len(L) + len(F) for L, F in failures])
    table = np.full((len(failures), 3 + 2 * width + n), -1, np.int64)
    for c, (Ls, Fs) in enumerate(failures):
        R = [j for j in range(n) if j not in set(Ls)]
        table[c, :3] = len(Ls), len(Fs), len(R)
        table[c, 3 : 3 + len(Ls)] = sorted(Ls)
        table[c, 3 + width : 3 + width + len(Fs)] = [R.index(j) for j in sorted(Fs)]
        table[c, 3 + 2 * width : 3 + 2 * width + len(R)] = R
    return table


@lru_cache(maxsize=64)
def _scale_determinants(
    e: tuple[float, ...], failures: tuple[tuple[tuple[int, ...], tuple[int, ...]], ...]
) -> tuple[FloatArray, NDArray[np.int64]]:
    """det E_R = prod of the scales e_j over the unlocked joints R of each failure, then over
    every joint, as mantissa and exponent (empty without scales)."""
    if not e:
        return np.empty(0), np.empty(0, np.int64)
    mant, expo = np.frexp(np.array(e))
    total_m, total_x = float(np.prod(mant)), int(expo.sum())
    locked = [list(L) for L, _ in failures] + [[]]
    dm = np.array([total_m / float(np.prod(mant[L])) for L in locked])
    dx = np.array([total_x - int(expo[L].sum()) for L in locked], np.int64)
    return dm, dx


def _scale(values: Any, n: int, name: str) -> FloatArray:
    """Joint scales checked: n finite positive numbers."""
    v = np.asarray(values, dtype=np.float64)
    if v.shape != (n,) or not np.all(np.isfinite(v) & (v > 0)):
        raise ConfigurationError(
            f"{name} must be {n} finite positive numbers, one per joint; got "
            f"{np.array2string(v.ravel(), precision=4, threshold=10)} (shape {v.shape})"
        )
    return v


_STATUS: dict[int, tuple[type[Exception], str]] = {
    1: (MatrixError, "the Jacobian{where} has NaN or infinite entries: a length of the URDF is "
        "too large for float64 arithmetic"),
    5: (MatrixError, "the Jacobian{where} overflows float64: a length of the URDF is too large "
        "for float64 arithmetic"),
    2: (DynamicsUnavailableError, "the inertia matrix H{where} has NaN or infinite entries: a "
        "mass or inertia of the URDF is too large for float64 arithmetic"),
    3: (DynamicsUnavailableError, "the inertia matrix H{where} is not positive definite: some "
        "link has zero or negative mass or a non-physical inertia tensor; dynamic indices are "
        "undefined"),
    4: (DynamicsUnavailableError, "an index{where} overflows float64 (its value is above "
        "1.8e308): the arm's masses, inertias or lengths are out of range for it; check the URDF"),
}  # fmt: skip
"""The kernel's status codes: the error each raises and its message."""


def _row(k: int, shape: tuple[int, ...]) -> str:
    if len(shape) <= 1:
        return f" of configuration row {k}" if shape and shape[0] > 1 else ""
    return f" at index {tuple(int(i) for i in np.unravel_index(k, shape))}"


def evaluate(
    J: FloatArray,
    H: FloatArray | None,
    failures: Sequence[tuple[Sequence[int], Sequence[int]]],
    *,
    rtol: float,
    tol: float,
    singular_values: bool = False,
    null_space: bool = False,
    shape: tuple[int, ...] | None = None,
    out: KernelResult | None = None,
    rate_scale: FloatArray | None = None,
    torque_scale: FloatArray | None = None,
) -> KernelResult:
    """Run the kernel on a stack.

    The limit-weighted indices (docs/theory.md §3, *Limit-weighted indices*) are the kernel's
    indices of a change of joint coordinates: with rates scaled by U = diag(``rate_scale``)
    the kinematic indices are those of J U (the stack is analysed as J U, U H U), and with
    torques scaled by E = diag(``torque_scale``) every dynamic index is w(J_R H_RR⁻¹ E_R)...
    (the kernel's torque scales are U E, so that U leaves the dynamic indices as they are).

    Args:
        J: Jacobians (N, m, n), float64.
        H: Symmetric inertias (N, n, n), or ``None`` (no dynamic indices).
        failures: (locked columns, free columns) of each failure; disjoint, checked by the caller.
        rtol: Rank tolerance (:data:`ftpin.indices.SINGULAR_RTOL`).
        tol: Fault-intolerance tolerance (:data:`ftpin.indices.INTOLERANT_TOL`).
        singular_values, null_space: Also return these.
        shape: The caller's leading shape of the N rows, to name a bad row in a message.
        out: Where to write the summary and the failures (:meth:`KernelResult.allocate`).
        rate_scale: (n,) positive joint-rate scales, e.g. the velocity limits [rad/s | m/s].
        torque_scale: (n,) positive torque scales, e.g. the effort limits [N m | N].

    Raises:
        MatrixError: A J has NaN or infinite entries (names the row).
        DynamicsUnavailableError: An H is not finite or not positive definite (names the
            row), or an index overflows float64.
    """
    J = np.ascontiguousarray(J, dtype=np.float64)
    N, m, n = J.shape
    e = np.empty(0)
    if rate_scale is not None:  # q = U q': J' = J U, H' = U H U, torques U tau
        u = _scale(rate_scale, n, "rate_scale")
        J = J * u
        H = None if H is None else H * u[:, None] * u
        e = u
    if torque_scale is not None:
        e = _scale(torque_scale, n, "torque_scale") * (e if e.size else 1.0)
    Hc = np.zeros((0, n, n)) if H is None else np.ascontiguousarray(H, dtype=np.float64)
    if H is None:
        e = np.empty(0)
    r = max(n - m, 0)
    K = len(failures)
    res = KernelResult.allocate(N, K) if out is None else out
    sv = np.empty((N if singular_values else 0, min(m, n)))
    null = np.empty((N if null_space else 0, n, r))
    status = np.zeros(N, np.int8)
    if N:
        keyed = tuple((tuple(L), tuple(F)) for L, F in failures)
        table = _failure_table(n, keyed)
        edet, eexp = _scale_determinants(tuple(e.tolist()), keyed)
        _compiled()(
            J, Hc, table, float(rtol), float(tol), res.summary, res.fail, sv, null, status,
            e, edet, eexp,
        )  # fmt: skip
    bad = np.flatnonzero(status)
    if bad.size:
        k = int(bad[0])
        where = _row(k, shape if shape is not None else (N,))
        error, text = _STATUS[int(status[k])]
        raise error(text.format(where=where))
    return KernelResult(
        res.summary,
        res.fail,
        sv if singular_values else None,
        null if null_space else None,
    )
