"""Kinematic and dynamic fault-tolerance indices, in pure numpy.

Every function takes stacks of matrices: ``J`` has shape ``(..., m, n)`` (m task rows,
n joints) and ``H`` shape ``(..., n, n)``; the leading axes broadcast and are kept in the
result. Joints are 0-based column indices. Equation numbers refer to the dissertation
and to ``docs/theory.md``.

Tolerances (both can be overridden per call):

* :data:`SINGULAR_RTOL` -- a matrix of full row rank m is treated as *singular* when its
  smallest singular value is at most ``SINGULAR_RTOL`` times its largest. Its manipulability
  is then reported as exactly 0, its condition number as ``inf`` and its relative
  manipulabilities as ``nan`` (undefined, docs/theory.md §2), never as numbers made of round-off.
  A dynamic index w(K X) (docs/theory.md §3) is exactly 0 when its kinematic matrix K (J
  without the locked columns; J_A - J_F H_FF^-1 H_FA with free-swinging joints) is singular
  by this rule, and never because of the singular values of K X: rank(K X) = rank(K), and X
  (an inverse inertia) spreads the singular values of K X over many orders of magnitude.
* :data:`INTOLERANT_TOL` -- a relative manipulability at most ``INTOLERANT_TOL`` is reported
  as exactly 0 (the failure is fault-intolerant). The relative manipulabilities are computed
  from an orthonormal null-space basis (Householder QR) as w(N[S, :]) (4.33), so their
  absolute round-off is about ``eps cond(J)`` (``2e-8`` at worst); ``1e-6`` leaves a wide
  margin.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations
from math import comb, sqrt

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import float_array
from ftpin.errors import (
    ConfigurationError,
    DynamicsUnavailableError,
    FailureSetError,
    MatrixError,
)
from ftpin.limits import MAX_FAILURE_SETS, limit_error

__all__ = [
    "INTOLERANT_TOL",
    "SINGULAR_RTOL",
    "WorstCase",
    "check_disjoint",
    "check_failure_count",
    "check_joint_set",
    "condition_number",
    "count_failure_sets",
    "dynamic_free",
    "dynamic_locked",
    "dynamic_locked_published",
    "dynamic_manipulability",
    "dynamic_mixed",
    "dynamic_mixed_published",
    "failure_sets",
    "is_singular",
    "manipulability",
    "min_singular_value",
    "null_projector",
    "null_space",
    "reduced_manipulability",
    "relative_dynamic_index",
    "relative_manipulabilities",
    "relative_manipulability",
    "singular_values",
    "worst_case",
    "worst_case_bound",
]

SINGULAR_RTOL: float = 1e-8
"""Relative rank tolerance: singular when sigma_min <= SINGULAR_RTOL * sigma_max."""

INTOLERANT_TOL: float = 1e-6
"""Relative manipulabilities at or below this are reported as exactly 0 (fault-intolerant)."""

FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------- helpers
def _as_stack(J: ArrayLike, name: str = "J") -> FloatArray:
    A = float_array(J, name, error=MatrixError)
    if A.ndim < 2:
        raise MatrixError(f"{name} must have shape (..., m, n); got shape {A.shape}")
    if A.shape[-1] == 0 or A.shape[-2] == 0:
        raise MatrixError(f"{name} must have at least one row and one column; got {A.shape}")
    if not np.all(np.isfinite(A)):
        raise MatrixError(f"{name} contains NaN or infinite entries")
    return A


def _as_inertia(H: ArrayLike, n: int) -> FloatArray:
    A = np.asarray(H, dtype=float)
    if A.ndim < 2 or A.shape[-2:] != (n, n):
        raise MatrixError(f"H must have shape (..., {n}, {n}) to match J; got {A.shape}")
    if not np.all(np.isfinite(A)):
        raise DynamicsUnavailableError("inertia matrix H contains NaN or infinite entries")
    A = 0.5 * (A + np.swapaxes(A, -1, -2))
    try:
        np.linalg.cholesky(A)
    except np.linalg.LinAlgError:
        raise DynamicsUnavailableError(
            "inertia matrix H is not positive definite: some link has zero or negative mass "
            "or a non-physical inertia tensor; dynamic indices are undefined"
        ) from None
    return A


def _label(j: int, names: Sequence[str] | None) -> str:
    return names[j] if names is not None and 0 <= j < len(names) else str(j)


def check_failure_count(f: object, n: int) -> int:
    """The number of simultaneous failures ``f``, checked to be an integer in 1..n.

    The one check of a failure count: :func:`failure_sets`, the analysis request and the
    viewer call it, so the rule and its message are the same everywhere.

    Raises:
        FailureSetError: ``f`` is not an integer (``bool`` is not one) or not in 1..n.
    """
    if isinstance(f, bool) or not isinstance(f, (int, np.integer)):
        raise FailureSetError(f"failures must be an integer in 1..{n}; got {f!r}")
    if not 1 <= int(f) <= n:
        raise FailureSetError(f"failures must be in 1..{n} (the arm has {n} joints); got {f}")
    return int(f)


def check_joint_set(
    S: Iterable[int] | int,
    n: int,
    what: str = "failed",
    names: Sequence[str] | None = None,
) -> tuple[int, ...]:
    """Column indices of a set of joints, checked: integers in 0..n-1, none twice.

    Args:
        S: Column indices (or one index).
        n: Number of joints.
        what: What the joints are, for the message (``"locked"``, ``"free"``, ...).
        names: Joint names, to name a repeated joint in the message (default: its index).

    Returns:
        The indices, in the order given.

    Raises:
        FailureSetError: A non-integer, an index out of range, or a joint named twice.
    """
    if isinstance(S, (int, np.integer)):
        S = (int(S),)
    out: list[int] = []
    for s in S:
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)):
            raise FailureSetError(f"{what} joints must be integer column indices; got {s!r}")
        if not 0 <= int(s) < n:
            raise FailureSetError(f"{what} joint index {int(s)} out of range 0..{n - 1}")
        out.append(int(s))
    seen: set[int] = set()
    for j in out:
        if j in seen:
            listed = [_label(i, names) for i in out] if names is not None else out
            raise FailureSetError(
                f"the {what} joints repeat a joint: {_label(j, names)} is named twice in {listed}"
            )
        seen.add(j)
    return tuple(out)


def check_disjoint(
    locked: Iterable[int], free: Iterable[int], names: Sequence[str] | None = None
) -> None:
    """Check that no joint is both locked and free-swinging (the one check of that rule).

    Args:
        locked: Column indices of the locked joints.
        free: Column indices of the free-swinging joints.
        names: Joint names, to name the joints at fault (default: their indices).

    Raises:
        FailureSetError: Some joint is in both sets (names them).
    """
    both = sorted(set(int(j) for j in locked) & set(int(j) for j in free))
    if both:
        raise FailureSetError(
            f"joint(s) {', '.join(_label(j, names) for j in both)} are both locked and free; "
            "a failed joint is one or the other"
        )


def _joint_set(S: Iterable[int] | int, n: int, what: str = "failed") -> tuple[int, ...]:
    return tuple(sorted(check_joint_set(S, n, what)))


def _complement(n: int, *sets: Sequence[int]) -> tuple[int, ...]:
    removed = set().union(*map(set, sets))
    return tuple(i for i in range(n) if i not in removed)


def _wedge(M: FloatArray, rtol: float) -> FloatArray:
    """w(M) = sqrt(det(M M^T)) for (..., m, k); 0 if k < m or M is numerically rank deficient."""
    m, k = M.shape[-2:]
    if k < m:
        return np.zeros(M.shape[:-2])
    if not np.all(np.isfinite(M)):
        raise DynamicsUnavailableError(
            "J H^-1 overflows float64 (NaN or infinite entries): the arm's masses or inertias "
            "are too small or too large for its dynamic indices; check the URDF's <inertial>"
        )
    s = np.linalg.svd(M, compute_uv=False)
    with np.errstate(over="ignore"):
        w = np.prod(s, axis=-1)
    if np.any(np.isinf(w)):
        raise DynamicsUnavailableError(
            "an index overflows float64 (its value is above 1.8e308): the arm's masses, "
            "inertias or lengths are out of range for it; check the URDF"
        )
    return np.where(s[..., -1] <= rtol * s[..., 0], 0.0, w)


# --------------------------------------------------------------------------- kinematic
def singular_values(J: ArrayLike) -> FloatArray:
    """Singular values of J, descending, shape ``(..., min(m, n))``."""
    return np.asarray(np.linalg.svd(_as_stack(J), compute_uv=False), dtype=float)


def is_singular(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> NDArray[np.bool_]:
    """Whether J has numerically lost full row rank m.

    True when n < m, or when sigma_min <= rtol * sigma_max.
    """
    A = _as_stack(J)
    m, n = A.shape[-2:]
    if n < m:
        return np.ones(A.shape[:-2], dtype=bool)
    s = np.linalg.svd(A, compute_uv=False)
    return np.asarray(s[..., -1] <= rtol * s[..., 0])


def manipulability(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Manipulability w = sqrt(det(J J^T)) = product of the singular values (4.1).

    Args:
        J: Jacobian(s), shape ``(..., m, n)``. Units are those of J (e.g. [m/rad], [1]).
        rtol: Rank tolerance (:data:`SINGULAR_RTOL`); a singular J gives exactly 0.

    Returns:
        Shape ``(...)``.
    """
    return _wedge(_as_stack(J), rtol)


def min_singular_value(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Smallest of the m singular values of J; exactly 0 where J is singular (docs/theory.md §2)."""
    A = _as_stack(J)
    m, n = A.shape[-2:]
    if n < m:
        return np.zeros(A.shape[:-2])
    s = np.linalg.svd(A, compute_uv=False)
    return np.where(s[..., -1] <= rtol * s[..., 0], 0.0, s[..., -1])


def condition_number(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Condition number sigma_max / sigma_min (6.7); ``inf`` where J is singular."""
    A = _as_stack(J)
    m, n = A.shape[-2:]
    if n < m:
        return np.full(A.shape[:-2], np.inf)
    s = np.linalg.svd(A, compute_uv=False)
    sing = s[..., -1] <= rtol * s[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        c = s[..., 0] / s[..., -1]
    return np.where(sing, np.inf, c)


def null_space(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Orthonormal basis N of null(J), shape ``(..., n, r)`` with r = n - m (docs/theory.md §1).

    Computed from a complete Householder QR of J^T, so N^T N = I to machine precision.
    Where J is singular (rank < m) the basis is undefined and filled with ``nan``.
    """
    A = _as_stack(J)
    m, n = A.shape[-2:]
    if n < m:
        return np.full((*A.shape[:-2], n, 0), np.nan)
    Q, _ = np.linalg.qr(np.swapaxes(A, -1, -2), mode="complete")
    N = Q[..., :, m:]
    sing = is_singular(A, rtol)
    if np.any(sing):
        N = np.where(sing[..., None, None], np.nan, N)
    return N


def null_projector(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """P_N = N N^T = I - J^+ J, shape ``(..., n, n)``; ``nan`` where J is singular."""
    N = null_space(J, rtol)
    return N @ np.swapaxes(N, -1, -2)


@lru_cache(maxsize=256)
def _failure_sets_cached(n: int, f: int) -> NDArray[np.intp]:
    arr = np.array(list(combinations(range(n), f)), dtype=np.intp).reshape(-1, f)
    arr.setflags(write=False)
    return arr


def count_failure_sets(n: int, f: int) -> int:
    """The number of failure sets of sizes 1..f of n joints, sum_k C(n, k), checked against
    :data:`ftpin.limits.MAX_FAILURE_SETS` before any of them is listed or analysed.

    The one check of that bound: :func:`failure_sets`, the analysis request and the CLI call it.

    Raises:
        FailureSetError: ``n`` is not a positive integer, or ``f`` not an integer in 1..n.
        ftpin.limits.LimitError: More sets than :data:`ftpin.limits.MAX_FAILURE_SETS`.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise FailureSetError(f"number of joints n must be a positive integer; got {n!r}")
    k = check_failure_count(f, int(n))
    count = sum(comb(int(n), j) for j in range(1, k + 1))
    if count > MAX_FAILURE_SETS:
        raise limit_error(
            f"the number of failure sets of size 1..{k} of {int(n)} joints",
            f"{count:,}",
            "MAX_FAILURE_SETS",
            hint=f"analyse fewer simultaneous failures (failures={k} now)",
        )
    return count


def failure_sets(n: int, f: int) -> NDArray[np.intp]:
    """All C(n, f) sets of f failed joints out of n, lexicographic, shape ``(C(n, f), f)``.

    Raises:
        FailureSetError: Bad ``n`` or ``f`` (:func:`count_failure_sets`).
        ftpin.limits.LimitError: The sets of sizes 1..f exceed
            :data:`ftpin.limits.MAX_FAILURE_SETS` (:func:`count_failure_sets`).
    """
    count_failure_sets(n, f)
    return _failure_sets_cached(int(n), int(f))


_RHO_REFINE = 1e-2
"""rho_S at or below which :func:`_rho_from_basis` takes w(N[S, :]) from a QR [-]."""


def _rho_from_basis(N: FloatArray, sets: NDArray[np.intp], tol: float) -> FloatArray:
    """rho_S = w(N[S, :]) (4.33) for every row S of ``sets``; shape (..., C); ``nan`` where N is.

    For f = 1 the norm of row i of the orthonormal basis. For f >= 2 first the square root
    of the Gram determinant det(N[S, :] N[S, :]^T) = det(P_N[S, S]) (4.34), cheap (closed form
    for f = 2), whose absolute round-off of about eps in rho^2 leaves a relative error of
    eps / (2 rho^2): 1e-12 at rho = 1e-2, but 1e-4 at rho = 1e-6. Entries at or below
    ``_RHO_REFINE`` are therefore recomputed as |det R| from a Householder QR of
    N[S, :]^T (= w(N[S, :]), the product of its singular values), whose error stays about
    eps in rho (relative eps / rho), as that of the singular values does.
    """
    bad = ~np.all(np.isfinite(N), axis=(-2, -1))
    Nz = np.where(bad[..., None, None], 0.0, N) if np.any(bad) else N
    f = sets.shape[1]
    if f == 1:
        rho = np.linalg.norm(Nz[..., sets[:, 0], :], axis=-1)
    else:
        P = Nz @ np.swapaxes(Nz, -1, -2)
        if f == 2:
            i, j = sets[:, 0], sets[:, 1]
            gram = P[..., i, i] * P[..., j, j] - P[..., i, j] ** 2
        else:
            gram = np.linalg.det(P[..., sets[:, :, None], sets[:, None, :]])
        rho = np.sqrt(np.clip(gram, 0.0, 1.0))
        small = rho <= _RHO_REFINE
        if np.any(small):
            flat_N = Nz.reshape(-1, *Nz.shape[-2:])
            flat_rho = rho.reshape(-1, rho.shape[-1])  # a view: written in place
            k, c = np.nonzero(small.reshape(flat_rho.shape))
            sub = flat_N[k[:, None], sets[c], :]  # (E, f, r): rows S of N
            R = np.linalg.qr(np.swapaxes(sub, -1, -2), mode="r")  # (E, f, f)
            flat_rho[k, c] = np.abs(np.prod(np.diagonal(R, axis1=-2, axis2=-1), axis=-1))
    rho = np.where(rho <= tol, 0.0, np.minimum(rho, 1.0))
    return np.where(bad[..., None], np.nan, rho)


def relative_manipulabilities(
    J: ArrayLike, f: int, *, rtol: float = SINGULAR_RTOL, tol: float = INTOLERANT_TOL
) -> FloatArray:
    """Relative manipulability rho_S (4.4) for every set S of f locked joints.

    rho_S = w(J with columns S removed) / w(J), computed as w(N[S, :]) (4.33) from the
    orthonormal null-space basis, never as a ratio of determinants (equal to
    sqrt(det(P_N[S, S])) (4.34), whose round-off is larger). rho_S = 0 for f > r.

    Args:
        J: Jacobian(s), shape ``(..., m, n)``.
        f: Number of simultaneous failures, 1 <= f <= n.
        rtol: Rank tolerance; rho is ``nan`` where J itself is singular.
        tol: Values <= tol are reported as exactly 0 (fault-intolerant).

    Returns:
        Shape ``(..., C(n, f))``, ordered as :func:`failure_sets` ``(n, f)``. Unit-free.
    """
    A = _as_stack(J)
    m, n = A.shape[-2:]
    sets = failure_sets(n, f)
    if f > n - m:
        out = np.zeros((*A.shape[:-2], len(sets)))
        return np.where(is_singular(A, rtol)[..., None], np.nan, out)
    return _rho_from_basis(null_space(A, rtol), sets, tol)


def relative_manipulability(
    J: ArrayLike,
    failed: Iterable[int] | int,
    *,
    rtol: float = SINGULAR_RTOL,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """Relative manipulability rho_S = w_S / w (4.4) for one set S of locked joints.

    Computed as w(N[S, :]) (4.33) = sqrt(det(P_N[S, S])) (4.34); for r = 1 this is ``|n_i|`` of
    the unit null vector (4.30). Invariant under J -> A J for invertible A and under column
    sign flips.

    Returns:
        Shape ``(...)``, in [0, 1]; 0 when the failure is fault-intolerant, ``nan`` where J is
        singular.
    """
    A = _as_stack(J)
    m, n = A.shape[-2:]
    S = _joint_set(failed, n)
    if not S:
        return np.where(is_singular(A, rtol), np.nan, 1.0)
    if len(S) > n - m:
        return np.where(is_singular(A, rtol), np.nan, 0.0)
    sets = np.array([S], dtype=np.intp)
    return _rho_from_basis(null_space(A, rtol), sets, tol)[..., 0]


def reduced_manipulability(
    J: ArrayLike, failed: Iterable[int] | int, *, rtol: float = SINGULAR_RTOL
) -> FloatArray:
    """Reduced manipulability w_S = w(J with the columns S removed) (4.3).

    Returns:
        Shape ``(...)``, in the units of J; 0 when fewer than m columns remain or the
        reduced Jacobian is singular relative to its own largest singular value.
    """
    A = _as_stack(J)
    n = A.shape[-1]
    keep = _complement(n, _joint_set(failed, n))
    if not keep:
        return np.zeros(A.shape[:-2])
    return _wedge(A[..., :, list(keep)], rtol)


def worst_case_bound(n: int, m: int, f: int) -> float:
    """Upper bound on the worst-case relative manipulability, sqrt(C(r, f) / C(n, f)) (4.37).

    It follows from the identity sum_S rho_S^2 = C(r, f) (4.36); it is 0 for f > r = n - m.
    """
    if n < 1 or m < 1 or not 1 <= f <= n:
        raise FailureSetError(f"need n >= 1, m >= 1 and 1 <= f <= n; got n={n}, m={m}, f={f}")
    r = n - m
    if f > r:
        return 0.0
    return sqrt(comb(r, f) / comb(n, f))


@dataclass(frozen=True)
class WorstCase:
    """The worst f-joint locked failure.

    Attributes:
        f: Number of failed joints.
        value: Minimum relative manipulability over all C(n, f) sets, shape ``(...)``.
        joints: Column indices of the set attaining it, shape ``(..., f)`` (the first in
            lexicographic order when several tie; ``-1`` where J is singular).
        bound: sqrt(C(r, f) / C(n, f)) (4.37); value <= bound always.
        all_values: rho_S for every set, shape ``(..., C(n, f))``.
        sets: The sets, shape ``(C(n, f), f)``, as :func:`failure_sets`.
    """

    f: int
    value: FloatArray
    joints: NDArray[np.intp]
    bound: float
    all_values: FloatArray
    sets: NDArray[np.intp]

    def attaining(self, atol: float = 1e-9) -> list[tuple[int, ...]]:
        """Every set within ``atol`` of the worst value (single configuration only)."""
        if np.ndim(self.value) != 0:
            raise ConfigurationError("attaining() is defined for a single configuration")
        if np.isnan(self.value):
            return []
        hit = np.nonzero(self.all_values <= float(self.value) + atol)[0]
        return [tuple(int(j) for j in self.sets[k]) for k in hit]


def worst_case(
    J: ArrayLike, f: int, *, rtol: float = SINGULAR_RTOL, tol: float = INTOLERANT_TOL
) -> WorstCase:
    """Worst-case relative manipulability over every set of f locked joints (docs/theory.md §2)."""
    A = _as_stack(J)
    m, n = A.shape[-2:]
    rho = relative_manipulabilities(A, f, rtol=rtol, tol=tol)
    sets = failure_sets(n, f)
    sing = np.isnan(rho[..., 0])
    k = np.argmin(np.where(np.isnan(rho), np.inf, rho), axis=-1)
    value = np.take_along_axis(rho, k[..., None], axis=-1)[..., 0]
    joints = np.where(sing[..., None], -1, sets[k])
    return WorstCase(
        f=f, value=value, joints=joints, bound=worst_case_bound(n, m, f), all_values=rho, sets=sets
    )


# --------------------------------------------------------------------------- dynamic
def _prepare(J: ArrayLike, H: ArrayLike) -> tuple[FloatArray, FloatArray]:
    A = _as_stack(J)
    return A, _as_inertia(H, A.shape[-1])


def dynamic_manipulability(J: ArrayLike, H: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Dynamic manipulability d = w(J H^-1) (4.8) = w(J) w(N^T H) / det H (4.9).

    Args:
        J: Jacobian(s), ``(..., m, n)``.
        H: Joint-space inertia, ``(..., n, n)``, symmetric positive definite [kg m^2, kg].

    Raises:
        DynamicsUnavailableError: H is not positive definite.
    """
    A, Hs = _prepare(J, H)
    M = np.swapaxes(np.linalg.solve(Hs, np.swapaxes(A, -1, -2)), -1, -2)  # J H^-1
    return _wedge(M, rtol)


def _failure_matrices(
    A: FloatArray, Hs: FloatArray, L: Sequence[int], F: Sequence[int], published: bool
) -> tuple[FloatArray, list[int], list[int]] | None:
    """The kinematic matrix K of a failure and the joint system X comes from (docs/theory.md §3).

    Every dynamic index of §3 is w(K X) with X symmetric positive definite, so
    rank(K X) = rank(K):

    * K = J_A - J_F G, G = rows F of (H_CC)^-1 H_CA, where C is the set of joints eliminated
      from the equation of motion: C = F for the physical forms (the locked joints are
      deleted first, (4.7)), C = L u F for the published ones ((H^-1)_{R,A} (4.23)). K has
      the units of J_A (G maps joint rates to joint rates) and is J_A itself when no joint
      swings free.
    * X = ((H_SS)^-1)_AA with the joint system S = A for locked joints (X = (H_AA)^-1), S = R
      = A u F for the physical forms with free joints, S = all joints for the published ones.

    Returns ``(K, S, A)`` (S and A as column lists), or ``None`` when fewer than m joints work.
    """
    n, m = A.shape[-1], A.shape[-2]
    act = list(_complement(n, L, F))
    if len(act) < m:
        return None
    if not F:
        K = A[..., :, act]
        system = list(range(n)) if published else act
        return K, system, act
    C = sorted(set(L) | set(F)) if published else list(F)
    G = np.linalg.solve(Hs[..., C, :][..., :, C], Hs[..., C, :][..., :, act])
    rows = [C.index(j) for j in F]
    K = A[..., :, act] - A[..., :, list(F)] @ G[..., rows, :]
    system = list(range(n)) if published else list(_complement(n, L))
    return K, system, act


def _dyn(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int],
    free: Iterable[int],
    published: bool,
    rtol: float,
) -> FloatArray:
    """w(K X) (docs/theory.md §3): 0 where K is rank deficient (sigma_min(K) <= rtol
    sigma_max(K), the rule of the kinematic indices), else w(K) w(V^T X) with K = U Sigma V^T.

    The rank is decided on K, not on K X: X carries the scale and the conditioning of the
    inertia (cond(K X) can exceed 1 / rtol where K is far from rank deficient). The product
    form keeps the digits too: w(K) and w(V^T X) carry relative errors of about eps cond(K)
    and eps cond(X), where the SVD of K X would lose eps cond(K) cond(X).
    """
    A, Hs = _prepare(J, H)
    n, m = A.shape[-1], A.shape[-2]
    L = _joint_set(locked, n, "locked")
    F = _joint_set(free, n, "free")
    check_disjoint(L, F)
    made = _failure_matrices(A, Hs, L, F, published)
    if made is None:
        return np.zeros(np.broadcast_shapes(A.shape[:-2], Hs.shape[:-2]))
    K, system, act = made
    if not np.all(np.isfinite(K)):
        raise DynamicsUnavailableError(
            "the free-swinging joints' inertia coupling overflows float64: the arm's masses "
            "or inertias are out of range for its dynamic indices; check the URDF's <inertial>"
        )
    _, s, Vt = np.linalg.svd(K, full_matrices=False)  # K = U diag(s) Vt, Vt: (..., m, a)
    pos = [system.index(j) for j in act]
    V = np.zeros((*Vt.shape[:-2], len(system), m))
    V[..., pos, :] = np.swapaxes(Vt, -1, -2)
    HS = Hs[..., system, :][..., :, system]
    XV = np.linalg.solve(HS, V)[..., pos, :]  # X V, (..., a, m): full column rank
    with np.errstate(over="ignore", under="ignore"):
        w = np.prod(s, axis=-1) * np.prod(np.linalg.svd(XV, compute_uv=False), axis=-1)
    if not np.all(np.isfinite(w)):
        raise DynamicsUnavailableError(
            "an index overflows float64 (its value is above 1.8e308): the arm's masses, "
            "inertias or lengths are out of range for it; check the URDF"
        )
    return np.where(s[..., -1] <= rtol * s[..., 0], 0.0, w)


def dynamic_locked(
    J: ArrayLike, H: ArrayLike, locked: Iterable[int] | int, rtol: float = SINGULAR_RTOL
) -> FloatArray:
    """Dynamic index with the joints L locked, physical form d^l_L = w(J_A (H_AA)^-1).

    H_AA is H with the locked rows and columns deleted: the inertia of the model with L
    locked, which is what the equation of motion (4.7) H_AA qdd_A + b_A = tau_A gives
    (docs/theory.md §3 and §8). For the dissertation's formula use :func:`dynamic_locked_published`.

    Exactly 0 when J_A is singular by ``rtol`` (sigma_min(J_A) <= rtol sigma_max(J_A), the rule
    of :func:`reduced_manipulability`; rank(J_A (H_AA)^-1) = rank(J_A)), otherwise
    w(J_A) w(V^T (H_AA)^-1) with J_A = U Sigma V^T, however small (docs/theory.md §3).
    """
    return _dyn(
        J, H, [locked] if isinstance(locked, (int, np.integer)) else locked, (), False, rtol
    )


def dynamic_locked_published(
    J: ArrayLike, H: ArrayLike, locked: Iterable[int] | int, rtol: float = SINGULAR_RTOL
) -> FloatArray:
    """the dissertation's locked-joint dynamic index w(J_A (H^-1)_AA) (4.10), (6.5), (6.20).

    Kept to reproduce the dissertation's figures; it does not follow from (4.7): see
    :func:`dynamic_locked` and docs/theory.md §3. Its rank rule is that of :func:`dynamic_locked`
    (on J_A).
    """
    return _dyn(J, H, [locked] if isinstance(locked, (int, np.integer)) else locked, (), True, rtol)


def dynamic_free(
    J: ArrayLike, H: ArrayLike, free: Iterable[int] | int, rtol: float = SINGULAR_RTOL
) -> FloatArray:
    """Dynamic index with the joints F swinging free (zero torque): w((J H^-1)[:, A]) (4.19).

    For r = 1 it equals ``w(J) |(H n_J)_i| / det H`` with the unit null vector (4.20). Equal to
    w(K (H^-1)_AA) with K = J_A - J_F (H_FF)^-1 H_FA, and exactly 0 when K is singular by
    ``rtol`` (docs/theory.md §3, rank rule).
    """
    return _dyn(J, H, (), [free] if isinstance(free, (int, np.integer)) else free, False, rtol)


def dynamic_mixed(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int],
    free: Iterable[int],
    rtol: float = SINGULAR_RTOL,
) -> FloatArray:
    """Mixed failure, physical form: w(J_R (H_RR)^-1 [:, A]) with R = A u F (docs/theory.md §3).

    Exactly 0 when K = J_A - J_F (H_FF)^-1 H_FA is singular by ``rtol`` (the rank rule of §3).
    """
    return _dyn(J, H, locked, free, False, rtol)


def dynamic_mixed_published(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int],
    free: Iterable[int],
    rtol: float = SINGULAR_RTOL,
) -> FloatArray:
    """Mixed failure, the dissertation's form (4.23): w(J_R (H^-1)_{R,A}) with R = A u F.

    Exactly 0 when K = J_A - J_F G is singular by ``rtol``, G the rows F of (H_CC)^-1 H_CA with
    C = L u F (docs/theory.md §3, rank rule).
    """
    return _dyn(J, H, locked, free, True, rtol)


def relative_dynamic_index(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int] = (),
    free: Iterable[int] = (),
    *,
    published: bool = False,
    rtol: float = SINGULAR_RTOL,
) -> FloatArray:
    """Relative dynamic index d_S / d: the failure's dynamic index over the intact one
    (docs/theory.md §3).

    Unit-free; ``nan`` where J is singular (d = 0).
    """
    d = dynamic_manipulability(J, H, rtol)
    dS = _dyn(J, H, locked, free, published, rtol)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(d > 0, dS / np.where(d > 0, d, 1.0), np.nan)
