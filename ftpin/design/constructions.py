"""Null spaces of equally fault-tolerant Jacobians: conference matrices, graphs, the pentagon.

An m x n Jacobian J (r = n - m) is equally fault tolerant to two failures exactly when its
null-space projector is P_N = a I + b S with a = r/n, |b| = sqrt(r m / (n - 1)) / n and S a
*Seidel matrix* (symmetric, zero diagonal, +-1 elsewhere) with exactly two eigenvalues
(docs/theory.md §4, dissertation (5.3)). Equivalently the rows of an orthonormal null-space
basis N form an equiangular tight frame (ETF) of n vectors in R^r, and the columns of J,
after orthonormalising its rows, an ETF of n vectors in R^m. This module builds such Seidel
matrices and their null spaces:

* the dissertation's pentagon null space (5.8) for (m, n) = (3, 6);
* symmetric (Paley) conference matrices of order q + 1 from GF(q), q = 1 (mod 4) a prime
  power: S^2 = q I, an ETF of n = q + 1 vectors in R^(n/2) (e.g. (5, 10) from GF(9));
* Seidel matrices of strongly regular graphs: the Clebsch graph (ETF (6, 16) and (10, 16)),
  the triangular graph T(8) (ETF (7, 28) and (21, 28));
* the trivial ones: the simplex (m = n - 1, r = 1) and the row of ones (m = 1);
* harmonic (cosine/sine) frames: equal-norm tight frames for every (m, n), i.e. null spaces
  equally fault tolerant to one failure (constant diagonal r/n of P_N).

Row permutations and sign flips of N generate the family of Jacobians with the same fault
tolerance (dissertation sec. 5.3): :func:`family_member`.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from itertools import combinations, product
from math import sqrt

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import check_int, permutation_and_signs
from ftpin.errors import DesignError

__all__ = [
    "EIGEN_TOL",
    "clebsch_graph",
    "conference_matrix",
    "equal_ft_null_space",
    "etf_null_space",
    "family_member",
    "harmonic_null_space",
    "has_seidel_construction",
    "is_prime_power",
    "null_space_from_seidel",
    "orthonormal_complement",
    "paley_conference_matrix",
    "pentagon_null_space",
    "seidel_eigenvalues",
    "seidel_from_graph",
    "seidel_matrix",
    "seidel_spectrum",
    "task_jacobian_from_null_space",
    "triangular_graph",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

EIGEN_TOL: float = 1e-8
"""Absolute tolerance [1] for grouping eigenvalues of an integer Seidel matrix."""


# --------------------------------------------------------------------------- finite fields
def is_prime_power(q: int) -> tuple[int, int] | None:
    """``(p, k)`` with q = p^k for a prime p, or ``None`` when q is not a prime power."""
    if q < 2:
        return None
    p = next(d for d in range(2, q + 1) if q % d == 0)
    k, rest = 0, q
    while rest % p == 0:
        rest //= p
        k += 1
    return (p, k) if rest == 1 else None


@lru_cache(maxsize=16)
def _gf_tables(q: int) -> tuple[IntArray, IntArray]:
    """Addition and multiplication tables of GF(q) = GF(p)[x] / (f); element i = polynomial of
    its base-p digits (lowest degree first), f the first monic polynomial of degree k
    (lexicographic in its lower coefficients) for which the tables have no zero divisor, i.e.
    the first irreducible one."""
    pk = is_prime_power(q)
    if pk is None:
        raise DesignError(f"GF({q}) does not exist: {q} is not a prime power")
    p, k = pk
    digits = (np.arange(q)[:, None] // p ** np.arange(k)) % p  # (q, k)
    weight = p ** np.arange(k)
    add = ((digits[:, None, :] + digits[None, :, :]) % p) @ weight
    product_ = np.zeros((q, q, 2 * k - 1), dtype=np.int64)
    for i, j in product(range(k), repeat=2):
        product_[:, :, i + j] += digits[:, None, i] * digits[None, :, j]
    for low in product(range(p), repeat=k):  # f = x^k + low(x): x^k = -low(x)
        c = product_.copy()
        for deg in range(2 * k - 2, k - 1, -1):
            c[:, :, deg - k : deg] = (c[:, :, deg - k : deg] - c[:, :, deg, None] * low) % p
        mul = (c[:, :, :k] % p) @ weight
        if np.all(mul[1:, 1:] != 0):
            return add, mul
    raise DesignError(f"no irreducible polynomial of degree {k} over GF({p})")  # pragma: no cover


def paley_conference_matrix(q: int) -> IntArray:
    """Symmetric Paley conference matrix of order q + 1 from GF(q).

    C = [[0, 1^T], [1, Q]] with Q_xy = chi(x - y), chi the quadratic character of GF(q);
    for q = 1 (mod 4) it is symmetric with C^2 = q I, a Seidel matrix with eigenvalues
    +-sqrt(q), each of multiplicity (q + 1)/2.

    Args:
        q: A prime power with q = 1 (mod 4) (5, 9, 13, 17, 25, ...).

    Raises:
        DesignError: q is not a prime power, or q != 1 (mod 4).
    """
    q = check_int(q, "q (a prime power)", 1)
    if is_prime_power(q) is None:
        raise DesignError(f"Paley conference matrix needs a prime power q; {q} is not one")
    if q % 4 != 1:
        raise DesignError(f"a symmetric Paley conference matrix needs q = 1 (mod 4); got q = {q}")
    add, mul = _gf_tables(q)
    squares = {int(mul[x, x]) for x in range(1, q)}
    neg = np.argmax(add == 0, axis=1)  # neg[y] = -y
    chi = np.array([0] + [1 if x in squares else -1 for x in range(1, q)], dtype=np.int64)
    ones = np.ones((1, q), dtype=np.int64)
    return np.block([[np.zeros((1, 1), dtype=np.int64), ones], [ones.T, chi[add[:, neg]]]])


def conference_matrix(n: int) -> IntArray:
    """A symmetric conference matrix of order n (Paley construction, n - 1 a prime power)."""
    return paley_conference_matrix(n - 1)


# --------------------------------------------------------------------------- graphs
def clebsch_graph() -> IntArray:
    """Adjacency matrix of the Clebsch graph, strongly regular (16, 5, 0, 2).

    Vertices are GF(2)^4; two are adjacent when they differ in exactly one coordinate or in
    all four (the folded 5-cube). Adjacency eigenvalues 5, 1 (x10), -3 (x5).
    """
    verts = np.array(list(product((0, 1), repeat=4)))
    diff = (verts[:, None, :] ^ verts[None, :, :]).sum(axis=-1)
    return ((diff == 1) | (diff == 4)).astype(np.int64)


def triangular_graph(k: int) -> IntArray:
    """Adjacency matrix of the triangular graph T(k): 2-subsets of k points, adjacent if they meet.

    Strongly regular (k(k-1)/2, 2(k-2), k-2, 4); T(8) gives the ETF (7, 28).
    """
    if k < 3:
        raise DesignError(f"triangular graph T(k) needs k >= 3; got {k}")
    pairs = list(combinations(range(k), 2))
    A = np.array([[int(a != b and len(set(a) & set(b)) == 1) for b in pairs] for a in pairs])
    return A.astype(np.int64)


def seidel_from_graph(A: ArrayLike) -> IntArray:
    """Seidel matrix S = J - I - 2A of a graph: -1 on edges, +1 on non-edges, 0 on the diagonal."""
    A = np.asarray(A, dtype=np.int64)
    n = A.shape[0]
    return np.ones((n, n), dtype=np.int64) - np.eye(n, dtype=np.int64) - 2 * A


# --------------------------------------------------------------------------- Seidel matrices
def seidel_spectrum(S: ArrayLike, tol: float = EIGEN_TOL) -> tuple[tuple[float, int], ...]:
    """Distinct eigenvalues of a symmetric matrix with their multiplicities, ascending."""
    S = np.asarray(S, dtype=float)
    ev = np.linalg.eigvalsh(S)
    groups: list[list[float]] = []
    for v in ev:
        if groups and abs(v - groups[-1][-1]) <= tol * max(1.0, abs(v)):
            groups[-1].append(float(v))
        else:
            groups.append([float(v)])
    return tuple((float(np.mean(g)), len(g)) for g in groups)


def _check_seidel(S: ArrayLike) -> IntArray:
    A = np.asarray(S)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] < 2:
        raise DesignError(f"a Seidel matrix must be square of order >= 2; got shape {A.shape}")
    if not np.all(np.isfinite(A)) or not np.array_equal(A, np.round(A)):
        raise DesignError("a Seidel matrix must have integer entries 0 (diagonal) and +-1")
    B = np.round(A).astype(np.int64)
    off = ~np.eye(B.shape[0], dtype=bool)
    if np.any(np.diag(B) != 0) or np.any(np.abs(B[off]) != 1) or not np.array_equal(B, B.T):
        raise DesignError("a Seidel matrix must be symmetric, zero on the diagonal, +-1 elsewhere")
    return B


def null_space_from_seidel(S: ArrayLike, r: int) -> FloatArray:
    """Orthonormal N (n x r) with N N^T = a I + b S, from a two-eigenvalue Seidel matrix.

    P_N is the spectral projector of S onto its eigenvalue of multiplicity r; when both
    eigenvalues have multiplicity r (conference matrices) the negative one is used.
    Then P_N = a I + b S with a = r/n and b = (1 - a)/lambda_r (dissertation (5.3)).

    Raises:
        DesignError: S is not a Seidel matrix with exactly two eigenvalues, or no eigenvalue
            has multiplicity r.
    """
    B = _check_seidel(S)
    spec = seidel_spectrum(B)
    if len(spec) != 2:
        raise DesignError(
            f"Seidel matrix has {len(spec)} distinct eigenvalues; an equiangular tight frame "
            "needs exactly two"
        )
    choices = [lam for lam, mult in spec if mult == r]
    if not choices:
        mults = ", ".join(f"{lam:.4g} (x{mult})" for lam, mult in spec)
        raise DesignError(f"no eigenvalue of the Seidel matrix has multiplicity r = {r}: {mults}")
    lam = min(choices)
    w, V = np.linalg.eigh(B.astype(float))
    sel = np.abs(w - lam) <= EIGEN_TOL * max(1.0, abs(lam))
    return np.ascontiguousarray(V[:, sel])


def seidel_eigenvalues(m: int, n: int) -> tuple[float, float]:
    """The eigenvalues of the Seidel matrix of an equally fault-tolerant m x n design:
    sqrt(r (n-1)/m) of multiplicity m and -sqrt(m (n-1)/r) of multiplicity r = n - m."""
    r = n - m
    return sqrt(r * (n - 1) / m), -sqrt(m * (n - 1) / r)


def has_seidel_construction(m: int, n: int) -> str | None:
    """Name of the construction ftpin uses for an ETF of n vectors in R^m, or ``None``.

    Names: ``"row-of-ones"`` (m = 1), ``"simplex"`` (m = n - 1), ``"pentagon"`` ((3, 6),
    the dissertation's (5.8)), ``"paley"`` (n = 2m, n - 1 a prime power = 1 mod 4), ``"clebsch"``
    ((6, 16), (10, 16)), ``"triangular-T8"`` ((7, 28), (21, 28)).
    """
    if m < 1 or n <= m:
        return None
    if m == 1:
        return "row-of-ones"
    if m == n - 1:
        return "simplex"
    if (m, n) == (3, 6):
        return "pentagon"
    if n == 2 * m and (n - 1) % 4 == 1 and is_prime_power(n - 1) is not None:
        return "paley"
    if n == 16 and m in (6, 10):
        return "clebsch"
    if n == 28 and m in (7, 21):
        return "triangular-T8"
    return None


def seidel_matrix(m: int, n: int) -> IntArray:
    """A Seidel matrix whose eigenvalue -sqrt(m (n - 1) / r) has multiplicity r = n - m.

    Its spectral projector on that eigenvalue is the null-space projector of an m x n
    Jacobian equally fault tolerant to every failure set of size <= 2 (when r >= 2).

    Raises:
        DesignError: ftpin has no construction for (m, n) (see :func:`has_seidel_construction`
            and :func:`ftpin.design.existence.equal_ft_existence` for whether one exists).
    """
    name = has_seidel_construction(m, n)
    if name is None:
        raise DesignError(
            f"ftpin has no Seidel-matrix construction for m = {m}, n = {n}; see "
            "ftpin.design.equal_ft_existence(m, n) for whether an equiangular tight frame exists"
        )
    ones = np.ones((n, n), dtype=np.int64) - np.eye(n, dtype=np.int64)  # J - I
    S = {
        "row-of-ones": lambda: ones,
        "simplex": lambda: -ones,
        "pentagon": lambda: np.round(_pentagon_seidel()).astype(np.int64),
        "paley": lambda: paley_conference_matrix(n - 1),
        "clebsch": lambda: seidel_from_graph(clebsch_graph()),
        "triangular-T8": lambda: seidel_from_graph(triangular_graph(8)),
    }[name]()
    lam_r, r = seidel_eigenvalues(m, n)[1], n - m
    if not any(abs(lam - lam_r) < 1e-6 and mult == r for lam, mult in seidel_spectrum(S)):
        S = -S
    return S


# --------------------------------------------------------------------------- null spaces
def pentagon_null_space() -> FloatArray:
    """The dissertation's null space (5.8): the north pole and a pentagon on a sphere of radius
    1/sqrt 2.

    Row 1 is (0, 0, 1/sqrt 2); rows 2..6 are (sqrt(2/5) sin phi_k, sqrt(2/5) cos phi_k,
    1/sqrt 10) at azimuths phi_k = -72 deg (k - 2) (latitude 90 - arccos(1/sqrt 5)). Every
    rho_i = 1/sqrt 2 and every rho_ij = 1/sqrt 5 (docs/theory.md §4).

    Returns:
        N, shape (6, 3), orthonormal columns.
    """
    rows = [[0.0, 0.0, 1.0 / sqrt(2.0)]]
    rad = sqrt(2.0 / 5.0)
    for k in range(5):
        phi = -2.0 * np.pi * k / 5.0
        rows.append([rad * np.sin(phi), rad * np.cos(phi), 1.0 / sqrt(10.0)])
    return np.array(rows)


def _pentagon_seidel() -> FloatArray:
    N = pentagon_null_space()
    n, r = N.shape
    P = N @ N.T
    b = sqrt(r * (n - r) / (n - 1)) / n
    S = (P - (r / n) * np.eye(n)) / b
    np.fill_diagonal(S, 0.0)
    return S


def harmonic_null_space(n: int, r: int) -> FloatArray:
    """A real harmonic frame: n x r orthonormal columns with rows of equal norm sqrt(r/n).

    Columns sqrt(2/n) cos(2 pi k i / n), sqrt(2/n) sin(2 pi k i / n) for k = 1, 2, ...
    (plus the constant column 1/sqrt(n) when r is odd). P_N then has the constant diagonal
    r/n, so the Jacobian is equally fault tolerant to one failure (every rho_i = sqrt(r/n),
    the bound (4.37) for f = 1), for every 1 <= r < n.

    Raises:
        DesignError: unless 1 <= r < n.
    """
    if not 1 <= r < n:
        raise DesignError(f"need 1 <= r < n for a null space of dimension r; got n = {n}, r = {r}")
    i = np.arange(n)
    cols: list[FloatArray] = []
    if r % 2 == 1:
        cols.append(np.full(n, 1.0 / sqrt(n)))
    k = 1
    while len(cols) < r:
        ang = 2.0 * np.pi * k * i / n
        cols.append(sqrt(2.0 / n) * np.cos(ang))
        cols.append(sqrt(2.0 / n) * np.sin(ang))
        k += 1
    return np.column_stack(cols[:r])


def etf_null_space(m: int, n: int) -> FloatArray:
    """Null space N (n x r) of an m x n Jacobian equally fault tolerant to two failures.

    P_N = N N^T = a I + b S (dissertation (5.3)) with the Seidel matrix of :func:`seidel_matrix`;
    the dissertation's pentagon (5.8) for (3, 6).

    Raises:
        DesignError: no construction for (m, n) (see :func:`has_seidel_construction`).
    """
    if has_seidel_construction(m, n) == "pentagon":
        return pentagon_null_space()
    return null_space_from_seidel(seidel_matrix(m, n), n - m)


def equal_ft_null_space(m: int, n: int, f: int) -> FloatArray:
    """The null space of ftpin's equally fault-tolerant m x n design for f failures: a
    harmonic frame for f = 1 (:func:`harmonic_null_space`), else :func:`etf_null_space`."""
    return harmonic_null_space(n, n - m) if f == 1 else etf_null_space(m, n)


def orthonormal_complement(N: ArrayLike) -> FloatArray:
    """Orthonormal basis U (n x (n - r)) of the orthogonal complement of the columns of N.

    Deterministic (Householder QR of N); the rows of U^T span the row space of every
    Jacobian whose null space is span(N).
    """
    A = np.asarray(N, dtype=float)
    if A.ndim != 2 or A.shape[0] <= A.shape[1]:
        raise DesignError(f"N must be n x r with r < n; got shape {A.shape}")
    Q, R = np.linalg.qr(A, mode="complete")
    if np.min(np.abs(np.diag(R))) <= 1e-10 * max(1.0, float(np.max(np.abs(R)))):
        raise DesignError("N has linearly dependent columns; give an n x r basis of rank r")
    return np.ascontiguousarray(Q[:, A.shape[1] :])


def task_jacobian_from_null_space(N: ArrayLike) -> FloatArray:
    """An m x n Jacobian J with null(J) = span(N): J = sqrt(n/m) U^T, U =
    :func:`orthonormal_complement`.

    The scale sqrt(n/m) gives the columns of J unit norm when the rows of N have equal norms
    (every equally fault-tolerant design): they are then directly the unit axes of an
    orientational design (dissertation (5.9) -> (5.10)/(5.11)).
    """
    U = orthonormal_complement(N)
    n, m = U.shape
    return sqrt(n / m) * U.T


def family_member(
    N: ArrayLike, perm: Sequence[int], signs: Sequence[int] | None = None
) -> FloatArray:
    """The null space D P N: rows of N permuted (row k of the result is row perm[k]) and negated.

    The corresponding Jacobians are J[:, perm] * signs: the same fault tolerance, in general
    a different manipulator (dissertation sec. 5.3).

    Raises:
        DesignError: perm is not a permutation of 0..n-1, or signs are not +-1 of length n.
    """
    A = np.asarray(N, dtype=float)
    n = A.shape[0]
    p, s = permutation_and_signs(perm, signs, n)
    return s[:, None] * A[p]
