"""Kinematic and dynamic fault-tolerance indices of Jacobians and inertias.

Every function takes stacks of matrices: ``J`` has shape ``(..., m, n)`` (m task rows,
n joints) and ``H`` shape ``(..., n, n)``; the leading axes broadcast and are kept in the
result. Joints are 0-based column indices. Equation numbers refer to the dissertation and to
``docs/theory.md``. Every value comes from the one compiled kernel (:mod:`ftpin.kernel`) that
``ftpin.analyze`` runs, so these functions and an analysis give the same numbers.

Two decisions, each taken in one place with one tolerance (both can be overridden per call):

* :data:`SINGULAR_RTOL` -- J is *singular* when its smallest singular value is at most
  ``SINGULAR_RTOL`` times its largest (or n < m). Its manipulability is then exactly 0, its
  condition number ``inf``, its relative indices ``nan`` (undefined, docs/theory.md §2) and
  every other index 0: never numbers made of round-off.
* :data:`INTOLERANT_TOL` -- a failure is *fault-intolerant* when its relative index is at
  most ``INTOLERANT_TOL``; then every index of that failure is exactly 0. The relative index
  is unit-free and comes from orthonormal null-space bases only (docs/theory.md §3): rho_L =
  w(N[L, :]) (4.33) for locked joints L, rho^u_F = d^u_F / d = w(Ñ[F, :]) with Ñ an
  orthonormal basis of null(J H^-1) = H null(J) for free-swinging joints F (4.19), and
  rho_L rho^u_F of the system with L locked for a mixed failure. Its absolute round-off is
  about ``eps cond(J)`` (below 2e-8 for any J that is not singular), so ``1e-6`` separates
  a fault-intolerant failure from a tolerant one with a wide margin.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations
from math import comb, sqrt

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import kernel
from ftpin.checks import float_array
from ftpin.errors import (
    ConfigurationError,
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
"""A failure whose relative index is at or below this is fault-intolerant: every index of it
is exactly 0."""

FloatArray = NDArray[np.float64]
Failure = tuple[tuple[int, ...], tuple[int, ...]]


# --------------------------------------------------------------------------- checks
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


# --------------------------------------------------------------------------- the kernel
def _as_stack(J: ArrayLike) -> FloatArray:
    A = float_array(J, "J", error=MatrixError)
    if A.ndim < 2:
        raise MatrixError(f"J must have shape (..., m, n); got shape {A.shape}")
    if A.shape[-1] == 0 or A.shape[-2] == 0:
        raise MatrixError(f"J must have at least one row and one column; got {A.shape}")
    return A


def _run(
    A: FloatArray,
    H: ArrayLike | None,
    failures: Sequence[Failure],
    rtol: float,
    tol: float,
    singular_values: bool = False,
    null_space: bool = False,
) -> tuple[kernel.KernelResult, tuple[int, ...]]:
    """The kernel on a checked stack A of J (leading axes of J and H broadcast), and the leading
    shape."""
    m, n = A.shape[-2:]
    lead = A.shape[:-2]
    Hs = None
    if H is not None:
        Hs = float_array(H, "H", error=MatrixError)
        if Hs.ndim < 2 or Hs.shape[-2:] != (n, n):
            raise MatrixError(f"H must have shape (..., {n}, {n}) to match J; got {Hs.shape}")
        lead = np.broadcast_shapes(lead, Hs.shape[:-2])
        Hs = np.broadcast_to(0.5 * (Hs + np.swapaxes(Hs, -1, -2)), (*lead, n, n))
        Hs = Hs.reshape(-1, n, n)
    Js = np.broadcast_to(A, (*lead, m, n)).reshape(-1, m, n)
    res = kernel.evaluate(
        Js, Hs, failures, rtol=rtol, tol=tol, shape=lead,
        singular_values=singular_values, null_space=null_space,
    )  # fmt: skip
    return res, lead


def _one(
    J: ArrayLike,
    H: ArrayLike | None,
    locked: Iterable[int] | int,
    free: Iterable[int] | int,
    field: str,
    rtol: float,
    tol: float,
) -> FloatArray:
    """One field of the kernel's result for one failure (``"relative_dynamic"``: over d, or
    ``"relative_published"``), shape of the leading axes."""
    A = _as_stack(J)
    n = A.shape[-1]
    L, F = _joint_set(locked, n, "locked"), _joint_set(free, n, "free")
    check_disjoint(L, F)
    res, lead = _run(A, H, [(L, F)], rtol, tol)
    v = getattr(res, field.removeprefix("relative_"))[:, 0]
    return np.asarray((res.over_d(v) if field.startswith("relative_") else v).reshape(lead))


@lru_cache(maxsize=64)
def _locked_sets(n: int, f: int) -> tuple[Failure, ...]:
    return tuple((tuple(int(j) for j in s), ()) for s in failure_sets(n, f))


# --------------------------------------------------------------------------- kinematic
def singular_values(J: ArrayLike) -> FloatArray:
    """Singular values of J, descending, shape ``(..., min(m, n))`` (one-sided Jacobi)."""
    res, lead = _run(_as_stack(J), None, (), SINGULAR_RTOL, INTOLERANT_TOL, singular_values=True)
    sv = res.singular_values
    return np.asarray(sv).reshape(*lead, -1)


def _summary(J: ArrayLike, field: str, rtol: float) -> NDArray[np.generic]:
    res, lead = _run(_as_stack(J), None, (), rtol, INTOLERANT_TOL)
    return np.asarray(getattr(res, field).reshape(lead))


def is_singular(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> NDArray[np.bool_]:
    """Whether J has numerically lost full row rank m: n < m, or sigma_min <= rtol sigma_max."""
    return np.asarray(_summary(J, "singular", rtol), dtype=bool)


def manipulability(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Manipulability w = sqrt(det(J J^T)) = product of the singular values (4.1).

    Args:
        J: Jacobian(s), shape ``(..., m, n)``. Units are those of J (e.g. [m/rad], [1]).
        rtol: Rank tolerance (:data:`SINGULAR_RTOL`); a singular J gives exactly 0.

    Returns:
        Shape ``(...)``.
    """
    return np.asarray(_summary(J, "manipulability", rtol), dtype=float)


def min_singular_value(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Smallest of the m singular values of J; exactly 0 where J is singular (docs/theory.md §2)."""
    return np.asarray(_summary(J, "min_singular_value", rtol), dtype=float)


def condition_number(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Condition number sigma_max / sigma_min (6.7); ``inf`` where J is singular."""
    return np.asarray(_summary(J, "condition_number", rtol), dtype=float)


def null_space(J: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Orthonormal basis N of null(J), shape ``(..., n, r)`` with r = n - m (docs/theory.md §1).

    The last r columns of Q of a Householder QR of J^T, so N^T N = I to machine precision;
    ``nan`` where J is singular (rank < m), shape ``(..., n, 0)`` when n <= m.
    """
    res, lead = _run(_as_stack(J), None, (), rtol, INTOLERANT_TOL, null_space=True)
    N = np.asarray(res.null_space)
    return N.reshape(*lead, *N.shape[1:])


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


def relative_manipulabilities(
    J: ArrayLike, f: int, *, rtol: float = SINGULAR_RTOL, tol: float = INTOLERANT_TOL
) -> FloatArray:
    """Relative manipulability rho_S (4.4) for every set S of f locked joints.

    rho_S = w(J with columns S removed) / w(J), computed as w(N[S, :]) (4.33) from the
    orthonormal null-space basis (a QR of N[S, :]^T), never as a ratio of determinants.
    rho_S = 0 for f > r.

    Args:
        J: Jacobian(s), shape ``(..., m, n)``.
        f: Number of simultaneous failures, 1 <= f <= n.
        rtol: Rank tolerance; rho is ``nan`` where J itself is singular.
        tol: Values <= tol are reported as exactly 0 (fault-intolerant).

    Returns:
        Shape ``(..., C(n, f))``, ordered as :func:`failure_sets` ``(n, f)``. Unit-free.
    """
    return _relatives(_as_stack(J), f, rtol, tol)


def _relatives(A: FloatArray, f: int, rtol: float, tol: float) -> FloatArray:
    check_failure_count(f, A.shape[-1])
    res, lead = _run(A, None, _locked_sets(A.shape[-1], int(f)), rtol, tol)
    return np.asarray(res.relative.reshape(*lead, -1))


def relative_manipulability(
    J: ArrayLike,
    failed: Iterable[int] | int,
    *,
    rtol: float = SINGULAR_RTOL,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """Relative manipulability rho_S = w_S / w (4.4) for one set S of locked joints.

    Computed as w(N[S, :]) (4.33) (= sqrt(det(P_N[S, S])) (4.34)); for r = 1 this is
    ``|n_i|`` of the unit null vector (4.30). Invariant under J -> A J for invertible A and
    under column sign flips.

    Returns:
        Shape ``(...)``, in [0, 1]; 0 when the failure is fault-intolerant, ``nan`` where J is
        singular.
    """
    return _one(J, None, failed, (), "relative", rtol, tol)


def reduced_manipulability(
    J: ArrayLike,
    failed: Iterable[int] | int,
    *,
    rtol: float = SINGULAR_RTOL,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """Reduced manipulability w_S = w(J with the columns S removed) (4.3) = rho_S w (4.4).

    Returns:
        Shape ``(...)``, in the units of J; exactly 0 when the failure is fault-intolerant
        (rho_S <= ``tol``, fewer than m columns left) or J is singular.
    """
    return _one(J, None, failed, (), "reduced", rtol, tol)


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

    @classmethod
    def of(cls, rho: FloatArray, sets: NDArray[np.intp], bound: float) -> WorstCase:
        """The worst case of the values ``rho`` ``(..., C)`` of the ``sets`` ``(C, f)``."""
        k = np.argmin(rho, axis=-1)  # a singular J has every rho nan: index 0, value nan
        value = np.take_along_axis(rho, k[..., None], axis=-1)[..., 0]
        joints = np.where(np.isnan(value)[..., None], -1, sets[k])
        return cls(int(sets.shape[1]), value, joints, bound, rho, sets)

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
    rho = _relatives(A, f, rtol, tol)
    return WorstCase.of(rho, failure_sets(n, f), worst_case_bound(n, m, f))


# --------------------------------------------------------------------------- dynamic
def dynamic_manipulability(J: ArrayLike, H: ArrayLike, rtol: float = SINGULAR_RTOL) -> FloatArray:
    """Dynamic manipulability d = w(J H^-1) (4.8) = w(J) w(N^T H) / det H (4.9).

    Args:
        J: Jacobian(s), ``(..., m, n)``.
        H: Joint-space inertia, ``(..., n, n)``, symmetric positive definite [kg m^2, kg].
        rtol: Rank tolerance; 0 where J is singular.

    Raises:
        DynamicsUnavailableError: H is not finite or not positive definite.
    """
    res, lead = _run(_as_stack(J), H, (), rtol, INTOLERANT_TOL)
    return np.asarray(res.dynamic_manipulability.reshape(lead))


def dynamic_locked(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int] | int,
    rtol: float = SINGULAR_RTOL,
    *,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """Dynamic index with the joints L locked, physical form d^l_L = w(J_A (H_AA)^-1).

    H_AA is H with the locked rows and columns deleted: the inertia of the model with L
    locked, which is what the equation of motion (4.7) H_AA qdd_A + b_A = tau_A gives
    (docs/theory.md §3 and §8). Computed as w_L w(N_A^T H_AA) / det H_AA with N_A an
    orthonormal basis of null(J_A) and det H_AA = det H det((H^-1)_LL); exactly 0 where the
    failure is fault-intolerant (rho_L <= ``tol``). For the dissertation's formula use
    :func:`dynamic_locked_published`.
    """
    return _one(J, H, locked, (), "dynamic", rtol, tol)


def dynamic_locked_published(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int] | int,
    rtol: float = SINGULAR_RTOL,
    *,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """The dissertation's locked-joint dynamic index w(J_A (H^-1)_AA) (4.10), (6.5), (6.20).

    Kept to reproduce the dissertation's figures; it does not follow from (4.7): see
    :func:`dynamic_locked` and docs/theory.md §3. (H^-1)_AA is the inverse of the Schur
    complement S = H_AA - H_AL H_LL^-1 H_LA; 0 where the failure is fault-intolerant.
    """
    return _one(J, H, locked, (), "published", rtol, tol)


def dynamic_free(
    J: ArrayLike,
    H: ArrayLike,
    free: Iterable[int] | int,
    rtol: float = SINGULAR_RTOL,
    *,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """Dynamic index with the joints F swinging free (zero torque): w((J H^-1)[:, A]) (4.19).

    Equal to d rho^u_F with rho^u_F = w(Ñ[F, :]), Ñ an orthonormal basis of null(J H^-1) =
    H null(J); for r = 1, ``w(J) |(H n)_i| / det H`` with the unit null vector (4.20).
    Exactly 0 where the failure is fault-intolerant (rho^u_F <= ``tol``, docs/theory.md §3).
    """
    return _one(J, H, (), free, "dynamic", rtol, tol)


def dynamic_mixed(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int],
    free: Iterable[int],
    rtol: float = SINGULAR_RTOL,
    *,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """Mixed failure, physical form: w(J_R (H_RR)^-1 [:, A]) with R = A u F (docs/theory.md §3).

    d^l_L rho^u_F of the system with L locked; exactly 0 where rho_L rho^u_F <= ``tol``.
    """
    return _one(J, H, locked, free, "dynamic", rtol, tol)


def dynamic_mixed_published(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int],
    free: Iterable[int],
    rtol: float = SINGULAR_RTOL,
    *,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """Mixed failure, the dissertation's form (4.23): w(J_R (H^-1)_{R,A}) with R = A u F.

    0 where the failure is fault-intolerant by the physical relative index (docs/theory.md §3).
    """
    return _one(J, H, locked, free, "published", rtol, tol)


def relative_dynamic_index(
    J: ArrayLike,
    H: ArrayLike,
    locked: Iterable[int] = (),
    free: Iterable[int] = (),
    *,
    published: bool = False,
    rtol: float = SINGULAR_RTOL,
    tol: float = INTOLERANT_TOL,
) -> FloatArray:
    """Relative dynamic index d_S / d: the failure's dynamic index over the intact one
    (docs/theory.md §3). Unit-free; ``nan`` where J is singular (d = 0)."""
    field = "relative_published" if published else "relative_dynamic"
    return _one(J, H, locked, free, field, rtol, tol)
