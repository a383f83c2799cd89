"""Batched index math: every fault-tolerance index of a stack of Jacobians and inertias.

:class:`BatchIndices` computes the intermediate quantities (extreme singular values,
null-space projector, Cholesky factor of H, ...) once for N configurations and shares them
among every index asked for (docs/theory.md §2, §3):

* Every index is computed batched, with no per-configuration SVD:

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
    d^l_L = w_L / det(H_AA), det(H_AA) = det H det((H^-1)_LL) (physical, docs/theory.md
    §3 and §8), and the dissertation's published w_L det(H_LL) / det H (Jacobi's identity
    for minors of H^-1);
    other locked sets w(J_A) w(Q^T X), J_A^T = Q R, X = (H_AA)^-1 by a Schur downdate of
    H^-1 (published: X = (H^-1)_AA), as in docs/theory.md §3 (the wedge of J_A X itself
    would lose eps cond(J_A) cond(X)).
  Relative manipulabilities at or below 3e-3 (other than the r = 1 null vector's) are
  recomputed as w(N[S, :]) (4.33) from the Householder null space, as :mod:`ftpin.indices`
  does: a projector minor has an absolute round-off of about eps, so its square root keeps a
  relative error of about eps / (2 rho^2), 1e-11 at rho = 3e-3 (and 9e-9 at 1e-4, where
  this threshold was before).

* The rank rule (docs/theory.md §3): the single-configuration functions report a reduced
  manipulability or a dynamic index as 0 when its kinematic matrix K is numerically rank
  deficient (sigma_min(K) <= rtol sigma_max(K); K = J_A for locked sets, J_A - J_F (H_FF)^-1
  H_FA for free-swinging ones), which the batched formulas do not see. The batch proves K of
  full rank where it keeps its own value: for locked sets by rho_S > max(3e-3, 10 rtol
  cond(J)) (then cond(J_A) <= cond(J) / rho_S < 0.1 / rtol); for free-swinging sets by the
  extreme eigenvalues of K K^T (lambda_min > (10 rtol)^2 lambda_max, or the cheaper tr(K
  K^T)^m < (m-1)^(m-1) (0.1 / rtol)^2 det(K K^T)); for r = 1 and one free joint (K square)
  first from the batched |det K| = w |(H n)_i| / H_ii and ||K||_F without forming K, which
  also proves the structural zeros (||K n_A|| = ||J n - J_i (H n)_i / H_ii|| tiny,
  :meth:`BatchIndices._free_square_bounds`). Every other entry is recomputed by the function
  of :mod:`ftpin.indices` itself (once per failure set, stacked over the rows), after a QR
  factorisation of K^T whose pivots prove structural zeros without it: free-swinging entries
  with rho_F(J H^-1) <= 3e-3 (their projector minors lose digits there) or, for r = 1, with
  a component (H n)_i that cancels to 1e-4 of sum_j |H_ij n_j|; locked entries with rho_S
  below the bound above; and every entry down to 0, since below the batched formulas'
  round-off (|n_i| <= 1e-12, projector minors <= 1e-7) a full-rank K can still have a tiny
  wedge (a Baxter wrist swinging free, task orientation: d^u_F / d = 2.8e-8, not 0).
  Relative manipulabilities at or below ``tol`` (:data:`ftpin.indices.INTOLERANT_TOL`) are
  0, as in :mod:`ftpin.indices`.

* Reference rows. Rows with cond(J) above :data:`HARD_CONDITION` (or ``0.5 / rtol``), or
  with an inertia of condition above 1e8, take singular values (and the singularity
  decision sigma_min <= rtol sigma_max, :data:`ftpin.indices.SINGULAR_RTOL`), the null
  space (Householder QR) and their dynamic indices from :mod:`ftpin.indices`.

Precision. Given the same J and H, every index agrees with :mod:`ftpin.indices` to 1e-10
relative, with the same zeros: measured worst 1.4e-11 (SO-101, tasks planar, position,
vx,vy, orientation, wz,vx, 300 random configurations each, f <= 2; Panda spatial,
position, orientation; ``tests/test_dynamic_rank.py``, ``tests/test_batch_indices.py``).
What is left is the round-off of each side, about eps cond(K) for the entries near fault
intolerance (those are computed by the same functions on both sides). ``ftpin.analyze`` on
a batch and at one configuration can differ more, because Pinocchio's batched and single
fills of J and H differ by round-off (1e-16 absolute), which an index with a badly
conditioned K amplifies: up to 1.1e-8 relative on SO-101 (task planar, shoulder_pan and
wrist_roll locked, w_S = 1.4e-15 with cond(J_A) = 8.7e7, just inside the rank rule), the
sensitivity of that index to its input, not a difference of the formulas.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin.analysis.batch_linalg import (
    cholesky_bl,
    det_small,
    extreme_eigenvalues_bl,
    forward_solve,
    forward_solve_bl,
    wedge,
)
from ftpin.errors import ConfigurationError, DynamicsUnavailableError, MatrixError

__all__ = ["HARD_CONDITION", "BatchIndices"]

FloatArray = NDArray[np.float64]

HARD_CONDITION: float = 1e3
"""Rows with cond(J) above this are recomputed with :mod:`ftpin.indices` (SVD/QR)."""

_H_HARD_CONDITION = 1e8
_DYN_HARD_CONDITION = 1e4  # cond(J) above which dynamic indices use the reference
_GREY_HI = 3e-3  # locked sets: rho in [0, this] -> reference functions (digits, rank rule)
_GREY_HI_FREE = 3e-3  # free sets: rho_F(J H^-1) in [0, this] -> reference functions
_GREY_EXACT_PER_COND = 3e-6  # r = 1, one locked joint: rho <= this x cond(J) -> reference
_GREY_LO = 1e-7  # round-off floor of sqrt(det P[S, S]) when P = I - Z^T Z (cancellation)
_GREY_LO_EXACT = 1e-12  # floor of |n_i| and |(H n)_i| / |H n| (no cancellation)
_CANCEL = 1e-4  # r = 1 free sets: |(H n)_i| at most this x sum_j |H_ij n_j| -> reference
_PIVOT_MARGIN = 1e-3  # QR pivot ratio below this x rtol: rank deficient without an SVD


def _amgm(m: int) -> float:
    """(m-1)^((m-1)/2): for a square m x m matrix K, sigma_min / sigma_max >=
    |det K| (m-1)^((m-1)/2) / ||K||_F^m.

    sigma_min = |det K| / prod_{j<m} sigma_j, and by the inequality of the arithmetic and
    geometric means prod_{j<m} sigma_j^2 <= (||K||_F^2 / (m-1))^(m-1); sigma_max <= ||K||_F.
    """
    return float(max(m - 1, 1)) ** ((m - 1) / 2)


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
        MatrixError: Some J has NaN or infinite entries (names the row).
        DynamicsUnavailableError: Some H is not finite or not positive definite (names the
            row), or a dynamic index overflows float64.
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
        rows = np.all(np.isfinite(self.J), axis=(1, 2))
        if not np.all(rows):
            raise MatrixError(
                f"Jacobian of configuration row {int(np.nonzero(~rows)[0][0])} has NaN or "
                "infinite entries: a length of the URDF is too large for float64 arithmetic"
            )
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
        lmin, lmax, done = extreme_eigenvalues_bl(Gt)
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
        Lt = cholesky_bl(Gt)
        smin = np.sqrt(lmin)
        self.min_singular_value = smin
        self.condition_number = np.sqrt(lmax) / smin
        self.manipulability = np.prod(np.diagonal(Lt, axis1=0, axis2=1), axis=-1)
        self.singular = np.zeros(N, dtype=bool)
        P: FloatArray | None = None
        if self.r == 1:  # the unit null vector (4.30) is all that is needed
            Zt = forward_solve_bl(Lt, Jt)  # (m, n, N): L^-1 J, rows orthonormal ~ eps cond^2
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
            Z = np.moveaxis(forward_solve_bl(Lt, Jt), -1, 0)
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

        There the single-configuration functions decide 0 by the rank of the reduced
        Jacobian J_A (sigma_min <= rtol sigma_max), which the batched formulas do not see;
        below their round-off floor too, where a full-rank J_A has a tiny but exact wedge.
        Elsewhere J_A is of full rank: sigma_i(J_A) <= sigma_i(J) (columns removed) and
        w(J_A) = rho w(J) give cond(J_A) <= cond(J) / rho, below 0.1 / rtol when rho is
        above 10 rtol cond(J) (so the threshold is ``max(hi, 10 rtol cond(J))`` per row).

        For r = 1 and one locked joint, rho = |n_i| from the batched unit null vector has no
        cancellation: ``hi`` (which bounds the digits lost by projector minors) is replaced
        by :data:`_GREY_EXACT_PER_COND` cond(J) on the rows that are not hard. Above it the
        reference functions themselves (an SVD of J_A, relative error about
        eps cond(J_A) <= eps cond(J) / rho <= 7e-11) and the batch agree to 1e-10, the
        bound that ``hi`` = 3e-3 gives at cond(J) = 1e3 (measured worst 2.3e-11, Panda,
        spatial task, 10 000 configurations).
        """
        cond = self.condition_number
        if f == 1 and self.null_vector is not None:
            hi_row = np.where(self.hard, hi, np.minimum(hi, _GREY_EXACT_PER_COND * cond))
        else:
            hi_row = np.full(self.N, hi)
        thr = np.maximum(hi_row, 10.0 * self.rtol * cond)[:, None]
        with np.errstate(invalid="ignore"):
            return ~(raw > thr) & ~self.singular[:, None]

    def _cut(self, raw: FloatArray, f: int) -> FloatArray:
        """The raw relative index with round-off (below the floor) and nan set to 0."""
        with np.errstate(invalid="ignore"):
            return np.where(raw > self._floor(f), raw, 0.0)

    def relative(self, sets: Iterable[Sequence[int]] | NDArray[np.intp]) -> FloatArray:
        """rho_S (4.4, 4.34) for every set of locked joints, ``(N, len(sets))``.

        0 for ``|S| > r``, ``nan`` on singular rows, 0 where rho_S <= tol.
        """
        S = _sets_array(sets)
        if S.shape[1] == 0:
            return np.where(self.singular[:, None], np.nan, np.ones((self.N, len(S))))
        if S.shape[1] > self.r:
            return np.where(self.singular[:, None], np.nan, np.zeros((self.N, len(S))))
        rho = self._raw_relative(S)
        if not (S.shape[1] == 1 and self.null_vector is not None):
            self._patch_relative(rho, S)
        with np.errstate(invalid="ignore"):
            return np.where(rho <= self.tol, 0.0, rho)

    def _patch_relative(self, rho: FloatArray, S: NDArray[np.intp]) -> None:
        """Recompute, in place, the entries of rho within ``_GREY_HI`` of 0 as
        :func:`ftpin.indices.relative_manipulabilities` does: w(N[S, :]) (4.33) = |det R| of a
        Householder QR of N[S, :]^T, from the Householder null-space basis. The projector
        minors (4.34) have an absolute round-off of about eps, so their square root keeps
        only half of the digits of a small rho."""
        grey = self._grey(rho, S.shape[1])
        if not np.any(grey):
            return
        rows, sets = np.nonzero(grey)
        keep = np.unique(rows)
        N = ix.null_space(self.J[keep], self.rtol)[np.searchsorted(keep, rows)]  # (E, n, r)
        sub = N[np.arange(len(rows))[:, None], S[sets], :]  # (E, f, r): rows S of N
        rho[rows, sets] = np.minimum(wedge(sub, 0.0), 1.0)  # QR of N[S, :]^T: prod |R_ii|

    def reduced(self, sets: Iterable[Sequence[int]] | NDArray[np.intp]) -> FloatArray:
        """Reduced manipulability w_S = rho_S w (4.3, 4.4), ``(N, len(sets))``; 0 if singular.

        Entries with rho_S at or below max(3e-3, 10 rtol cond(J)) (and rows with
        ill-conditioned J) come from :func:`ftpin.indices.reduced_manipulability`.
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

    def _kinematic_matrix(self, rows: NDArray[np.intp], s: Sequence[int], free: bool) -> FloatArray:
        """K of docs/theory.md §3 on ``rows`` for the failed joints ``s``: J_A when they are
        locked, J_A - J_F (H_FF)^-1 H_FA when they swing free (as :mod:`ftpin.indices`)."""
        F = [int(j) for j in s]
        A = [j for j in range(self.n) if j not in F]
        J = self.J[rows]
        JA = J[:, :, A]
        if not free:
            return JA
        H = self._require_h()
        if len(F) == 1:  # G = H_FA / H_FF, a row
            h = H[rows, F[0], :]
            g = h[:, A] / h[:, F[0], None]
            return JA - J[:, :, F[0], None] * g[:, None, :]
        HF = H[rows][:, F, :]
        G = np.linalg.solve(HF[:, :, F], HF[:, :, A])
        return JA - J[:, :, F] @ G

    def _reference_stacked(
        self, kind: str, take: NDArray[np.bool_], S: NDArray[np.intp]
    ) -> FloatArray:
        """What :func:`ftpin.indices.dynamic_locked` (``kind="locked"``),
        ``dynamic_locked_published`` (``"published"``), ``dynamic_free`` (``"free"``) or
        ``reduced_manipulability`` (``"reduced"``) compute -- the same functions, called once
        per failure set on the rows where ``take`` ``(N, C)`` asks for that set; returns the
        values in the order of ``out[take]``.

        Their rank rule is on K (:meth:`_kinematic_matrix`): where the pivots of the QR
        factorisation K^T = Q R have a ratio far below rtol, sigma_min(K) <= min |R_ii| and
        max |R_ii| <= sigma_max(K) prove the 0 without the functions (structural zeros).
        Free-swinging entries with r = 1 skip that QR: :meth:`_free_square_bounds` has
        proven their structural zeros already, and nearly all that are left are nonzero."""
        fns = {
            "reduced": lambda J, H, s: ix.reduced_manipulability(J, s, rtol=self.rtol),
            "locked": lambda J, H, s: ix.dynamic_locked(J, H, s, rtol=self.rtol),
            "published": lambda J, H, s: ix.dynamic_locked_published(J, H, s, rtol=self.rtol),
            "free": lambda J, H, s: ix.dynamic_free(J, H, s, rtol=self.rtol),
        }
        fn = fns[kind]
        rows, cols = np.nonzero(take)  # row-major: the order of out[take]
        vals = np.zeros(len(rows))
        if self.n - S.shape[1] < self.m:
            return vals
        for c in np.unique(cols):
            at = np.nonzero(cols == c)[0]
            r = rows[at]
            s = tuple(int(j) for j in S[c])
            if kind == "free" and self.null_vector is not None:
                # r = 1: the structural zeros were proven by _free_square_bounds
                live = np.ones(len(r), dtype=bool)
            else:
                with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                    K = self._kinematic_matrix(r, s, kind == "free")
                    R = np.linalg.qr(np.swapaxes(np.nan_to_num(K), 1, 2), mode="r")
                piv = np.abs(np.diagonal(R, axis1=1, axis2=2))
                live = ~(piv.min(axis=1) <= _PIVOT_MARGIN * self.rtol * piv.max(axis=1))
            if np.any(live):
                H = None if self.H is None else self.H[r[live]]
                vals[at[live]] = fn(self.J[r[live]], H, s)
        return vals

    # ------------------------------------------------------------------ dynamics
    def _dynamics(self) -> None:
        H = self.H
        if H is None:  # pragma: no cover - called only with H
            return
        N, n = self.N, self.n
        if H.shape != (N, n, n):
            raise ConfigurationError(f"H must have shape ({N}, {n}, {n}); got {H.shape}")
        Ht = np.ascontiguousarray(np.moveaxis(H, 0, -1))  # (n, n, N)
        Lht = cholesky_bl(Ht)
        dgt = np.diagonal(Lht, axis1=0, axis2=1)  # (N, n)
        finite = np.all(np.isfinite(H), axis=(1, 2))
        if not np.all(finite):
            bad = int(np.nonzero(~finite)[0][0])
            raise DynamicsUnavailableError(
                f"inertia matrix of configuration row {bad} has NaN or infinite entries: a "
                "mass or inertia of the URDF is too large for float64 arithmetic"
            )
        pd = np.all(np.isfinite(dgt), axis=1)
        if not np.all(pd):
            bad = int(np.nonzero(~pd)[0][0])
            raise DynamicsUnavailableError(
                f"inertia matrix of configuration row {bad} is not positive definite: some "
                "link has zero or negative mass or a non-physical inertia tensor"
            )
        dg = dgt
        with np.errstate(over="ignore", under="ignore"):
            self.det_inertia = np.prod(dg, axis=1) ** 2
        # det H out of float64's range (huge or tiny masses, many joints): those rows take
        # the reference functions, which solve with H instead of dividing by det H
        scale_bad = ~(np.isfinite(self.det_inertia) & (self.det_inertia > 0))
        Linv_t = forward_solve_bl(Lht, np.eye(n)[:, :, None])  # (n, n, N)
        self._Linv_t = Linv_t
        self._Hinv: FloatArray | None = None
        self.inertia_inverse_diagonal = np.einsum("kin,kin->ni", Linv_t, Linv_t)
        # The kinematic quantities of every row are exact enough for the dynamic formulas
        # (SVD/QR on the hard rows); the dynamic formulas themselves (Cholesky factors of H,
        # projectors of H N) lose digits with cond(J) above 1e4 or cond(H) above 1e8, and
        # divide by det H: those rows take ftpin.indices for every dynamic index.
        self.hard_dyn = (
            (self.condition_number > _DYN_HARD_CONDITION)
            | ((dg.max(axis=1) / dg.min(axis=1)) ** 2 > _H_HARD_CONDITION)
            | scale_bad
        )
        r = self.r
        ok = ~self.singular
        # K = H N spans null(J H^-1); d = w(J) w(N^T H) / det H (4.9).
        if r == 1 and self.null_vector is not None:
            nv = np.where(ok[:, None], self.null_vector, 0.0)
            K = np.einsum("nij,nj->ni", H, nv)
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                knorm = np.sqrt(np.einsum("ni,ni->n", K, K))
                d = self.manipulability * knorm / self.det_inertia
                self._free_unit = K / knorm[:, None]  # unit null vector of J H^-1
            self._dyn_projector: FloatArray | None = None
        elif r > 0:
            d = np.zeros(N)
            self._dyn_projector = np.full((N, n, n), np.nan)
            if np.any(ok):
                try:
                    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                        _, V = np.linalg.eigh(self.projector[ok])
                        K = H[ok] @ V[:, :, n - r :]
                        KtK = np.swapaxes(K, 1, 2) @ K
                        Lk = np.linalg.cholesky(KtK)
                        wk = np.prod(np.diagonal(Lk, axis1=1, axis2=2), axis=1)
                        Y = forward_solve(Lk, np.swapaxes(K, 1, 2))  # Lk^-1 K^T
                        self._dyn_projector[ok] = np.swapaxes(Y, 1, 2) @ Y
                        d[ok] = self.manipulability[ok] * wk / self.det_inertia[ok]
                except np.linalg.LinAlgError:  # K^T K overflowed: the reference for these
                    self.hard_dyn = self.hard_dyn | ok
        else:
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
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

        Computed as d rho_F(J H^-1) from null(J H^-1) = H null(J) (4.20); 0 for ``|F| > r`` and on
        singular rows. Entries whose kinematic matrix K = J_A - J_F (H_FF)^-1 H_FA
        (docs/theory.md §3) is not proven of full rank, and entries whose batched value has
        lost digits (a projector minor with rho_F(J H^-1) <= 3e-3; for r = 1, a component
        (H n)_i that cancels to 1e-3 of ``sum_j |H_ij n_j|``), come from
        :func:`ftpin.indices.dynamic_free`.
        """
        H = self._require_h()
        S = _sets_array(sets)
        f = S.shape[1]
        if f == 0:
            return np.repeat(self.dynamic_manipulability[:, None], len(S), axis=1)
        if f > self.r:
            return np.zeros((self.N, len(S)))
        nv = self.null_vector
        square = f == 1 and self._dyn_projector is None and nv is not None
        if square and nv is not None:
            raw = np.abs(self._free_unit[:, S[:, 0]])
            with np.errstate(invalid="ignore", divide="ignore"):
                Hn = np.abs(np.einsum("nij,nj->ni", H, nv))
                scale = np.einsum("nij,nj->ni", np.abs(H), np.abs(nv))
                digits = ~(Hn[:, S[:, 0]] > _CANCEL * scale[:, S[:, 0]])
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
            digits = ~(np.nan_to_num(raw) > _GREY_HI_FREE)
        raw = np.nan_to_num(raw)
        out = np.where(raw > floor, raw, 0.0) * self.dynamic_manipulability[:, None]
        out[self.singular] = 0.0
        grey = digits & ~self.singular[:, None]
        need = ~grey & ~self.singular[:, None] & ~self.hard_dyn[:, None]
        if square:  # K square: bounds from |det K| and ||K||_F, no K built
            full, zero = self._free_square_bounds(S[:, 0], Hn, scale)
            zero &= ~self.singular[:, None] & ~self.hard_dyn[:, None]
            out[zero] = 0.0
            grey &= ~zero
            need &= ~full
        grey |= need & ~self._free_rank_proven(S, need)
        self._patch(out, S, grey, self.hard_dyn, "free")
        return out

    def _free_square_bounds(
        self, F: NDArray[np.intp], Hn: FloatArray, scale: FloatArray
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """For r = 1 and one free joint i (K = J_A - J_i H_iA / H_ii square, m x m): the
        entries ``(N, len(F))`` whose K is proven of full rank, and those proven rank
        deficient, by the rule of :mod:`ftpin.indices` (sigma_min(K) > rtol sigma_max(K)),
        without building K (docs/theory.md §3, rank rule).

        With the unit null vector n of J, K n_A = J n - J_i (H n)_i / H_ii for any n, and
        d^u_F = |det K| det((H^-1)_AA) = |det K| H_ii / det H (Jacobi) gives
        |det K| = w |(H n)_i| / H_ii. ||K||_F^2 = ||J||_F^2 - 2 g . (J^T J)[:, i] +
        ||J_i||^2 ||g||^2 with g = H_i,: / H_ii (the K with a zero column i). Then

        * full rank where |det K| (m-1)^((m-1)/2) > 20 rtol ||K||_F^m: sigma_min / sigma_max
          >= that bound (:func:`_amgm`; a margin of 2 over the cheap test of
          :meth:`_free_rank_proven`, for the relative error of the batched |det K|, at most
          about 1e-3 where (H n)_i does not cancel);
        * rank deficient where sigma_min <= ||K n_A|| / ||n_A|| is at most
          1e-3 rtol ||K||_F / sqrt(m) <= 1e-3 rtol sigma_max (a structural zero, such as a
          last joint about the tool axis), with every round-off allowed for (of J n,
          (H n)_i, ||K||_F^2, and of the K that :mod:`ftpin.indices` forms).
        """
        H, J, m = self._require_h(), self.J, self.m
        nv = self.null_vector
        if nv is None:  # pragma: no cover - called for r = 1 only
            raise AssertionError("internal: no null vector")
        c = 64.0 * np.finfo(float).eps
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            JtJ_all = np.swapaxes(J, 1, 2) @ J  # (N, n, n)
            col2_all = np.diagonal(JtJ_all, axis1=1, axis2=2)  # ||J_i||^2
            tr = col2_all.sum(axis=1)[:, None]  # ||J||_F^2
            hd_all = np.diagonal(H, axis1=1, axis2=2)
            gj = np.einsum("nij,nij->ni", H, JtJ_all) / hd_all  # g . (J^T J)[:, i]
            g2_all = np.einsum("nij,nij->ni", H, H) / hd_all**2  # ||g||^2
            hd, col2, g2 = hd_all[:, F], col2_all[:, F], g2_all[:, F]
            kf2 = tr - 2.0 * gj[:, F] + col2 * g2
            # round-off of the three terms: sum_k |g_k| |J_k . J_i| <= ||g|| ||J_i|| ||J||_F
            err = c * (np.sqrt(tr) + np.sqrt(col2 * g2)) ** 2
            kf_hi = np.sqrt(kf2 + err)
            kf_lo = np.sqrt(np.maximum(kf2 - err, 0.0))
            det = self.manipulability[:, None] * Hn[:, F] / hd
            full = det * _amgm(m) > 20.0 * self.rtol * kf_hi**m
            # sigma_min(K) from K n_A, with round-off of J n, (H n)_i and of K itself
            jnorm = np.sqrt(tr)
            cnorm = np.sqrt(col2)
            Jn = np.linalg.norm(np.einsum("nij,nj->ni", J, nv), axis=1)
            kn = (Jn[:, None] + c * jnorm) + cnorm * (Hn[:, F] + c * scale[:, F]) / hd
            nn = np.einsum("ni,ni->n", nv, nv)[:, None] - nv[:, F] ** 2
            na = np.sqrt(np.maximum(nn - c, 0.0))
            e = c * (jnorm + cnorm * np.sqrt(g2))  # ||K_fl - K|| in ftpin.indices
            smin_hi = kn / na + 2.0 * e
            smax_lo = kf_lo / np.sqrt(m) - 2.0 * e
            zero = (na > 0.1) & (smax_lo > 0) & (smin_hi <= _PIVOT_MARGIN * self.rtol * smax_lo)
        return full & np.isfinite(det), zero

    def _free_rank_proven(self, S: NDArray[np.intp], need: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """Free-swinging sets whose kinematic matrix K = J_A - J_F (H_FF)^-1 H_FA
        (docs/theory.md §3) is proven of full rank by the rule of :mod:`ftpin.indices`
        (sigma_min(K) > rtol sigma_max(K)), ``(N, len(S))``, decided where ``need`` asks.

        The batched value d rho_F(J H^-1) does not see that rule. The extreme eigenvalues of
        K K^T (:func:`~ftpin.analysis.batch_linalg.extreme_eigenvalues_bl`, absolute error
        about eps lambda_max) prove it where lambda_min > (10 rtol)^2 lambda_max: a margin
        of 10 in sigma_min / sigma_max, far above that error.
        """
        m = self.m
        rows, cols = np.nonzero(need)
        out = np.zeros(need.shape, dtype=bool)
        if len(rows) == 0:
            return out
        H, J = self._require_h(), self.J
        F = S[cols]  # (E, f)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            # K with a zero column at each free joint: J - J_F (H_FF)^-1 H_F,: (column j of F
            # is J_j - J_j = 0), so K K^T is that of J_A - J_F (H_FF)^-1 H_FA, for all at once
            HF = H[rows[:, None], F, :]  # (E, f, n)
            G = np.linalg.solve(H[rows[:, None, None], F[:, :, None], F[:, None, :]], HF)
            JF = np.swapaxes(J[rows[:, None], :, F], 1, 2)  # (E, m, f)
            K = J[rows] - JF @ G
            Gt = np.ascontiguousarray(np.moveaxis(K @ np.swapaxes(K, 1, 2), 0, -1))
            # first cond(K)^2 <= tr^m / ((m-1)^(m-1) det) (:func:`_amgm`; det from a Cholesky
            # factor, relative error ~ eps cond(K)^2 <= 2 % where it proves); the rest
            # from the extreme eigenvalues
            det = np.prod(np.diagonal(cholesky_bl(Gt), axis1=0, axis2=1), axis=-1) ** 2
            tr = np.einsum("iin->n", Gt)
            ok = tr**m < (0.1 / self.rtol) ** 2 * _amgm(m) ** 2 * det
            if not np.all(ok):
                lmin, lmax, done = extreme_eigenvalues_bl(Gt[:, :, ~ok])
                ok[~ok] = done & (lmin > (10.0 * self.rtol) ** 2 * lmax) & (lmax > 0)
            out[rows, cols] = ok
        return out

    def dynamic_locked(
        self, sets: Iterable[Sequence[int]] | NDArray[np.intp], *, published: bool = False
    ) -> FloatArray:
        """Locked-joint dynamic index per set, ``(N, len(sets))``.

        Physical (default): d^l_L = w(J_A (H_AA)^-1) (docs/theory.md §3 and §8);
        ``published=True``: the dissertation's w(J_A (H^-1)_AA) (4.10). 0 where J_A has fewer
        than m columns and on singular rows. Entries with rho_L at or below
        max(3e-3, 10 rtol cond(J)) come from :mod:`ftpin.indices` (where J_A may be rank
        deficient by its rule, docs/theory.md §3, or the batched value has lost digits).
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
                    out[:, c] = wS[:, c] * det_small(H[:, s_l][:, :, s_l]) / self.det_inertia
                else:  # f >= 2 here: f = 1 with a square J_A is the vectorised case above
                    dI = det_small(self.inertia_inverse[:, s_l][:, :, s_l])
                    out[:, c] = wS[:, c] / (self.det_inertia * dI)
            else:
                A = [j for j in range(n) if j not in s_l]
                Hinv = self.inertia_inverse
                X = Hinv[:, A][:, :, A]
                if not published:  # (H_AA)^-1 by a Schur downdate of H^-1
                    X = X - Hinv[:, A][:, :, s_l] @ np.linalg.solve(
                        Hinv[:, s_l][:, :, s_l], Hinv[:, s_l][:, :, A]
                    )
                # w(J_A X) = w(J_A) w(Q^T X), J_A^T = Q R: the rank is that of J_A (decided
                # by rho, :meth:`_grey`), and neither factor loses eps cond(J_A) cond(X)
                Qa, Ra = np.linalg.qr(np.swapaxes(self.J[:, :, A], 1, 2))
                wA = np.prod(np.abs(np.diagonal(Ra, axis1=1, axis2=2)), axis=1)
                val = wA * wedge(np.swapaxes(X @ Qa, 1, 2), 0.0)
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
        """values / d, ``nan`` where d = 0 (docs/theory.md §3); ``values``: ``(N,)``, ``(N, k)``."""
        d = self.dynamic_manipulability
        dd = d if values.ndim == 1 else d[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(dd > 0, values / np.where(dd > 0, dd, 1.0), np.nan)
