"""The structure family of a design: column permutations and sign flips (dissertation
sec. 5.4).

Permuting the columns of a Jacobian J (equivalently the rows of its null space N) and
negating columns keeps every relative manipulability (up to the relabelling of joints), but
in general gives a different manipulator. A serial arm's *structure* here is its sequence of
standard-DH link parameters (|alpha_i|, a_i) -- the angle and the distance between the
consecutive joint axes i and i+1 -- up to the sign-flip rule (negating column i shifts
alpha_{i-1} and alpha_i by 180 deg and negates theta_i and d_i, dissertation Table 5.6 -> 5.8;
docs/theory.md §5), so the twist is taken as the angle between the axes as undirected lines,
min(|alpha|, 180 - |alpha|) in [0, 90] deg. The last link's a is the distance from the last
axis to the tool point.

These follow from the lines alone: with unit axis z_i and moment m_i (the column, tool point
at the origin), the foot point p_i = z_i x m_i; the twist is arccos|z_i . z_j| and the
distance |(p_j - p_i) . (z_i x z_j)| / |z_i x z_j| (parallel axes: |(p_j - p_i) x z_i|);
the tool distance is |m_i|. A permutation's structure is then read from two n x n tables,
so permutations are handled in vectorised chunks: all n! of them up to 9! (n <= 9), else a
reproducible uniform sample (:func:`structure_family`; the result says which). Sign flips
never change the structure, so the n! 2^n variants fall into the classes of the
permutations. The dissertation's observation that a run j, j+1, ..., k kept in order keeps
the link parameters j+1..k-1 is immediate from this.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import chain, permutations
from math import factorial
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import check_int, permutation_and_signs
from ftpin.design.lines import design_matrix
from ftpin.design.result import Result
from ftpin.errors import DesignError
from ftpin.limits import MAX_FAMILY_ENTRIES, MAX_FAMILY_PERMUTATIONS, limit_error

__all__ = [
    "CHUNK",
    "DEFAULT_FAMILY_LIMIT",
    "DEFAULT_FAMILY_SAMPLES",
    "FamilyResult",
    "StructureGroup",
    "jacobian_variant",
    "line_tables",
    "structure_family",
    "structure_of",
]

FloatArray = NDArray[np.float64]

PARALLEL_TOL: float = 1e-9
"""|z_i x z_j| below this: the axes are treated as parallel."""


def _lines(J: ArrayLike, tol: float = 1e-6) -> tuple[FloatArray, FloatArray]:
    """(moments, unit axes) of a 6 x n Jacobian of revolute joint lines, n >= 2."""
    hint = (
        " (the structure family needs the 6 x n spatial Jacobian of joint lines; complete a "
        "3 x n design first, e.g. with ftpin.design.complete_jacobian)"
    )
    A = design_matrix(J, "the Jacobian", 6, hint)
    if A.shape[1] < 2:
        raise DesignError(f"a structure family needs at least 2 joints; got {A.shape[1]}")
    m, z = A[:3], A[3:]
    zn, mz = np.linalg.norm(z, axis=0), (m * z).sum(axis=0)
    for j in np.flatnonzero((zn < tol) | (np.abs(zn - 1) > tol) | (np.abs(mz) > tol))[:1]:
        if zn[j] < tol:
            raise DesignError(
                f"column {j + 1} is a prismatic joint (zero angular part); the structure family "
                "handles revolute joint lines only"
            )
        raise DesignError(
            f"column {j + 1} is not a revolute joint line (|z| = {zn[j]:.6g}, "
            f"m.z = {mz[j]:.3g}; need |z| = 1 and m.z = 0 within {tol:g})"
        )
    return m, z / zn


def line_tables(J: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Pairwise line geometry of the columns of a 6 x n spatial Jacobian.

    Returns:
        (twist, distance, tool): twist[i, j] = angle between axes i and j as undirected
        lines [deg, 0..90]; distance[i, j] = distance between the axis lines [m];
        tool[i] = distance from axis i to the tool point [m].

    Raises:
        DesignError: Not 6 x n, non-finite, or a column that is not a revolute joint line.
    """
    m, z = _lines(J)
    p = np.cross(z.T, m.T)  # (n, 3) foot points p_i = z_i x m_i
    zz = z.T
    cos = np.clip(np.abs(zz @ zz.T), 0.0, 1.0)
    twist = np.degrees(np.arccos(cos))
    cr = np.cross(zz[:, None, :], zz[None, :, :])  # (n, n, 3)
    s = np.linalg.norm(cr, axis=-1)
    dp = p[None, :, :] - p[:, None, :]
    skew = np.abs(np.einsum("ijk,ijk->ij", dp, cr)) / np.where(s > PARALLEL_TOL, s, 1.0)
    par = np.linalg.norm(np.cross(dp, zz[:, None, :]), axis=-1)
    distance = np.where(s > PARALLEL_TOL, skew, par)
    tool = np.linalg.norm(m, axis=0)
    return twist, distance, tool


def structure_of(J: ArrayLike, perm: Sequence[int] | None = None) -> FloatArray:
    """(|alpha_i| folded [deg], a_i [m]) of each link of J[:, perm], shape (n, 2).

    Row n-1 is (0, distance of the last axis from the tool point).
    """
    tables = line_tables(J)
    n = len(tables[2])
    p = np.arange(n) if perm is None else permutation_and_signs(perm, None, n)[0]
    return _links(_keys(tables, p[None, :]))[0]


def _keys(tables: tuple[FloatArray, FloatArray, FloatArray], P: NDArray[np.intp]) -> FloatArray:
    """(K, 2n - 1) structures of the K permutations P (rows): the n - 1 twists, the n - 1
    distances of consecutive axes, and the last axis' tool distance."""
    twist, dist, tool = tables
    a, b = P[:, :-1], P[:, 1:]
    return np.concatenate([twist[a, b], dist[a, b], tool[P[:, -1]][:, None]], axis=1)


def _links(keys: FloatArray) -> FloatArray:
    """(K, n, 2) the structures of :func:`_keys` as (|alpha_i|, a_i) per link (last: (0, tool
    distance))."""
    n = (keys.shape[1] + 1) // 2
    links = np.zeros((len(keys), n, 2))
    links[:, :-1, 0], links[:, :-1, 1] = keys[:, : n - 1], keys[:, n - 1 : -1]
    links[:, -1, 1] = keys[:, -1]
    return links


def jacobian_variant(
    J: ArrayLike, perm: Sequence[int], signs: Sequence[int] | None = None
) -> FloatArray:
    """J[:, perm] with column k multiplied by signs[k]: same fault tolerance, another arm."""
    A = design_matrix(J, "the Jacobian")
    p, s = permutation_and_signs(perm, signs, A.shape[1])
    return A[:, p] * s[None, :]


@dataclass(frozen=True)
class StructureGroup:
    """One distinct structure.

    Attributes:
        links: (n, 2) folded ``|alpha_i|`` [deg] and a_i [m] per link (last: tool distance).
        permutations: Number of column permutations with this structure.
        variants: Permutations times the 2^n sign flips.
        representative: The first such permutation (lexicographic).
    """

    links: FloatArray
    permutations: int
    variants: int
    representative: tuple[int, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "alpha_deg": self.links[:, 0].tolist(),
            "a": self.links[:, 1].tolist(),
            "permutations": self.permutations,
            "variants": self.variants,
            "representative": list(self.representative),
        }


@dataclass(frozen=True)
class FamilyResult(Result):
    """Column permutations and sign flips of a design, grouped into structures.

    Attributes:
        n: Joints.
        variants: n! 2^n column permutations with sign flips.
        permutations: n!.
        structures: Number of distinct structures among the examined permutations.
        decimals: Rounding used to compare parameters (degrees and metres).
        method: ``"enumerated"`` (every permutation) or ``"sampled"`` (``examined`` distinct
            permutations drawn uniformly with ``seed``; counts are among those).
        examined: Distinct permutations examined (n! when enumerated).
        seed: The random seed of a sampled family (None when enumerated).
        limit: The bound on ``groups`` (None: every structure found).
        groups: The structures, most frequent first, at most ``limit`` of them.
    """

    n: int
    variants: int
    permutations: int
    structures: int
    decimals: int
    method: str
    examined: int
    seed: int | None
    limit: int | None
    groups: tuple[StructureGroup, ...]

    def summary(self) -> str:
        """One line: how many variants and permutations form how many structures."""
        if self.method == "enumerated":
            return (
                f"{self.variants} variants ({self.permutations} column permutations x "
                f"2^{self.n} sign flips) form {self.structures} distinct structures (|alpha|, "
                "a per link; sign flips never change the structure)."
            )
        return (
            f"sampled {self.examined} of the {self.n}! = {self.permutations} column "
            f"permutations (seed {self.seed}; x 2^{self.n} sign flips, which never change the "
            f"structure): {self.structures} distinct structures among them; counts are "
            "within the sample."
        )

    def __str__(self) -> str:
        """The :meth:`summary` line, then every structure held (the most frequent first)."""
        lines = [self.summary()]
        for g in self.groups:
            al = " ".join(f"{x:7.2f}" for x in g.links[:-1, 0])
            aa = " ".join(f"{x:7.4f}" for x in g.links[:, 1])
            lines.append(f"  x{g.permutations:<6d} e.g. perm {list(g.representative)}")
            lines.append(f"           |alpha| [deg] {al}")
            lines.append(f"           a [m]         {aa}")
        if self.structures > len(self.groups):
            lines.append(f"  ... {self.structures - len(self.groups)} more")
        return "\n".join(lines)


CHUNK: int = 65_536
"""Permutations whose structures are computed in one vectorised pass."""

DEFAULT_FAMILY_SAMPLES: int = 100_000
"""Permutations sampled when a design has too many to enumerate."""

DEFAULT_FAMILY_LIMIT: int = 1_000
"""Structures a family returns unless asked for another number (or None: all)."""


def _rows_as_void(A: NDArray[Any]) -> NDArray[Any]:
    """Each row of a C-contiguous 2-D array as one opaque item: a 1-D unique or sort over
    them is a few times faster than ``np.unique(axis=0)``."""
    A = np.ascontiguousarray(A)
    return A.view(np.dtype((np.void, A.dtype.itemsize * A.shape[1]))).ravel()


def _sampled(n: int, samples: int, seed: int) -> NDArray[np.intp]:
    """``samples`` distinct permutations drawn uniformly (deterministic given ``seed``), in
    lexicographic order."""
    rng = np.random.default_rng(seed)
    P = np.empty((0, n), dtype=np.intp)
    while len(P) < samples:
        k = samples - len(P)
        draw = rng.permuted(np.tile(np.arange(n, dtype=np.intp), (k, 1)), axis=1)
        P = np.concatenate([P, draw])
        _, keep = np.unique(_rows_as_void(P), return_index=True)
        P = P[np.sort(keep)]  # drop repeats, keep the order of drawing
    return P[np.lexsort(P.T[::-1])]


def _family_method(
    n: int, method: str, samples: int | None, seed: int
) -> tuple[str, NDArray[np.intp]]:
    """(method, the permutations in lexicographic order, one per row) for a family of n
    joints."""
    if method not in ("auto", "enumerate", "sample"):
        raise DesignError(f"unknown family method {method!r}; valid: auto, enumerate, sample")
    total = factorial(n)
    if samples is not None:
        samples = check_int(samples, "samples", 1, limit="MAX_FAMILY_SAMPLES", unit="permutations")
    if method == "enumerate" and total > MAX_FAMILY_PERMUTATIONS:
        raise DesignError(
            f"{n}! = {total} permutations are too many to enumerate (over "
            f"ftpin.limits.MAX_FAMILY_PERMUTATIONS = {MAX_FAMILY_PERMUTATIONS}); sample them "
            "instead (method='sample', with samples and seed)"
        )
    if method == "sample" or (method == "auto" and total > MAX_FAMILY_PERMUTATIONS):
        k = DEFAULT_FAMILY_SAMPLES if samples is None else samples
        if k * n > MAX_FAMILY_ENTRIES:
            raise limit_error(
                f"{k} sampled permutations of {n} joints",
                k * n,
                "MAX_FAMILY_ENTRIES",
                unit="entries",
                hint=f"sample at most {MAX_FAMILY_ENTRIES // n} permutations",
            )
        if k < total:
            return "sampled", _sampled(n, k, seed)
    every = chain.from_iterable(permutations(range(n)))
    return "enumerated", np.fromiter(every, dtype=np.intp, count=total * n).reshape(total, n)


def structure_family(
    J: ArrayLike,
    *,
    decimals: int = 6,
    limit: int | None = DEFAULT_FAMILY_LIMIT,
    method: str = "auto",
    samples: int | None = None,
    seed: int = 0,
) -> FamilyResult:
    """Group the column permutations and sign flips of a 6 x n design into structures.

    Up to :data:`ftpin.limits.MAX_FAMILY_PERMUTATIONS` (9!) permutations are enumerated;
    a larger family is sampled: ``samples`` distinct permutations drawn uniformly with the
    random ``seed`` (reproducible; the result says which). Work and memory are bounded by
    the number of permutations examined (computed in chunks of :data:`CHUNK`); ``limit``
    bounds the structures returned (the most frequent).

    Args:
        J: (6, n) spatial Jacobian of revolute joint lines, n <=
            :data:`ftpin.limits.MAX_FAMILY_JOINTS`.
        decimals: Parameters are compared after rounding to this many decimals (deg, m),
            0..12.
        limit: Return at most this many structures, the most frequent (1 ..
            :data:`ftpin.limits.MAX_FAMILY_GROUPS`; default :data:`DEFAULT_FAMILY_LIMIT`;
            None: all found).
        method: ``"auto"`` (enumerate when n! <= MAX_FAMILY_PERMUTATIONS, else sample),
            ``"enumerate"`` or ``"sample"``.
        samples: Permutations to sample (default :data:`DEFAULT_FAMILY_SAMPLES`, at most
            :data:`ftpin.limits.MAX_FAMILY_SAMPLES`); as many as n! means all.
        seed: Random seed of the sample (integer >= 0).

    Raises:
        DesignError: Not 6 x n revolute lines, a bad decimals, limit, method or seed, or
            ``method="enumerate"`` with more than MAX_FAMILY_PERMUTATIONS permutations.
        ftpin.limits.LimitError: n, samples (or samples x n) or limit over their bounds in
            :mod:`ftpin.limits` (checked before any work).
    """
    decimals = check_int(decimals, "decimals", 0, maximum=12)
    if limit is not None:
        limit = check_int(limit, "limit", 1, limit="MAX_FAMILY_GROUPS", unit="structures")
    seed = check_int(seed, "seed", 0)
    tables = line_tables(J)
    n = len(tables[2])
    check_int(n, "the structure family's number of joints", 2, limit="MAX_FAMILY_JOINTS")
    kind, allp = _family_method(n, method, samples, seed)
    chunks = (allp[i : i + CHUNK] for i in range(0, len(allp), CHUNK))
    allk = np.concatenate([np.round(_keys(tables, P), decimals) + 0.0 for P in chunks])
    _, first, counts = np.unique(_rows_as_void(allk), return_index=True, return_counts=True)
    shown = np.lexsort((first, -counts))[:limit]  # most frequent first, then the first seen
    links = _links(allk[first[shown]])
    groups = [
        StructureGroup(links=L, permutations=c, variants=c * 2**n, representative=tuple(r))
        for L, c, r in zip(links, counts[shown].tolist(), allp[first[shown]].tolist(), strict=True)
    ]
    seed_used = seed if kind == "sampled" else None
    total = factorial(n)
    facts = (n, total * 2**n, total, len(counts), decimals, kind, len(allp), seed_used, limit)
    return FamilyResult(*facts, tuple(groups))
