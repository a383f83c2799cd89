"""Does an equally fault-tolerant m x n Jacobian exist? The answer with its reasoning.

Equal fault tolerance to f failures (dissertation (5.1)): every relative manipulability rho_S with
|S| = f equals the bound sqrt(C(r, f) / C(n, f)) (4.37), r = n - m.

* f = 1: P_N needs only the constant diagonal r/n -- an equal-norm tight frame. It exists
  for every n > m (harmonic frames, :func:`ftpin.design.constructions.harmonic_null_space`).
* f = 2 (needs r >= 2): P_N = a I + b S with S a Seidel matrix with exactly two eigenvalues
  (dissertation (5.3)); the columns of J, after orthonormalising its rows, form a real *equiangular
  tight frame* (ETF) of n vectors in R^m, and the rows of N one of n vectors in R^r, so the
  question is symmetric in m and r. The dissertation's integer test: q = (1 - 2a)/b (5.5) =
  (r - m) sqrt((r + m - 1)/(m r)) (5.6) is an integer, so r divides m^2 (m - 1) (5.7). It is
  necessary, not sufficient. Further necessary conditions: q = n1 - n2 - 1 with
  n1 + n2 = n - 1 has the parity of n; if n = 2m, S is a symmetric conference matrix
  (S^2 = (n - 1) I), so n = 2 (mod 4) and n - 1 is a sum of two squares (Belevitch; van
  Lint & Seidel 1966); if n != 2m the two eigenvalues sqrt(r (n-1)/m) and -sqrt(m (n-1)/r)
  of S have different multiplicities, so they are odd integers (Lemmens & Seidel 1973;
  Sustik, Tropp, Dhillon & Heath 2007); Gerzon's bound n <= m (m + 1)/2 and
  n <= r (r + 1)/2 (at most that many equiangular lines in R^m). Where all pass, ftpin
  either has a construction (and runs it to confirm) or says the case is open.
* f >= 3: by the dissertation's Theorem 4 the design is also equally fault tolerant to 2 and 3
  failures, so P_N = a I + b S with every 3 x 3 principal minor
  a^3 - 3 a b^2 + 2 b^3 s_ij s_jk s_ki equal: every triangle of S has the same sign, S is
  switching equivalent to +-(J - I), whose eigenvalues have multiplicities 1 and n - 1, so
  r = 1 (< f) or r = n - 1 (m = 1). Only m = 1 (the row of ones) works.

For small n the claims can be checked by an exhaustive search over Seidel matrices
(:func:`seidel_search`, one representative per switching class up to vertex order).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product
from math import isqrt, sqrt
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.checks import check_int
from ftpin.design import constructions as _con
from ftpin.design.result import Result
from ftpin.errors import DesignError
from ftpin.indices import relative_manipulabilities, worst_case_bound

__all__ = [
    "SEARCH_MAX_N",
    "EqualFTExistence",
    "EqualFTSummary",
    "candidate_redundancies",
    "check_mnf",
    "equal_ft_existence",
    "equal_ft_summary",
    "existence_table",
    "planar_sign_vectors",
    "seidel_eigenvalue_sum",
    "seidel_search",
]

IntArray = NDArray[np.int64]

_GERZON = "Gerzon's bound"


def check_mnf(m: object, n: object, f: object) -> tuple[int, int, int]:
    """(m, n, f) as ints: task dimension m >= 1, joints n > m, failures 1 <= f <= n - m.

    Raises:
        DesignError: A value is not an integer, n <= m (no redundancy), or f > n - m (fewer
            joints than task dimensions would remain).
    """
    mi = check_int(m, "task dimension m", 1)
    ni = check_int(n, "number of joints n", 1)
    if ni <= mi:
        raise DesignError(
            f"number of joints n = {ni} must exceed the task dimension m = {mi}: a failure "
            "tolerant design needs redundancy r = n - m >= 1"
        )
    fi = check_int(f, "number of failures f", 1)
    if fi > ni - mi:
        raise DesignError(
            f"f = {fi} failures leave {ni - fi} joints for a task of dimension m = {mi}: fewer "
            f"joints than task dimensions remain, so every relative manipulability is 0; "
            f"f must be at most r = n - m = {ni - mi}"
        )
    return mi, ni, fi


def seidel_eigenvalue_sum(m: int, r: int) -> float:
    """The dissertation's q = (r - m) sqrt((r + m - 1) / (m r)) (5.6), = (1 - 2a)/b (5.5).

    It is the sum of the two eigenvalues of the Seidel matrix S of an equally fault-tolerant
    m x (m + r) design (S^2 = q S + (n-1) I); an equal design for f = 2 needs it to be an
    integer (docs/theory.md §4).
    """
    return (r - m) * sqrt((r + m - 1) / (m * r))


def candidate_redundancies(m: int) -> tuple[int, ...]:
    """Redundancies r allowed by the dissertation's divisibility test: r divides m^2 (m - 1) (5.7).

    For m = 1 the test is void (every r divides 0); returns ``()`` then.
    """
    m = check_int(m, "task dimension m", 1)
    k = m * m * (m - 1)
    if k == 0:
        return ()
    return tuple(r for r in range(1, k + 1) if k % r == 0)


def _is_int(x: float, tol: float = 1e-9) -> bool:
    return abs(x - round(x)) <= tol


def _sum_two_squares(k: int) -> bool:
    return any(isqrt(k - a * a) ** 2 == k - a * a for a in range(isqrt(k) + 1))


def _odd_int(x: float) -> bool:
    return _is_int(x) and round(x) % 2 == 1


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class EqualFTExistence(Result):
    """Whether an m x n Jacobian equally fault tolerant to f failures exists, and why.

    Attributes:
        m: Task dimension.
        n: Number of joints.
        f: Number of simultaneous failures.
        r: Degree of redundancy n - m.
        exists: True, False, or None when the question is open (not decided by ftpin).
        status: ``"exists"``, ``"none"`` or ``"open"``.
        reason: One-paragraph answer a person can follow.
        steps: The reasoning, one statement per step, in order.
        candidates: r values passing the dissertation's divisibility test (5.7) (``()`` for m = 1).
        integer_candidates: Those of them for which q (5.6) is an integer.
        q: The dissertation's q (5.6) for this r (None when f = 1).
        construction: Name of the construction that realises it (see
            :func:`ftpin.design.constructions.has_seidel_construction`; ``"harmonic"`` for
            f = 1), or None.
        bound: The value every rho_S takes in an equal design, sqrt(C(r, f)/C(n, f)) (4.37).
        seidel_eigenvalues: (eigenvalue of multiplicity m, eigenvalue of multiplicity r) of
            the Seidel matrix a design would need (f >= 2), else None.
        check_error: For ``exists``: max ``|rho_S - bound|`` over all sets of the constructed
            design (the construction was run), else None.
        search: Result of the exhaustive Seidel search (:func:`seidel_search`) run as a
            second method for f = 2: ``"found"``, ``"none"``, or None when not run.
    """

    m: int
    n: int
    f: int
    r: int
    exists: bool | None
    status: str
    reason: str
    steps: tuple[str, ...]
    candidates: tuple[int, ...]
    integer_candidates: tuple[int, ...]
    q: float | None
    construction: str | None
    bound: float
    seidel_eigenvalues: tuple[float, float] | None
    check_error: float | None = None
    search: str | None = None

    def __str__(self) -> str:
        """Readable multi-line answer: the verdict and its numbered steps."""
        head = {
            "exists": "EXISTS",
            "none": "does NOT exist",
            "open": "is OPEN (not decided by ftpin)",
        }[self.status]
        lines = [
            f"Equally fault-tolerant {self.m} x {self.n} Jacobian (r = {self.r}) for "
            f"f = {self.f} failure(s): {head}.",
        ]
        lines += [f"  {i + 1}. {s}" for i, s in enumerate(self.steps)]
        if self.exists:
            lines.append(
                f"  every rho_S would equal sqrt(C({self.r},{self.f})/C({self.n},"
                f"{self.f})) = {self.bound:.6f}"
            )
        return "\n".join(lines)


@dataclass(frozen=True)
class EqualFTSummary(Result):
    """Equal fault tolerance for a task dimension m over every number of joints n.

    Attributes:
        m: Task dimension.
        f: Number of failures.
        exists: Whether some n works.
        n_exists: Every n for which an equal design exists (None: unbounded, all n > m + f - 1).
        n_open: Every n left open.
        reason: One-paragraph answer.
        candidates: r passing the divisibility test (5.7).
        integer_candidates: r with integer q (5.6).
        entries: The per-n answers that were examined (all n that survive the first tests).
    """

    m: int
    f: int
    exists: bool = field(init=False)
    n_exists: tuple[int, ...] | None
    n_open: tuple[int, ...]
    reason: str
    candidates: tuple[int, ...]
    integer_candidates: tuple[int, ...]
    entries: tuple[EqualFTExistence, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "exists", self.n_exists is None or bool(self.n_exists))

    def __str__(self) -> str:
        """Readable summary: the reason, then every examined answer."""
        return "\n\n".join([self.reason, *map(str, self.entries)])


# --------------------------------------------------------------------------- core decision
def _verify(m: int, n: int, f: int) -> float:
    J = _con.task_jacobian_from_null_space(_con.equal_ft_null_space(m, n, f))
    err = 0.0
    for k in range(1, f + 1):
        rho = relative_manipulabilities(J, k)
        err = max(err, float(np.max(np.abs(rho - worst_case_bound(n, m, k)))))
    return err


SEARCH_MAX_N: int = 20
"""Largest order for which :func:`equal_ft_existence` runs the exhaustive Seidel search."""


_Verdict = tuple[str, str, "str | None"]
"""What the reasoning concluded: (status ``"exists"``, ``"none"`` or ``"open"``, reason,
construction)."""


def equal_ft_existence(
    m: int, n: int, f: int = 2, *, verify: bool = True, search_max_n: int = SEARCH_MAX_N
) -> EqualFTExistence:
    """Decide whether an m x n Jacobian equally fault tolerant to f failures exists
    (docs/theory.md §4).

    Args:
        m: Task dimension, >= 1.
        n: Number of joints, > m.
        f: Number of simultaneous locked-joint failures, 1 <= f <= n - m.
        verify: For an ``exists`` answer, build the design and record the largest deviation
            of its relative manipulabilities from the bound in ``check_error``.
        search_max_n: For f = 2, m >= 2 and an integer q with n <= search_max_n, also run
            the exhaustive Seidel search (milliseconds for n <= 20) and record it in ``search``
            and in the steps. A disagreement with the theory raises (it would be a bug).

    Returns:
        The answer with its reasoning (see the module docstring for the mathematics).

    Raises:
        DesignError: m < 1, n <= m, or f outside 1..n - m (fewer joints than task
            dimensions would remain).
    """
    m, n, f = check_mnf(m, n, f)
    steps: list[str] = []
    if f == 1 or m == 1 or f >= 3:
        status, reason, construction = _decide_simple(m, n, f, steps)
    else:
        status, reason, construction = _decide_two(m, n, steps)
    exists = {"exists": True, "none": False, "open": None}[status]
    err = _verify(m, n, f) if (exists and verify and construction) else None
    searched: str | None = None
    q = None if f == 1 else seidel_eigenvalue_sum(m, n - m)
    if f == 2 and m >= 2 and q is not None and _is_int(q) and n <= search_max_n:
        found = seidel_search(n, round(q)) is not None
        searched = "found" if found else "none"
        if exists is not None and found != exists:  # pragma: no cover - would be a bug
            raise DesignError(
                f"internal inconsistency for (m, n) = ({m}, {n}): theory says "
                f"{status}, exhaustive search says {searched}"
            )
        steps.append(
            "Check: exhaustive search over Seidel matrices of order "
            f"{n} with S^2 = {round(q)} S + {n - 1} I " + ("finds one." if found else "finds none.")
        )
    cands = candidate_redundancies(m)
    return EqualFTExistence(
        m=m,
        n=n,
        f=f,
        r=n - m,
        exists=exists,
        status=status,
        reason=reason,
        steps=tuple(steps),
        candidates=cands,
        integer_candidates=tuple(c for c in cands if _is_int(seidel_eigenvalue_sum(m, c))),
        q=q,
        construction=construction,
        bound=worst_case_bound(n, m, f),
        seidel_eigenvalues=None if f == 1 else _con.seidel_eigenvalues(m, n),
        check_error=err,
        search=searched,
    )


def _decide_simple(m: int, n: int, f: int, steps: list[str]) -> _Verdict:
    """f = 1 (harmonic frames), m = 1 (the row of ones) and f >= 3 (Theorem 4)."""
    r = n - m
    if f == 1:
        steps.append(
            f"Equal tolerance to one failure needs only diag(P_N) = r/n = {r}/{n} "
            "(an equal-norm tight frame)."
        )
        steps.append("A real harmonic frame (cosine/sine columns) has it for every n > m.")
        bound = worst_case_bound(n, m, f)
        how = f"a harmonic-frame null space gives every rho_i = sqrt(r/n) = {bound:.6f}"
        return "exists", f"Exists for every n > m: {how}.", "harmonic"
    if m == 1:
        steps.append("m = 1: J = (1, ..., 1); P_N = I - (1/n) 1 1^T.")
        steps.append(
            "Every f x f principal minor is det(I - (1/n) 1 1^T) = 1 - f/n = "
            "C(n-1, f)/C(n, f): equal tolerance to every f <= n - 1."
        )
        how = "the row of ones (m = 1) is equally fault tolerant to every number of failures"
        return "exists", f"Exists: {how}.", "row-of-ones"
    steps.append(
        f"By Theorem 4 (dissertation ch. 5) equal tolerance to f = {f} implies equal "
        "tolerance to 2 and 3 failures, so P_N = a I + b S (5.3)."
    )
    steps.append(
        "Equal 3 x 3 principal minors a^3 - 3ab^2 + 2b^3 s_ij s_jk s_ki force every "
        "triangle of S to have the same sign: S is switching equivalent to +-(J - I)."
    )
    steps.append(
        "+-(J - I) has eigenvalue multiplicities 1 and n - 1, so r = 1 (< f) or m = 1; "
        f"here m = {m}."
    )
    why = f"no m >= 2 design is equally fault tolerant to {f} >= 3 failures (only m = 1 is)"
    return "none", f"no design: {why}.", None


def _decide_two(m: int, n: int, steps: list[str]) -> _Verdict:
    """f = 2, m >= 2, r >= 2: the integer test, parity, conference matrices or odd
    eigenvalues, Gerzon's bound, and the constructions ftpin has."""
    r = n - m
    lam_m, lam_r = _con.seidel_eigenvalues(m, n)
    q = seidel_eigenvalue_sum(m, r)
    steps.append(
        "Equal tolerance to two failures <=> P_N = a I + b S (5.3), a = r/n, "
        "|b| = sqrt(r m/(n-1))/n, S a Seidel matrix with eigenvalues "
        f"{lam_m:.4g} (x{m}) and {lam_r:.4g} (x{r}) <=> a real equiangular tight frame of "
        f"{n} vectors in R^{m} (and in R^{r})."
    )
    mm1 = m * m * (m - 1)
    if mm1 % r != 0 or not _is_int(q):
        steps.append(
            f"The dissertation's integer test: q = (r - m) sqrt((r+m-1)/(m r)) (5.6) = {q:.6g} "
            f"must be an integer (5.5), so r must divide m^2 (m-1) = {mm1} (5.7); "
            + (f"r = {r} does not divide it." if mm1 % r else "q is not an integer.")
        )
        reason = f"no design: the dissertation's integer test (5.5)-(5.7) fails (q = {q:.4g})."
        return "none", reason, None
    qi = round(q)
    steps.append(f"The dissertation's integer test (5.5)-(5.7) passes: q = {qi}.")
    if (qi - n) % 2 != 0:
        steps.append(
            f"Parity: q = n1 - n2 - 1 with n1 + n2 = n - 1 has the parity of n = {n}; q = {qi} "
            "does not."
        )
        reason = (
            f"no design: q = {qi} has the wrong parity for n = {n} (S^2 = q S + "
            "(n-1) I cannot hold for a +-1 matrix)."
        )
        return "none", reason, None
    steps.append(f"Parity: q = {qi} has the parity of n = {n}.")
    refused = _spectrum_refusal(m, n, lam_m, lam_r, steps)
    if refused is not None:
        return "none", refused, None
    g_m, g_r = m * (m + 1) // 2, r * (r + 1) // 2
    if n > g_m or n > g_r:
        dim, g = (m, g_m) if n > g_m else (r, g_r)
        steps.append(
            f"{_GERZON}: at most d(d+1)/2 equiangular lines exist in R^d; R^{dim} holds at most "
            f"{g} < n = {n}."
        )
        reason = f"no design: {_GERZON} (n <= {g} for lines in R^{dim}) is violated."
        return "none", reason, None
    steps.append(f"{_GERZON}: n = {n} <= m(m+1)/2 = {g_m} and <= r(r+1)/2 = {g_r}.")
    construction = _con.has_seidel_construction(m, n)
    if construction is not None:
        what = _CONSTRUCTIONS.get(construction, construction).format(n=n, p=n - 1)
        steps.append(f"Construction: {what}; ftpin builds it and checks every rho_S.")
        return "exists", f"Exists: {what}.", construction
    steps.append("All necessary conditions pass and ftpin has no construction for this case.")
    reason = (
        "Open: the necessary conditions pass; ftpin neither constructs nor "
        "excludes an equiangular tight frame here."
    )
    return "open", reason, None


_CONSTRUCTIONS = {
    "pentagon": "the dissertation's pentagon null space (5.8) (equivalently a Paley "
    "conference matrix of order 6 from GF(5))",
    "paley": "a symmetric Paley conference matrix of order {n} from GF({p}) "
    "(P_N = I/2 +- S/(2 sqrt(n-1)))",
    "clebsch": "the Seidel matrix of the Clebsch graph (eigenvalues 5 x6, -3 x10)",
    "triangular-T8": "the Seidel matrix of the triangular graph T(8) (eigenvalues 9 x7, -3 x21)",
    "simplex": "the simplex",
}


def _spectrum_refusal(m: int, n: int, lam_m: float, lam_r: float, steps: list[str]) -> str | None:
    """n = 2m: a symmetric conference matrix must exist; n != 2m: the Seidel eigenvalues
    must be odd integers. The reason there is no design, or None when these pass."""
    r = n - m
    if n == 2 * m:
        steps.append("n = 2m: q = 0, S^2 = (n - 1) I, S is a symmetric conference matrix.")
        if n % 4 != 2:
            steps.append(
                f"n = {n} = 0 (mod 4): normalise row 0 of S to +1; any two other rows then agree "
                "in 2t and disagree in 2t + 1 of the remaining n - 3 = 4t + 1 places, while "
                "equal row sums force an even number of disagreements -- no such S "
                "(symmetric conference matrices need n = 2 mod 4)."
            )
            return f"no design: no symmetric conference matrix of order {n} = 0 (mod 4) exists."
        if not _sum_two_squares(n - 1):
            steps.append(
                f"n - 1 = {n - 1} is not a sum of two squares: no symmetric conference matrix "
                "of order n (Belevitch 1950; van Lint & Seidel 1966)."
            )
            return f"no design: no symmetric conference matrix of order {n}."
        steps.append(f"n = {n} = 2 (mod 4) and n - 1 = {n - 1} is a sum of two squares.")
        return None
    if not (_odd_int(lam_m) and _odd_int(-lam_r)):
        steps.append(
            f"n != 2m: the eigenvalues {lam_m:.4g} (x{m}) and {lam_r:.4g} (x{r}) of S have "
            "different multiplicities, so they are rational, hence odd integers (Lemmens & "
            "Seidel 1973; Sustik, Tropp, Dhillon & Heath 2007) -- they are not."
        )
        return (
            "no design: the Seidel eigenvalues would have to be odd integers "
            f"and are {lam_m:.4g}, {lam_r:.4g}."
        )
    steps.append(
        f"n != 2m: the Seidel eigenvalues {round(lam_m)} and {round(lam_r)} are odd "
        "integers, as required."
    )
    return None


def equal_ft_summary(m: int, f: int = 2) -> EqualFTSummary:
    """Equal fault tolerance for task dimension m and f failures, over every n.

    For f = 2 and m >= 2 the candidates are finite: r must divide m^2 (m - 1) (5.7) and
    n <= m (m + 1)/2 (Gerzon), so every n is examined.

    Raises:
        DesignError: m < 1 or f < 1.
    """
    m = check_int(m, "task dimension m", 1)
    f = check_int(f, "number of failures f", 1)
    cands = candidate_redundancies(m)
    ints = tuple(c for c in cands if _is_int(seidel_eigenvalue_sum(m, c)))
    known: dict[str, Any] = {"m": m, "f": f, "n_open": (), "candidates": cands}
    known["integer_candidates"] = ints
    if f == 1 or m == 1:
        how = "(harmonic frames)." if f == 1 else "(the row of ones)."
        reason = f"m = {m}, f = {f}: an equal design exists for every n >= m + f {how}"
        entry = equal_ft_existence(m, m + f, f)
        return EqualFTSummary(**known, n_exists=None, reason=reason, entries=(entry,))
    if f >= 3:
        e = equal_ft_existence(m, m + f, f, verify=False)
        return EqualFTSummary(**known, n_exists=(), reason=e.reason, entries=(e,))
    entries = [equal_ft_existence(m, m + r, 2) for r in ints if r >= 2]
    n_ex = tuple(e.n for e in entries if e.status == "exists")
    known["n_open"] = tuple(e.n for e in entries if e.status == "open")
    parts = [
        f"m = {m}, f = 2: r must divide m^2 (m - 1) = {m * m * (m - 1)} (5.7): candidates r = "
        f"{', '.join(map(str, cands))}; q (5.6) is an integer only for r = "
        f"{', '.join(map(str, ints)) or 'none'}"
        + (" (r = 1 cannot tolerate two failures)" if 1 in ints else "")
        + "."
    ]
    parts += [f"r = {e.r} (n = {e.n}): {e.reason}" for e in entries]
    if n_ex:
        parts.append(f"Equal designs exist for n = {', '.join(map(str, n_ex))}.")
    elif not known["n_open"]:
        parts.append(f"No {m} x n Jacobian is equally fault tolerant to two failures, for any n.")
    return EqualFTSummary(**known, n_exists=n_ex, reason=" ".join(parts), entries=tuple(entries))


def existence_table(
    ms: range | tuple[int, ...] = range(2, 7), n_max: int = 20, fs: tuple[int, ...] = (1, 2, 3)
) -> tuple[EqualFTExistence, ...]:
    """Every (m, n, f) with m in ``ms``, m < n <= n_max and f in ``fs`` with f <= n - m."""
    pairs = ((m, n) for m in ms for n in range(m + 1, n_max + 1))
    return tuple(equal_ft_existence(m, n, f) for m, n in pairs for f in fs if f <= n - m)


# --------------------------------------------------------------------------- exhaustive search
def seidel_search(n: int, q: int, *, max_nodes: int = 2_000_000) -> IntArray | None:
    """Exhaustive search for a Seidel matrix S of order n with S^2 = q S + (n - 1) I.

    Such an S has exactly two eigenvalues with sum q; with q = (5.6) for (m, r) it is the
    Seidel matrix of an equally fault-tolerant m x (m + r) design. Every switching class
    has a member with row 0 all +1 and every solution can be reordered so that each row is
    non-increasing within the groups of later vertices not yet told apart, so only those
    are enumerated (row by row, with all constraints of completed row pairs checked).

    Args:
        n: Order, >= 2.
        q: Eigenvalue sum (integer).
        max_nodes: Give up (raise) after this many search nodes.

    Returns:
        A solution, or None when none exists (the search is exhaustive).

    Raises:
        DesignError: n < 2, or the search exceeded ``max_nodes``.
    """
    n = check_int(n, "order n", 2)
    S = np.zeros((n, n), dtype=np.int64)
    S[0, 1:] = 1
    S[1:, 0] = 1
    nodes = 0

    def candidates(i: int) -> IntArray:
        """Rows i (entries i+1..n-1) satisfying the row sum and the grouping order."""
        u = n - 1 - i
        known = int(S[i, 1:i].sum())
        need = q - known  # sum of the u unknown entries
        if (u - need) % 2 or not 0 <= (u - need) // 2 <= u:
            return np.zeros((0, u), dtype=np.int64)
        minus = (u - need) // 2
        hist = S[1:i, i + 1 :].T  # (u, i - 1): the earlier rows' entries of each later vertex
        groups: dict[bytes, list[int]] = {}
        for idx in range(u):
            groups.setdefault(hist[idx].tobytes(), []).append(idx)
        glist = list(groups.values())
        rows = []
        for counts in product(*(range(len(g) + 1) for g in glist)):
            if sum(counts) != minus:
                continue
            row = np.ones(u, dtype=np.int64)
            for g, c in zip(glist, counts, strict=True):
                row[g[len(g) - c :]] = -1
            rows.append(row)
        return np.array(rows, dtype=np.int64).reshape(len(rows), u)

    def dfs(i: int) -> bool:
        nonlocal nodes
        nodes += 1
        if nodes > max_nodes:
            raise DesignError(f"Seidel search of order {n} exceeded {max_nodes} nodes")
        if i == n:
            return True
        X = candidates(i)
        if len(X) and i > 1:
            ks = np.arange(1, i)
            # (S^2)_{ik} = 1 + sum_{l<i} S_il S_kl + sum_{l>i} S_il S_kl = q S_ik
            known = 1 + (S[ks, 1:i] * S[i, 1:i]).sum(axis=1)
            target = q * S[i, ks] - known
            ok = np.all(X @ S[ks, i + 1 :].T == target, axis=1)
            X = X[ok]
        for row in X:
            S[i, i + 1 :] = row
            S[i + 1 :, i] = row
            if dfs(i + 1):
                return True
        S[i, i + 1 :] = 0
        S[i + 1 :, i] = 0
        return False

    found = dfs(1)
    return S.copy() if found else None


def planar_sign_vectors(
    N: NDArray[np.float64], *, tol: float = 1e-9
) -> tuple[tuple[int, ...], ...]:
    """Sign vectors s in {+-1}^n with N^T s = 0: the planar arms a null space allows.

    A planar nR arm whose task includes the orientation has the row (1, ..., 1) in its
    Jacobian (every axis along +-z, i.e. the row s after column sign flips), so s must be
    orthogonal to the null space. Exhaustive over the 2^(n-1) sign vectors up to a global
    sign (n <= 20). For the dissertation's (5.8) none exists: no planar arm is equally fault
    tolerant to two failures with orientation in the task (the irrationality argument after (5.9)).

    Raises:
        DesignError: N is not an n x r matrix with n <= 20.
    """
    A = np.asarray(N, dtype=float)
    if A.ndim != 2 or not 2 <= A.shape[0] <= 20:
        raise DesignError(f"N must be an n x r matrix with 2 <= n <= 20; got shape {A.shape}")
    n = A.shape[0]
    k = np.arange(2 ** (n - 1))
    signs = 1 - 2 * ((k[:, None] >> np.arange(n - 1)) & 1)
    S = np.concatenate([np.ones((len(k), 1), dtype=np.int64), signs], axis=1)
    ok = np.max(np.abs(S @ A), axis=1) <= tol * sqrt(n)
    return tuple(tuple(int(x) for x in row) for row in S[ok])
