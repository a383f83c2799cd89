"""Batched analysis: every fault-tolerance index of an arm at many configurations at once.

:func:`analyze_batch` (reached through ``ftpin.analyze(arm, Q)`` with ``Q`` of shape
``(N, n)``) returns a :class:`BatchReport`: the fields of :class:`ftpin.analysis.Report` with a
leading batch axis, e.g. ``batch.worst_case[2].relative_manipulability`` has shape ``(N,)``.

How it is computed (SPEC §2, §3, §7):

* Jacobians and inertias are filled from Pinocchio in one tight loop into preallocated arrays
  (``crba`` in the WORLD convention also leaves the joint Jacobians in ``data``, so
  ``getFrameJacobian`` gives J without a second kinematic pass; checked against
  ``computeFrameJacobian`` once per arm), in chunks of :data:`DEFAULT_CHUNK` configurations.
* Every index is then computed batched, with no per-configuration SVD:

  - the extreme singular values from the extreme eigenvalues of the m x m Gram matrix
    G = J J^T (Householder tridiagonalisation and Laguerre's iteration from outside the
    spectrum, ``eigvalsh`` where it does not settle)
    (absolute error about eps sigma_max^2 in sigma^2, i.e. a relative error of sigma_min of
    about eps cond(J)^2 / 2 <= 1.1e-10 on the rows it is used for, cond(J) <= 1e3);
  - w = sqrt(det G) (4.1) = prod diag L from the Cholesky factor L of G;
  - for r = 1 the unit null vector n (4.30) as P_N e_j = e_j - Z^T Z e_j with Z = L^-1 J,
    projected twice (which squares the error of the Cholesky-QR), j the column with the
    largest P_jj; rho_i = |n_i| (4.30), rho_S = 0 for |S| >= 2 > r;
  - for r > 1 the projector P_N = I - Z^T Z, polished by P <- 3 P^2 - 2 P^3, and
    rho_S^2 = det(P_N[S, S]) (4.34) in closed form for f = 1 (P_ii), f = 2
    (P_ii P_jj - P_ij^2);
  - the dynamic indices from the Cholesky factor of H: d = w(J) w(N^T H) / det H (4.9)
    (for r = 1: w |H n| / det H); free-swinging d^u_F = d rho_F(J H^-1) with
    null(J H^-1) = H null(J) (4.19, 4.20); locked with a square reduced Jacobian
    d^l_L = w_L / det(H_AA), det(H_AA) = det H det((H^-1)_LL) (physical, SPEC §3), and
    the seed's published w_L det(H_LL) / det H (Jacobi's identity for minors of H^-1);
    other locked sets w(J_A X), X = (H_AA)^-1 by a Schur downdate of H^-1, from the QR
    factorisation of (J_A X)^T (not its Gram matrix, whose Cholesky squares cond(J_A X)).

* Reference computations where the batched formulas cannot decide. Rows with cond(J) above
  :data:`HARD_CONDITION` (or ``0.5 / rtol``), or with an inertia of condition above 1e8,
  take singular values (and the singularity decision sigma_min <= rtol sigma_max,
  :data:`ftpin.indices.SINGULAR_RTOL`), the null space (Householder QR) and their dynamic
  indices from the same computations as :mod:`ftpin.indices`, stacked over the rows and
  failure sets. The single-configuration functions report a reduced manipulability or a
  dynamic index as 0 when the reduced matrix is numerically rank deficient
  (sigma_min <= rtol sigma_max); to reproduce that rule, entries close to fault
  intolerance -- rho_S <= 1e-4 for locked sets, rho_F(J H^-1) <= 1e-5 for free-swinging
  ones -- are recomputed the same way. Below round-off (|n_i| <= 1e-12, projector minors
  <= 1e-7) an entry is exactly 0. Relative manipulabilities at or below ``tol``
  (:data:`ftpin.indices.INTOLERANT_TOL`) are 0, as in :mod:`ftpin.indices`.

Everything agrees with :func:`ftpin.analyze` at each configuration to about 1e-10 relative
(tested on Panda and random URDFs, including near-singular configurations). Memory: the
math works on chunks of :data:`DEFAULT_CHUNK` configurations; :func:`iter_analyze` yields
one report per chunk for unbounded N.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin.analysis.report import (
    FAILURE_FIELDS,
    FailureResult,
    Report,
    WorstCaseResult,
    failure_dict,
    jsonable,
)
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError, DynamicsUnavailableError
from ftpin.tasks import Task

__all__ = [
    "DEFAULT_CHUNK",
    "HARD_CONDITION",
    "BatchFailureResult",
    "BatchIndices",
    "BatchReport",
    "BatchWorstCase",
    "analyze_batch",
    "fill_matrices",
    "iter_analyze",
    "progress_bar",
]

FloatArray = NDArray[np.float64]

DEFAULT_CHUNK: int = 4096
"""Configurations per chunk: the working memory of the batched math is O(chunk n^2)."""

HARD_CONDITION: float = 1e3
"""Rows with cond(J) above this are recomputed with :mod:`ftpin.indices` (SVD/QR)."""

_H_HARD_CONDITION = 1e8
_DYN_HARD_CONDITION = 1e4  # cond(J) above which dynamic indices use the reference
_GREY_HI = 1e-4  # locked sets: rho in (floor, this] -> reference functions (rank rule)
_GREY_HI_FREE = 1e-5  # free sets: rho_F(J H^-1) in (floor, this] -> reference functions
_GREY_LO = 1e-7  # round-off floor of sqrt(det P[S, S]) when P = I - Z^T Z (cancellation)
_GREY_LO_EXACT = 1e-12  # floor of |n_i| and |(H n)_i| / |H n| (no cancellation)


# --------------------------------------------------------------------------- progress
def progress_bar(
    total: int, *, desc: str, progress: bool | None = None, unit: str = "config"
) -> Any:
    """A tqdm bar on stderr that appears only after 1 s and only on a terminal.

    Args:
        total: Number of items.
        desc: Label.
        progress: ``False`` disables it; ``None`` (default) shows it when stderr is a tty;
            ``True`` shows it even when stderr is not a tty.
    """
    from tqdm import tqdm

    disable = (not sys.stderr.isatty()) if progress is None else not progress
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        unit_scale=True,
        delay=1.0,
        disable=disable,
        file=sys.stderr,
        leave=False,
    )


# --------------------------------------------------------------------------- filling
_FAST_FILL_OK: dict[int, tuple[pin.Model, bool]] = {}


def _fast_fill_ok(arm: Arm) -> bool:
    """Whether crba(WORLD) + getFrameJacobian reproduces computeFrameJacobian for this arm,
    with a symmetric inertia matrix (checked at two random configurations, once per model)."""
    key = id(arm.model)
    if key not in _FAST_FILL_OK or _FAST_FILL_OK[key][0] is not arm.model:
        data = arm.model.createData()
        ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        ok = True
        for seed in (1, 2):
            q = arm._pin_batch(arm.sample(1, seed=seed))[0]
            J1 = np.array(pin.computeFrameJacobian(arm.model, data, q, arm.tip_id, ref))
            H1 = np.array(pin.crba(arm.model, data, q))
            H2 = np.array(pin.crba(arm.model, data, q, pin.Convention.WORLD))
            J2 = np.array(pin.getFrameJacobian(arm.model, data, arm.tip_id, ref))
            scale = 1e-12 * (1.0 + abs(J1).max() + abs(H1).max())
            ok = ok and bool(
                np.allclose(J1, J2, rtol=0, atol=scale)
                and np.allclose(np.triu(H1), np.triu(H2), rtol=0, atol=scale)
                and np.array_equal(H2, H2.T)
            )
        _FAST_FILL_OK[key] = (arm.model, ok)  # the model is kept: its id is not reused
    return _FAST_FILL_OK[key][1]


def fill_matrices(
    arm: Arm, Q: ArrayLike, task: str | Sequence[str] | Task = "spatial", *, dynamics: bool = False
) -> tuple[FloatArray, FloatArray | None]:
    """Task Jacobians and joint-space inertias of a batch, filled in one loop.

    Same values as :meth:`Arm.jacobian` and :meth:`Arm.inertia` (H symmetrised from its
    upper triangle), LOCAL_WORLD_ALIGNED at the tool frame.

    Args:
        arm: The arm.
        Q: Configurations ``(N, n)`` (or one, ``(n,)``) [rad | m].
        task: Task rows.
        dynamics: Also fill H (requires physical inertia).

    Returns:
        ``J`` of shape ``(N, m, n)`` and ``H`` of shape ``(N, n, n)`` (or ``None``).

    Raises:
        ConfigurationError: Q of the wrong shape, or a row with NaN/inf (names the row).
        TaskError: Unknown task row.
        DynamicsUnavailableError: ``dynamics`` on an arm without physical inertia.
    """
    return _fill(arm, Q, task, dynamics)


def _fill(
    arm: Arm,
    Q: ArrayLike,
    task: str | Sequence[str] | Task,
    dynamics: bool,
    J_out: FloatArray | None = None,
    H_out: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray | None]:
    """:func:`fill_matrices`, writing J into ``J_out`` ``(N, m, n)`` and H into ``H_out``
    ``(N, n, n)`` where given (Pinocchio's results go there directly when the task takes
    every row and column), which are then returned."""
    rows = np.asarray(Task.parse(task).indices, dtype=np.intp)
    A = np.atleast_2d(arm.check_configuration(Q, warn_limits=False))
    P = arm._pin_batch(A)
    N = P.shape[0]
    model, data = arm.model, arm.model.createData()
    fid = arm.tip_id
    ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    nv = model.nv
    cols = arm.velocity_columns
    full_cols = cols.size == nv and bool(np.all(cols == np.arange(nv)))
    all_rows = full_cols and rows.size == 6 and bool(np.all(rows == np.arange(6)))
    J6 = J_out if (all_rows and J_out is not None) else np.empty((N, 6, nv))
    if dynamics:
        arm.require_dynamics()
        H6 = H_out if (full_cols and H_out is not None) else np.empty((N, nv, nv))
        crba, gfj = pin.crba, pin.getFrameJacobian
        if _fast_fill_ok(arm):  # one pass: WORLD crba leaves the joint Jacobians in data
            world = pin.Convention.WORLD
            for k, qk in enumerate(P):  # row views by iteration: cheaper than P[k]
                H6[k] = crba(model, data, qk, world)
                J6[k] = gfj(model, data, fid, ref)
        else:  # pragma: no cover - Pinocchio versions where WORLD crba differs
            cfj = pin.computeFrameJacobian
            for k in range(N):
                J6[k] = cfj(model, data, P[k], fid, ref)
                H6[k] = crba(model, data, P[k])
            H6 = np.triu(H6) + np.swapaxes(np.triu(H6, 1), 1, 2)
        H = H6 if full_cols else H6[:, cols[:, None], cols[None, :]]
        if H_out is not None and H is not H_out:
            H_out[...] = H
            H = H_out
    else:
        cfj = pin.computeFrameJacobian
        for k, qk in enumerate(P):
            J6[k] = cfj(model, data, qk, fid, ref)
        H = None
    if all_rows:
        return J6, H
    J = J6[:, rows][:, :, cols] if not full_cols else J6[:, rows]
    if J_out is not None:
        J_out[...] = J
        J = J_out
    return J, H


# --------------------------------------------------------------------------- batched math
def _forward_solve_bl(Lt: NDArray[Any], Bt: NDArray[Any]) -> FloatArray:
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


def _tridiagonal_bl(At: NDArray[Any]) -> tuple[FloatArray, FloatArray]:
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


def _laguerre_step(a: FloatArray, e2: FloatArray, x: FloatArray) -> FloatArray:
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


def _extreme_eigenvalues_bl(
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
    a, e = _tridiagonal_bl(Gt)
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
            step = _laguerre_step(AEi[:m], AEi[m:], xi)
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


def _cholesky_bl(At: NDArray[Any]) -> FloatArray:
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


def _forward_solve(L: NDArray[Any], B: NDArray[Any], batch_last: bool = False) -> FloatArray:
    """L^-1 B for lower-triangular L ``(N, m, m)`` and B ``(N, m, k)`` (forward substitution,
    vectorised over the batch with the batch axis last for contiguous row operations).

    Returns ``(N, m, k)``, or ``(m, k, N)`` with ``batch_last``.
    """
    N = L.shape[0]
    Lt = np.ascontiguousarray(np.moveaxis(L, 0, -1))  # (m, m, N)
    Bt = np.ascontiguousarray(np.moveaxis(np.broadcast_to(B, (N, *B.shape[-2:])), 0, -1))
    X = _forward_solve_bl(Lt, Bt)
    return X if batch_last else np.moveaxis(X, -1, 0)


def _wedge(M: FloatArray, rtol: float) -> FloatArray:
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


def _sets_array(sets: Iterable[Sequence[int]] | NDArray[np.intp]) -> NDArray[np.intp]:
    arr = np.asarray([tuple(s) for s in sets], dtype=np.intp)
    return arr.reshape(len(arr), -1)


class BatchIndices:
    """Batched index math for a stack of Jacobians and (optionally) inertias.

    The intermediate quantities (singular values, projector, Cholesky factor of H, ...) are
    computed once and shared by every index asked for; see the module docstring for the
    formulas and their precision.

    Args:
        J: Jacobians ``(N, m, n)``.
        H: Inertias ``(N, n, n)``, symmetric positive definite, or ``None``.
        rtol: Rank tolerance (:data:`ftpin.indices.SINGULAR_RTOL`).
        tol: Fault-intolerance tolerance (:data:`ftpin.indices.INTOLERANT_TOL`).

    Raises:
        DynamicsUnavailableError: Some H is not positive definite (names the row).
    """

    def __init__(
        self,
        J: ArrayLike,
        H: ArrayLike | None = None,
        *,
        rtol: float = ix.SINGULAR_RTOL,
        tol: float = ix.INTOLERANT_TOL,
    ) -> None:
        self.J = np.asarray(J, dtype=float)
        if self.J.ndim != 3:
            raise ConfigurationError(f"J must have shape (N, m, n); got {self.J.shape}")
        self.N, self.m, self.n = self.J.shape
        self.r = self.n - self.m
        self.rtol = float(rtol)
        self.tol = float(tol)
        self.H: FloatArray | None = None if H is None else np.asarray(H, dtype=float)
        self._kinematics()
        if self.H is not None:
            self._dynamics()

    # ------------------------------------------------------------------ kinematics
    def _kinematics(self) -> None:
        J, N, m, n = self.J, self.N, self.m, self.n
        self.hard = np.zeros(N, dtype=bool)
        self.null_vector: FloatArray | None = None
        if n < m or N == 0:
            self.singular = np.ones(N, dtype=bool)
            self.manipulability = np.zeros(N)
            self.min_singular_value = np.zeros(N)
            self.condition_number = np.full(N, np.inf)
            self._P: FloatArray | None = np.full((N, n, n), np.nan)
            self._P_hard = np.zeros((0, n, n))
            return
        Jt = np.ascontiguousarray(np.moveaxis(J, 0, -1))  # (m, n, N): batch axis last
        Gt = np.einsum("ikn,jkn->ijn", Jt, Jt)  # J J^T, (m, m, N)
        lmin, lmax, done = _extreme_eigenvalues_bl(Gt)
        if not np.all(done):  # Laguerre did not settle: LAPACK for those rows
            lam = np.linalg.eigvalsh(np.moveaxis(Gt[:, :, ~done], -1, 0))
            lmin[~done], lmax[~done] = lam[:, 0], lam[:, -1]
        kappa = min(HARD_CONDITION, 0.5 / self.rtol)
        with np.errstate(invalid="ignore"):
            hard = ~(lmin * kappa**2 > lmax) | ~(lmax > 0)
        any_hard = bool(np.any(hard))
        if any_hard:
            Gt[:, :, hard] = np.eye(m)[:, :, None]  # placeholder rows, overwritten below
            lmin = np.where(hard, 1.0, lmin)
            lmax = np.where(hard, 1.0, lmax)
        Lt = _cholesky_bl(Gt)
        smin = np.sqrt(lmin)
        self.min_singular_value = smin
        self.condition_number = np.sqrt(lmax) / smin
        self.manipulability = np.prod(np.diagonal(Lt, axis1=0, axis2=1), axis=-1)
        self.singular = np.zeros(N, dtype=bool)
        P: FloatArray | None = None
        if self.r == 1:  # the unit null vector (4.30) is all that is needed
            Zt = _forward_solve_bl(Lt, Jt)  # (m, n, N): L^-1 J, rows orthonormal ~ eps cond^2
            zz = np.einsum("ijn,ijn->jn", Zt, Zt)  # 1 - P_jj
            j = np.argmin(zz, axis=0)  # the column with the largest P_jj >= 1/n
            cols = np.arange(N)
            zj = Zt[:, j, cols]  # (m, N)
            v = -np.einsum("ijn,in->jn", Zt, zj)
            v[j, cols] += 1.0  # P e_j
            v -= np.einsum("ijn,in->jn", Zt, np.einsum("ijn,jn->in", Zt, v))  # project again
            v /= np.sqrt(np.einsum("jn,jn->n", v, v))
            self.null_vector = v.T
        elif self.r > 1:
            Z = np.moveaxis(_forward_solve_bl(Lt, Jt), -1, 0)
            P = np.eye(n) - np.swapaxes(Z, 1, 2) @ Z
            P2 = P @ P
            P = 3.0 * P2 - 2.0 * (P2 @ P)  # squares the error in the row space of J
        else:
            P = np.zeros((N, n, n))
        self._P_hard = np.zeros((0, n, n))
        if any_hard:
            Jh = J[hard]
            s = np.linalg.svd(Jh, compute_uv=False)
            sing = s[:, -1] <= self.rtol * s[:, 0]
            with np.errstate(divide="ignore", invalid="ignore"):
                self.min_singular_value[hard] = np.where(sing, 0.0, s[:, -1])
                self.condition_number[hard] = np.where(sing, np.inf, s[:, 0] / s[:, -1])
            self.manipulability[hard] = np.where(sing, 0.0, np.prod(s, axis=1))
            self.singular[hard] = sing
            Ph = ix.null_projector(Jh, self.rtol)
            self._P_hard = Ph
            if P is not None:
                P[hard] = Ph
            if self.null_vector is not None:
                self.null_vector[hard] = self._unit_null_vector(Ph)
        self._P = P
        self.hard = hard

    @property
    def projector(self) -> FloatArray:
        """Null-space projector P_N = N N^T, ``(N, n, n)``; ``nan`` on singular rows."""
        if self._P is None:
            nv = self.null_vector
            if nv is None:  # pragma: no cover - set whenever P is not
                raise AssertionError("internal: no null space")
            self._P = nv[:, :, None] * nv[:, None, :]
        return self._P

    @staticmethod
    def _unit_null_vector(P: FloatArray) -> FloatArray:
        """Unit null vector (r = 1) from the strongest column of P_N = n n^T, ``(N, n)``.

        Its entries n_i = P_ij / sqrt(P_jj) carry no cancellation, so |n_i| is accurate to
        round-off even where it is 0 (unlike sqrt(P_ii)); ``nan`` where P is.
        """
        diag = np.diagonal(P, axis1=1, axis2=2)
        jstar = np.argmax(np.nan_to_num(diag, nan=-1.0), axis=1)
        col = np.take_along_axis(P, jstar[:, None, None], axis=2)[:, :, 0]
        pj = np.take_along_axis(diag, jstar[:, None], axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return col / np.sqrt(pj)

    def _raw_relative(self, S: NDArray[np.intp]) -> FloatArray:
        """rho_S before the fault-intolerance cut, ``(N, len(S))``; ``nan`` on singular rows."""
        f = S.shape[1]
        if f == 1 and self.null_vector is not None:
            raw = np.abs(self.null_vector[:, S[:, 0]])  # (4.30)
            if np.any(self.hard):  # the reference formula on the reference projector
                Ph = self._P_hard
                with np.errstate(invalid="ignore"):
                    raw[self.hard] = np.sqrt(np.clip(Ph[:, S[:, 0], S[:, 0]], 0.0, 1.0))
            return raw
        if f == 1:
            r2 = self.projector[:, S[:, 0], S[:, 0]]
        elif f == 2:
            i, j = S[:, 0], S[:, 1]
            P = self.projector
            r2 = P[:, i, i] * P[:, j, j] - P[:, i, j] ** 2
        else:
            r2 = np.linalg.det(self.projector[:, S[:, :, None], S[:, None, :]])
        with np.errstate(invalid="ignore"):
            return np.sqrt(np.clip(r2, 0.0, 1.0))

    def _floor(self, f: int) -> float:
        """Round-off floor of the raw relative index of f-sets: below it, exactly 0."""
        return _GREY_LO_EXACT if (f == 1 and self.r == 1) else _GREY_LO

    def _grey(self, raw: FloatArray, f: int, hi: float = _GREY_HI) -> NDArray[np.bool_]:
        """Entries close to fault intolerance, recomputed by the reference functions.

        There the single-configuration functions decide 0 by the rank of the reduced matrix
        (sigma_min <= rtol sigma_max), which the batched formulas do not see.
        """
        with np.errstate(invalid="ignore"):
            return (raw > self._floor(f)) & (raw <= hi) & ~self.singular[:, None]

    def _cut(self, raw: FloatArray, f: int) -> FloatArray:
        """The raw relative index with round-off (below the floor) and nan set to 0."""
        with np.errstate(invalid="ignore"):
            return np.where(raw > self._floor(f), raw, 0.0)

    def relative(self, sets: Iterable[Sequence[int]] | NDArray[np.intp]) -> FloatArray:
        """rho_S (4.4, 4.34) for every set of locked joints, ``(N, len(sets))``.

        0 for |S| > r, ``nan`` on singular rows, 0 where rho_S <= tol.
        """
        S = _sets_array(sets)
        if S.shape[1] == 0:
            return np.where(self.singular[:, None], np.nan, np.ones((self.N, len(S))))
        if S.shape[1] > self.r:
            return np.where(self.singular[:, None], np.nan, np.zeros((self.N, len(S))))
        rho = self._raw_relative(S)
        with np.errstate(invalid="ignore"):
            return np.where(rho <= self.tol, 0.0, rho)

    def reduced(self, sets: Iterable[Sequence[int]] | NDArray[np.intp]) -> FloatArray:
        """Reduced manipulability w_S = rho_S w (4.3, 4.4), ``(N, len(sets))``; 0 if singular.

        Entries with rho_S within ~1e-4 of fault intolerance (and rows with ill-conditioned J)
        come from :func:`ftpin.indices.reduced_manipulability`.
        """
        S = _sets_array(sets)
        f = S.shape[1]
        if f > self.r:
            return np.zeros((self.N, len(S)))
        if f == 0:
            return np.repeat(self.manipulability[:, None], len(S), axis=1)
        raw = self._raw_relative(S)
        out = self._cut(raw, f) * self.manipulability[:, None]
        out[self.singular] = 0.0
        self._patch(out, S, self._grey(raw, f), None, "reduced")
        return out

    def _patch(
        self,
        out: FloatArray,
        S: NDArray[np.intp],
        grey: NDArray[np.bool_],
        hard: NDArray[np.bool_] | None,
        kind: str,
    ) -> None:
        """Recompute ``grey`` entries, and every entry of the ``hard`` rows, as the reference
        function of :mod:`ftpin.indices` named by ``kind`` does, stacked over the sets
        (:meth:`_reference_stacked`)."""
        take = grey if hard is None else grey | hard[:, None]
        if np.any(take):
            out[take] = self._reference_stacked(kind, take, S)

    def _reference_stacked(
        self, kind: str, take: NDArray[np.bool_], S: NDArray[np.intp]
    ) -> FloatArray:
        """What :func:`ftpin.indices.dynamic_locked` (``kind="locked"``),
        ``dynamic_locked_published`` (``"published"``), ``dynamic_free`` (``"free"``) or
        ``reduced_manipulability`` (``"reduced"``)
        compute -- solve, SVD, the rank rule -- for the entries ``take`` ``(N, C)``, in one
        stacked SVD; returns the values in the order of ``out[take]``."""
        n, m = self.n, self.m
        rows_any = take.any(axis=1)
        J = self.J[rows_any]
        H = Hinv = Mfree = None
        if kind != "reduced":
            if self.H is None:  # pragma: no cover - dynamic kinds only
                raise AssertionError("internal: no inertia")
            H = self.H[rows_any]
            H = 0.5 * (H + np.swapaxes(H, -1, -2))
            if kind == "published":
                Hinv = np.linalg.inv(H)
            elif kind == "free":
                Mfree = np.swapaxes(np.linalg.solve(H, np.swapaxes(J, -1, -2)), -1, -2)
        sub = take[rows_any]  # (k, C)
        mats = np.empty((int(sub.sum()), m, n - S.shape[1]))
        where = np.nonzero(sub)  # row-major: the order of out[take]
        for c, s in enumerate(S):
            sel = sub[:, c]
            if not np.any(sel):
                continue
            gone = {int(j) for j in s}
            keep = [j for j in range(n) if j not in gone]
            if kind == "reduced":
                M = J[sel][:, :, keep]
            elif Mfree is not None:  # free
                M = Mfree[sel][:, :, keep]
            elif Hinv is not None:  # published
                M = J[sel][:, :, keep] @ Hinv[sel][:, keep, :][:, :, keep]
            elif H is not None:  # locked (H is set for every dynamic kind)
                Hs = H[sel]
                M = np.swapaxes(
                    np.linalg.solve(
                        Hs[:, keep, :][:, :, keep], np.swapaxes(J[sel][:, :, keep], -1, -2)
                    ),
                    -1,
                    -2,
                )
            mats[where[1] == c] = M
        if mats.shape[-1] < m:
            return np.zeros(mats.shape[0])
        if not np.all(np.isfinite(mats)):  # pragma: no cover - singular rows are excluded
            mats = np.nan_to_num(mats)
        sv = np.linalg.svd(mats, compute_uv=False)
        w = np.prod(sv, axis=-1)
        return np.where(sv[..., -1] <= self.rtol * sv[..., 0], 0.0, w)

    # ------------------------------------------------------------------ dynamics
    def _dynamics(self) -> None:
        H = self.H
        if H is None:  # pragma: no cover - called only with H
            return
        N, n = self.N, self.n
        if H.shape != (N, n, n):
            raise ConfigurationError(f"H must have shape ({N}, {n}, {n}); got {H.shape}")
        Ht = np.ascontiguousarray(np.moveaxis(H, 0, -1))  # (n, n, N)
        Lht = _cholesky_bl(Ht)
        dgt = np.diagonal(Lht, axis1=0, axis2=1)  # (N, n)
        pd = np.all(np.isfinite(dgt), axis=1) & np.all(np.isfinite(H), axis=(1, 2))
        if not np.all(pd):
            bad = int(np.nonzero(~pd)[0][0])
            raise DynamicsUnavailableError(
                f"inertia matrix of configuration row {bad} is not positive definite: some "
                "link has zero or negative mass or a non-physical inertia tensor"
            )
        dg = dgt
        self.det_inertia = np.prod(dg, axis=1) ** 2
        Linv_t = _forward_solve_bl(Lht, np.eye(n)[:, :, None])  # (n, n, N)
        self._Linv_t = Linv_t
        self._Hinv: FloatArray | None = None
        self.inertia_inverse_diagonal = np.einsum("kin,kin->ni", Linv_t, Linv_t)
        # The kinematic quantities of every row are exact enough for the dynamic formulas
        # (SVD/QR on the hard rows); the reference is needed where its rank rule could
        # snap a reduced J_A H_AA^-1 of cond ~ cond(J) cond(H) to 0 (SPEC §2 tolerance).
        self.hard_dyn = (self.condition_number > _DYN_HARD_CONDITION) | (
            (dg.max(axis=1) / dg.min(axis=1)) ** 2 > _H_HARD_CONDITION
        )
        r = self.r
        ok = ~self.singular
        # K = H N spans null(J H^-1); d = w(J) w(N^T H) / det H (4.9).
        if r == 1 and self.null_vector is not None:
            nv = np.where(ok[:, None], self.null_vector, 0.0)
            K = np.einsum("nij,nj->ni", H, nv)
            knorm = np.sqrt(np.einsum("ni,ni->n", K, K))
            d = self.manipulability * knorm / self.det_inertia
            with np.errstate(invalid="ignore", divide="ignore"):
                self._free_unit = K / knorm[:, None]  # unit null vector of J H^-1
            self._dyn_projector: FloatArray | None = None
        elif r > 0:
            d = np.zeros(N)
            self._dyn_projector = np.full((N, n, n), np.nan)
            if np.any(ok):
                _, V = np.linalg.eigh(self.projector[ok])
                K = H[ok] @ V[:, :, n - r :]
                KtK = np.swapaxes(K, 1, 2) @ K
                Lk = np.linalg.cholesky(KtK)
                wk = np.prod(np.diagonal(Lk, axis1=1, axis2=2), axis=1)
                Y = _forward_solve(Lk, np.swapaxes(K, 1, 2))  # Lk^-1 K^T
                self._dyn_projector[ok] = np.swapaxes(Y, 1, 2) @ Y
                d[ok] = self.manipulability[ok] * wk / self.det_inertia[ok]
        else:
            d = self.manipulability / self.det_inertia
            self._dyn_projector = np.zeros((N, n, n))
        d = np.where(ok, d, 0.0)
        if np.any(self.hard_dyn):
            h = self.hard_dyn
            d[h] = ix.dynamic_manipulability(self.J[h], H[h], self.rtol)
        self.dynamic_manipulability = d

    @property
    def inertia_inverse(self) -> FloatArray:
        """H^-1 = L^-T L^-1 from the Cholesky factor of H, ``(N, n, n)``."""
        if self._Hinv is None:
            self._Hinv = np.ascontiguousarray(
                np.moveaxis(np.einsum("kin,kjn->ijn", self._Linv_t, self._Linv_t), -1, 0)
            )
        return self._Hinv

    def _require_h(self) -> FloatArray:
        if self.H is None:
            raise DynamicsUnavailableError("dynamic indices need the inertia matrices H")
        return self.H

    def dynamic_free(self, sets: Iterable[Sequence[int]] | NDArray[np.intp]) -> FloatArray:
        """Free-swinging index d^u_F = w((J H^-1)[:, A]) (4.19), ``(N, len(sets))``.

        Computed as d rho_F(J H^-1) from null(J H^-1) = H null(J) (4.20); 0 for |F| > r, on
        singular rows and below round-off. Entries with rho_F(J H^-1) <= 1e-5 come from
        :func:`ftpin.indices.dynamic_free` (its rank rule decides which are 0).
        """
        self._require_h()
        S = _sets_array(sets)
        f = S.shape[1]
        if f == 0:
            return np.repeat(self.dynamic_manipulability[:, None], len(S), axis=1)
        if f > self.r:
            return np.zeros((self.N, len(S)))
        if f == 1 and self._dyn_projector is None:
            raw = np.abs(self._free_unit[:, S[:, 0]])
            floor = _GREY_LO_EXACT
        else:
            P = self._dyn_projector
            if P is None:  # pragma: no cover - r == 1 has f == 1 only
                raise AssertionError("internal: no projector")
            if f == 1:
                r2 = P[:, S[:, 0], S[:, 0]]
            elif f == 2:
                i, j = S[:, 0], S[:, 1]
                r2 = P[:, i, i] * P[:, j, j] - P[:, i, j] ** 2
            else:
                r2 = np.linalg.det(P[:, S[:, :, None], S[:, None, :]])
            with np.errstate(invalid="ignore"):
                raw = np.sqrt(np.clip(r2, 0.0, 1.0))
            floor = _GREY_LO_EXACT if f == 1 else _GREY_LO
        raw = np.nan_to_num(raw)
        out = np.where(raw > floor, raw, 0.0) * self.dynamic_manipulability[:, None]
        out[self.singular] = 0.0
        grey = (raw > floor) & (raw <= _GREY_HI_FREE) & ~self.singular[:, None]
        self._patch(out, S, grey, self.hard_dyn, "free")
        return out

    def dynamic_locked(
        self, sets: Iterable[Sequence[int]] | NDArray[np.intp], *, published: bool = False
    ) -> FloatArray:
        """Locked-joint dynamic index per set, ``(N, len(sets))``.

        Physical (default): d^l_L = w(J_A (H_AA)^-1) (SPEC §3 erratum); ``published=True``:
        the seed's w(J_A (H^-1)_AA) (4.10). 0 where J_A has fewer than m columns, on singular
        rows and below round-off; entries with rho_L <= 1e-4 come from :mod:`ftpin.indices`.
        """
        H = self._require_h()
        S = _sets_array(sets)
        N, n, m = self.N, self.n, self.m
        f = S.shape[1]
        if f == 0:
            return np.repeat(self.dynamic_manipulability[:, None], len(S), axis=1)
        if n - f < m:
            return np.zeros((N, len(S)))
        out = np.zeros((N, len(S)))
        raw = self._raw_relative(S)
        wS = self._cut(raw, f) * self.manipulability[:, None]
        single = f == 1 and n - f == m
        if single:  # one locked joint, square J_A: (H_AA)^-1 minors from diag H, diag H^-1
            j = S[:, 0]
            if published:
                out = wS * np.diagonal(H, axis1=1, axis2=2)[:, j] / self.det_inertia[:, None]
            else:
                out = wS / (self.det_inertia[:, None] * self.inertia_inverse_diagonal[:, j])
        for c, s in enumerate(S if not single else ()):
            s_l = [int(j) for j in s]
            if n - f == m:  # square reduced Jacobian: Jacobi's identity for minors
                if published:
                    out[:, c] = wS[:, c] * _det_small(H[:, s_l][:, :, s_l]) / self.det_inertia
                else:  # f >= 2 here: f = 1 with a square J_A is the vectorised case above
                    dI = _det_small(self.inertia_inverse[:, s_l][:, :, s_l])
                    out[:, c] = wS[:, c] / (self.det_inertia * dI)
            else:
                A = [j for j in range(n) if j not in s_l]
                Hinv = self.inertia_inverse
                X = Hinv[:, A][:, :, A]
                if not published:  # (H_AA)^-1 by a Schur downdate of H^-1
                    X = X - Hinv[:, A][:, :, s_l] @ np.linalg.solve(
                        Hinv[:, s_l][:, :, s_l], Hinv[:, s_l][:, :, A]
                    )
                val = _wedge(self.J[:, :, A] @ X, self.rtol)
                out[:, c] = np.where(wS[:, c] > 0, val, 0.0)
        out[self.singular] = 0.0
        kind = "published" if published else "locked"
        self._patch(out, S, self._grey(raw, f), self.hard_dyn, kind)
        return out

    def dynamic_mixed(
        self, locked: Sequence[int], free: Sequence[int], *, published: bool = False
    ) -> FloatArray:
        """Mixed failure, physical w(J_R (H_RR)^-1 [:, A]) or published (4.23), ``(N,)``.

        Computed with :mod:`ftpin.indices` (batched over the rows).
        """
        H = self._require_h()
        fn = ix.dynamic_mixed_published if published else ix.dynamic_mixed
        out = np.asarray(fn(self.J, H, list(locked), list(free), rtol=self.rtol), dtype=float)
        return np.where(self.singular, 0.0, out)

    def relative_dynamic(self, values: FloatArray) -> FloatArray:
        """values / d, ``nan`` where d = 0 (SPEC §3); ``values`` is ``(N,)`` or ``(N, k)``."""
        d = self.dynamic_manipulability
        dd = d if values.ndim == 1 else d[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(dd > 0, values / np.where(dd > 0, dd, 1.0), np.nan)


def _det_small(A: FloatArray) -> FloatArray:
    k = A.shape[-1]
    if k == 1:
        return A[:, 0, 0]
    if k == 2:
        return A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] * A[:, 1, 0]
    return np.linalg.det(A)


# --------------------------------------------------------------------------- report types
@dataclass(frozen=True)
class BatchFailureResult:
    """Indices of one failure scenario at every configuration of a batch.

    The fields of :class:`ftpin.analysis.FailureResult` with a leading batch axis: each
    numeric field is an ``(N,)`` array, or ``None`` where it does not apply to the scenario.
    ``fault_intolerant`` is False on singular rows (see :attr:`BatchReport.singular`).
    """

    locked: tuple[str, ...]
    free: tuple[str, ...] = ()
    reduced_manipulability: FloatArray | None = None
    relative_manipulability: FloatArray | None = None
    fault_intolerant: NDArray[np.bool_] | None = None
    dynamic_locked: FloatArray | None = None
    dynamic_locked_published: FloatArray | None = None
    dynamic_free: FloatArray | None = None
    dynamic_mixed: FloatArray | None = None
    dynamic_mixed_published: FloatArray | None = None
    relative_dynamic: FloatArray | None = None

    _FIELDS = FAILURE_FIELDS

    def row(self, k: int, singular: bool = False) -> FailureResult:
        """The :class:`FailureResult` of configuration ``k``."""
        kw: dict[str, Any] = {}
        for name in self._FIELDS:
            v = getattr(self, name)
            if v is None:
                kw[name] = None
            elif name == "fault_intolerant":
                kw[name] = None if singular else bool(v[k])
            else:
                kw[name] = float(v[k])
        return FailureResult(locked=self.locked, free=self.free, **kw)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict of the fields that apply (arrays become lists)."""
        return failure_dict(self)


@dataclass(frozen=True)
class BatchWorstCase:
    """Worst f-joint locked failure at every configuration.

    Attributes:
        f: Number of failed joints.
        relative_manipulability: min over all C(n, f) sets of rho_S, ``(N,)`` (``nan`` where
            J is singular).
        joint_indices: Columns of the set attaining it, ``(N, f)`` (first in lexicographic
            order on ties; ``-1`` where J is singular).
        bound: sqrt(C(r, f) / C(n, f)) (4.37).
        joint_names: The arm's joints, to name :attr:`joint_indices`.
        all_values: rho_S for every set, ``(N, C(n, f))``, ordered as :attr:`sets`.
        sets: The sets, ``(C(n, f), f)``.
    """

    f: int
    relative_manipulability: FloatArray
    joint_indices: NDArray[np.intp]
    bound: float
    joint_names: tuple[str, ...]
    all_values: FloatArray
    sets: NDArray[np.intp]

    def joints(self, k: int) -> tuple[str, ...]:
        """Names of the worst set at configuration ``k`` (empty where J is singular)."""
        idx = self.joint_indices[k]
        return () if np.any(idx < 0) else tuple(self.joint_names[int(i)] for i in idx)

    def row(self, k: int) -> WorstCaseResult:
        """The :class:`WorstCaseResult` of configuration ``k``."""
        v = float(self.relative_manipulability[k])
        att: tuple[tuple[str, ...], ...] = ()
        if not np.isnan(v):
            hit = np.nonzero(self.all_values[k] <= v + 1e-9)[0]
            att = tuple(tuple(self.joint_names[int(j)] for j in self.sets[c]) for c in hit)
        return WorstCaseResult(
            f=self.f,
            joints=self.joints(k),
            relative_manipulability=v,
            bound=self.bound,
            attaining=att,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (per-configuration lists)."""
        return {
            "joint_indices": jsonable(self.joint_indices),
            "relative_manipulability": jsonable(self.relative_manipulability),
            "bound": jsonable(self.bound),
        }


@dataclass(frozen=True)
class BatchReport:
    """Fault-tolerance indices of an arm at N configurations (see :class:`Report`).

    Every per-configuration field of :class:`Report` is here with a leading axis of length N;
    ``batch[k]`` is the :class:`Report` of configuration ``k`` and :meth:`statistics` the
    sample statistics (:mod:`ftpin.analysis.stats`).

    Attributes:
        robot, tip, task, task_rows, joints, m, n: As in :class:`Report`.
        q: Configurations ``(N, n)`` [rad | m].
        jacobian: ``(N, m, n)``.
        inertia: ``(N, n, n)`` or ``None``.
        manipulability, min_singular_value, condition_number: ``(N,)``.
        dynamic_manipulability: ``(N,)`` or ``None``.
        singular: ``(N,)`` bool.
        failures: Every locked set of size 1..f, then every free set of size 1..f (with
            dynamics), as in :class:`Report`, each a :class:`BatchFailureResult`.
        worst_case: :class:`BatchWorstCase` keyed by f.
        scenario: The named scenario, if any.
        dynamics_unavailable: Why dynamic indices are missing, or ``None``.
        tolerances: The tolerances used.
    """

    robot: str
    tip: str
    task: str
    task_rows: tuple[str, ...]
    joints: tuple[str, ...]
    q: FloatArray
    m: int
    n: int
    jacobian: FloatArray
    inertia: FloatArray | None
    manipulability: FloatArray
    min_singular_value: FloatArray
    condition_number: FloatArray
    dynamic_manipulability: FloatArray | None
    singular: NDArray[np.bool_]
    failures: tuple[BatchFailureResult, ...]
    worst_case: Mapping[int, BatchWorstCase]
    scenario: BatchFailureResult | None = None
    dynamics_unavailable: str | None = None
    tolerances: Mapping[str, float] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def redundancy(self) -> int:
        """r = n - m."""
        return self.n - self.m

    def failure(self, locked: Sequence[str] = (), free: Sequence[str] = ()) -> BatchFailureResult:
        """The result for a scenario among :attr:`failures` (order-insensitive).

        Raises:
            KeyError: Scenario not analysed.
        """
        key = (frozenset(locked), frozenset(free))
        for fr in (*self.failures, *((self.scenario,) if self.scenario else ())):
            if (frozenset(fr.locked), frozenset(fr.free)) == key:
                return fr
        raise KeyError(f"scenario locked={list(locked)} free={list(free)} was not analysed")

    def __getitem__(self, k: int) -> Report:
        """The single-configuration :class:`Report` of row ``k``."""
        N = len(self)
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not -N <= k < N:
            raise IndexError(f"configuration index {k!r} out of range for a batch of {N}")
        k = int(k) % N
        sing = bool(self.singular[k])
        return Report(
            robot=self.robot,
            tip=self.tip,
            task=self.task,
            task_rows=self.task_rows,
            joints=self.joints,
            q=self.q[k].copy(),
            m=self.m,
            n=self.n,
            jacobian=self.jacobian[k].copy(),
            inertia=None if self.inertia is None else self.inertia[k].copy(),
            manipulability=float(self.manipulability[k]),
            min_singular_value=float(self.min_singular_value[k]),
            condition_number=float(self.condition_number[k]),
            dynamic_manipulability=None
            if self.dynamic_manipulability is None
            else float(self.dynamic_manipulability[k]),
            singular=sing,
            failures=tuple(fr.row(k, sing) for fr in self.failures),
            worst_case={f: wc.row(k) for f, wc in self.worst_case.items()},
            scenario=None if self.scenario is None else self.scenario.row(k, sing),
            dynamics_unavailable=self.dynamics_unavailable,
            tolerances=self.tolerances,
        )

    def statistics(self) -> Any:
        """Sample statistics of this batch (:func:`ftpin.analysis.stats.batch_statistics`)."""
        from ftpin.analysis.stats import batch_statistics

        return batch_statistics(self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict with the keys of :meth:`Report.to_dict`, values per configuration."""
        return {
            "robot": self.robot,
            "tip": self.tip,
            "task": self.task,
            "task_rows": list(self.task_rows),
            "joints": list(self.joints),
            "count": len(self),
            "q": jsonable(self.q),
            "m": self.m,
            "n": self.n,
            "manipulability": jsonable(self.manipulability),
            "min_singular_value": jsonable(self.min_singular_value),
            "condition_number": jsonable(self.condition_number),
            "dynamic_manipulability": jsonable(self.dynamic_manipulability),
            "singular": jsonable(self.singular),
            "failures": [fr.to_dict() for fr in self.failures],
            "worst_case": {str(f): wc.to_dict() for f, wc in self.worst_case.items()},
            "scenario": self.scenario.to_dict() if self.scenario is not None else None,
            "dynamics_unavailable": self.dynamics_unavailable,
            "tolerances": dict(self.tolerances),
        }

    def summary(self) -> str:
        """A readable summary: the sample statistics table."""
        return str(self.statistics().to_text())

    def to_text(self) -> str:
        """Same as :meth:`summary`."""
        return self.summary()

    def __str__(self) -> str:
        return self.summary()


# --------------------------------------------------------------------------- driver
Blocks = dict[str, np.ndarray]


def _chunk_blocks(
    arm: Arm,
    Q: FloatArray,
    t: Task,
    f: int,
    L: tuple[int, ...],
    F: tuple[int, ...],
    dynamics: bool,
    rtol: float,
    tol: float,
    J_out: FloatArray | None = None,
    H_out: FloatArray | None = None,
) -> Blocks:
    """Every index of one chunk, as arrays with a leading chunk axis (J and H written into
    ``J_out`` and ``H_out`` where given)."""
    J, H = _fill(arm, Q, t, dynamics, J_out, H_out)
    bi = BatchIndices(J, H, rtol=rtol, tol=tol)
    n = arm.n
    out: Blocks = {
        "q": Q,
        "J": J,
        "w": bi.manipulability,
        "smin": bi.min_singular_value,
        "cond": bi.condition_number,
        "singular": bi.singular,
    }
    if dynamics and H is not None:
        out["H"] = H
        out["d"] = bi.dynamic_manipulability
    for k in range(1, f + 1):
        sets = ix.failure_sets(n, k)
        rho = bi.relative(sets)
        out[f"rho{k}"] = rho
        trivial = k > bi.r  # fewer joints left than task rows: every index is 0
        zero = np.broadcast_to(np.float64(0.0), (Q.shape[0], len(sets)))
        out[f"red{k}"] = zero if trivial else bi.reduced(sets)
        if dynamics:
            if trivial:
                for key in ("dl", "dp", "du"):
                    out[f"{key}{k}"] = zero
                # 0 / d: 0, or undefined (nan) where d = 0
                rel0 = np.where(bi.dynamic_manipulability > 0, 0.0, np.nan)[:, None]
                out[f"rdl{k}"] = out[f"rdu{k}"] = np.broadcast_to(rel0, zero.shape)
            else:
                dl = bi.dynamic_locked(sets)
                out[f"dl{k}"] = dl
                out[f"dp{k}"] = bi.dynamic_locked(sets, published=True)
                out[f"rdl{k}"] = bi.relative_dynamic(dl)
                du = bi.dynamic_free(sets)
                out[f"du{k}"] = du
                out[f"rdu{k}"] = bi.relative_dynamic(du)
        if trivial:  # every set is 0 (nan where singular): the first one attains it
            out[f"worst{k}"] = rho[:, 0].copy()
            out[f"wj{k}"] = np.where(bi.singular[:, None], -1, sets[0][None, :])
        else:
            arg = np.argmin(np.where(np.isnan(rho), np.inf, rho), axis=1)
            out[f"worst{k}"] = np.take_along_axis(rho, arg[:, None], axis=1)[:, 0]
            out[f"wj{k}"] = np.where(bi.singular[:, None], -1, sets[arg])
    if L or F:
        Ls, Fs = sorted(L), sorted(F)
        if not F:
            rho = bi.relative([Ls])
            out["sc_rho"] = rho[:, 0]
            out["sc_red"] = bi.reduced([Ls])[:, 0]
            if dynamics:
                out["sc_dl"] = bi.dynamic_locked([Ls])[:, 0]
                out["sc_dp"] = bi.dynamic_locked([Ls], published=True)[:, 0]
                out["sc_rd"] = bi.relative_dynamic(out["sc_dl"])
        elif dynamics and not L:
            out["sc_du"] = bi.dynamic_free([Fs])[:, 0]
            out["sc_rd"] = bi.relative_dynamic(out["sc_du"])
        elif dynamics:
            out["sc_dm"] = bi.dynamic_mixed(Ls, Fs)
            out["sc_dmp"] = bi.dynamic_mixed(Ls, Fs, published=True)
            out["sc_rd"] = bi.relative_dynamic(out["sc_dm"])
    return out


def _build_report(
    arm: Arm,
    t: Task,
    f: int,
    L: tuple[int, ...],
    F: tuple[int, ...],
    dynamics: bool,
    b: Blocks,
    rtol: float,
    tol: float,
) -> BatchReport:
    names = arm.joint_names
    n, m = arm.n, t.m
    sing = b["singular"]
    failures: list[BatchFailureResult] = []
    worst: dict[int, BatchWorstCase] = {}
    for k in range(1, f + 1):
        sets = ix.failure_sets(n, k)
        rho = b[f"rho{k}"]
        fi = (rho == 0.0) & ~sing[:, None]
        for c, S in enumerate(sets):
            failures.append(
                BatchFailureResult(
                    locked=tuple(names[int(i)] for i in S),
                    reduced_manipulability=b[f"red{k}"][:, c],
                    relative_manipulability=rho[:, c],
                    fault_intolerant=fi[:, c],
                    dynamic_locked=b[f"dl{k}"][:, c] if dynamics else None,
                    dynamic_locked_published=b[f"dp{k}"][:, c] if dynamics else None,
                    relative_dynamic=b[f"rdl{k}"][:, c] if dynamics else None,
                )
            )
        if dynamics:
            du = b[f"du{k}"]
            fu = (du == 0.0) & ~sing[:, None]
            for c, S in enumerate(sets):
                failures.append(
                    BatchFailureResult(
                        locked=(),
                        free=tuple(names[int(i)] for i in S),
                        dynamic_free=du[:, c],
                        fault_intolerant=fu[:, c],
                        relative_dynamic=b[f"rdu{k}"][:, c],
                    )
                )
        worst[k] = BatchWorstCase(
            f=k,
            relative_manipulability=b[f"worst{k}"],
            joint_indices=b[f"wj{k}"],
            bound=ix.worst_case_bound(n, m, k),
            joint_names=names,
            all_values=rho,
            sets=sets,
        )
    scenario = None
    if L or F:
        Ln = tuple(names[i] for i in L)
        Fn = tuple(names[i] for i in F)
        if "sc_rho" in b:
            scenario = BatchFailureResult(
                locked=Ln,
                reduced_manipulability=b["sc_red"],
                relative_manipulability=b["sc_rho"],
                fault_intolerant=(b["sc_rho"] == 0.0) & ~sing,
                dynamic_locked=b.get("sc_dl"),
                dynamic_locked_published=b.get("sc_dp"),
                relative_dynamic=b.get("sc_rd"),
            )
        elif "sc_du" in b:
            scenario = BatchFailureResult(
                locked=(),
                free=Fn,
                dynamic_free=b["sc_du"],
                fault_intolerant=(b["sc_du"] == 0.0) & ~sing,
                relative_dynamic=b["sc_rd"],
            )
        elif "sc_dm" in b:
            scenario = BatchFailureResult(
                locked=Ln,
                free=Fn,
                dynamic_mixed=b["sc_dm"],
                dynamic_mixed_published=b["sc_dmp"],
                fault_intolerant=(b["sc_dm"] == 0.0) & ~sing,
                relative_dynamic=b["sc_rd"],
            )
        else:
            scenario = BatchFailureResult(locked=Ln, free=Fn)
    return BatchReport(
        robot=arm.name,
        tip=arm.tip,
        task=t.name,
        task_rows=t.rows,
        joints=names,
        q=b["q"],
        m=m,
        n=n,
        jacobian=b["J"],
        inertia=b.get("H"),
        manipulability=b["w"],
        min_singular_value=b["smin"],
        condition_number=b["cond"],
        dynamic_manipulability=b.get("d"),
        singular=sing,
        failures=tuple(failures),
        worst_case=worst,
        scenario=scenario,
        dynamics_unavailable=None if dynamics else (arm.dynamics_problem or "not requested"),
        tolerances={"singular_rtol": rtol, "intolerant_tol": tol},
    )


def _prepare(
    arm: Arm,
    Q: ArrayLike,
    task: str | Sequence[str] | Task | None,
    failures: int | None,
    locked: Iterable[str | int],
    free: Iterable[str | int],
    dynamics: bool | None,
) -> tuple[FloatArray, Task, int, tuple[int, ...], tuple[int, ...], bool]:
    from ftpin.analysis.analyze import resolve_request

    t, f, L, F, dyn = resolve_request(arm, task, failures, locked, free, dynamics)
    A = arm.check_configuration(Q)
    if A.ndim != 2:
        raise ConfigurationError(f"a batch of configurations has shape (N, {arm.n}); got {A.shape}")
    if A.shape[0] == 0:
        raise ConfigurationError(
            "the batch of configurations is empty (N = 0); give N >= 1 "
            f"rows of {arm.n} joint values"
        )
    return A, t, f, L, F, dyn


def _check_chunk(chunk: int) -> int:
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ConfigurationError(f"chunk must be a positive integer; got {chunk!r}")
    return int(chunk)


def iter_analyze(
    arm: Arm,
    Q: ArrayLike,
    *,
    task: str | Sequence[str] | Task | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float = ix.SINGULAR_RTOL,
    tol: float = ix.INTOLERANT_TOL,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> Iterator[BatchReport]:
    """Analyse a batch chunk by chunk, yielding one :class:`BatchReport` per chunk.

    Memory stays O(chunk) whatever N is (:func:`ftpin.analysis.stats.sample_statistics`
    uses it for 10^6 configurations). Arguments as :func:`analyze_batch`.
    """
    A, t, f, L, F, dyn = _prepare(arm, Q, task, failures, locked, free, dynamics)
    step = _check_chunk(chunk)
    N = A.shape[0]
    with progress_bar(N, desc=f"analyze {arm.name}", progress=progress) as bar:
        for start in range(0, N, step):
            part = A[start : start + step]
            yield _build_report(
                arm,
                t,
                f,
                L,
                F,
                dyn,
                _chunk_blocks(arm, part, t, f, L, F, dyn, rtol, tol),
                rtol,
                tol,
            )
            bar.update(part.shape[0])


def analyze_batch(
    arm: Arm,
    Q: ArrayLike,
    *,
    task: str | Sequence[str] | Task | None = None,
    failures: int | None = None,
    locked: Iterable[str | int] = (),
    free: Iterable[str | int] = (),
    dynamics: bool | None = None,
    rtol: float = ix.SINGULAR_RTOL,
    tol: float = ix.INTOLERANT_TOL,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | None = None,
) -> BatchReport:
    """Analyse ``arm`` at every configuration of ``Q`` (what ``ftpin.analyze`` does for 2-D q).

    Args:
        arm: The arm.
        Q: Configurations ``(N, n)`` [rad | m], N >= 1.
        task, failures, locked, free, dynamics, rtol, tol: As :func:`ftpin.analyze`.
        chunk: Configurations per chunk (working memory of the math).
        progress: Progress bar: ``None`` on a terminal after 1 s, ``False`` never.

    Returns:
        A :class:`BatchReport` (all N rows are kept; for very large N iterate with
        :func:`iter_analyze` or summarise with :func:`ftpin.analysis.stats.sample_statistics`).

    Raises:
        ConfigurationError: Q not ``(N, n)``, N = 0, or a row with NaN/inf (names the row).
        FailureSetError, UnknownJointError, TaskError, DynamicsUnavailableError: As
            :func:`ftpin.analyze`.
    """
    A, t, f, L, F, dyn = _prepare(arm, Q, task, failures, locked, free, dynamics)
    step = _check_chunk(chunk)
    N = A.shape[0]
    acc: Blocks | None = None
    # several chunks: J and H are filled straight into the batch's arrays, not copied there
    J_all = np.empty((N, t.m, arm.n)) if step < N else None
    H_all = np.empty((N, arm.n, arm.n)) if step < N and dyn else None
    with progress_bar(N, desc=f"analyze {arm.name}", progress=progress) as bar:
        for start in range(0, N, step):
            part = A[start : start + step]
            stop = start + part.shape[0]
            blocks = _chunk_blocks(
                arm,
                part,
                t,
                f,
                L,
                F,
                dyn,
                rtol,
                tol,
                None if J_all is None else J_all[start:stop],
                None if H_all is None else H_all[start:stop],
            )
            if step >= N:
                acc = blocks
            else:
                if acc is None:
                    acc = {
                        k: np.broadcast_to(v.flat[0], (N, *v.shape[1:]))
                        if v.size and not any(v.strides)
                        else np.empty((N, *v.shape[1:]), dtype=v.dtype)
                        for k, v in blocks.items()
                        if k not in ("J", "H")
                    }
                    if J_all is not None:
                        acc["J"] = J_all
                    if H_all is not None:
                        acc["H"] = H_all
                for k, v in blocks.items():
                    if k not in ("J", "H") and acc[k].flags.writeable:
                        acc[k][start:stop] = v
            bar.update(part.shape[0])
    if acc is None:  # pragma: no cover - N >= 1 is checked
        raise ConfigurationError("empty batch")
    return _build_report(arm, t, f, L, F, dyn, acc, rtol, tol)
