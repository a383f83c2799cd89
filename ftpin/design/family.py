"""The structure family of a design: column permutations and sign flips (dissertation sec. 5.4).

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
so every one of the n! permutations is handled in one vectorised pass (n <= 9); sign flips
never change the structure, so the n! 2^n variants fall into the classes of the
permutations. The dissertation's observation that a run j, j+1, ..., k kept in order keeps the link
parameters j+1..k-1 is immediate from this.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import permutations
from math import factorial
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import float_array
from ftpin.errors import DesignError

__all__ = [
    "MAX_FAMILY_JOINTS",
    "FamilyResult",
    "StructureGroup",
    "jacobian_variant",
    "line_tables",
    "structure_family",
    "structure_of",
]

FloatArray = NDArray[np.float64]

MAX_FAMILY_JOINTS: int = 9
"""Largest n whose n! permutations are enumerated (9! = 362880)."""

PARALLEL_TOL: float = 1e-9
"""|z_i x z_j| below this: the axes are treated as parallel."""


def _lines(J: ArrayLike, tol: float = 1e-6) -> tuple[FloatArray, FloatArray]:
    A = float_array(J, "the Jacobian")
    if A.ndim != 2 or A.shape[0] != 6:
        raise DesignError(
            f"the structure family needs the 6 x n spatial Jacobian of joint lines; got shape "
            f"{A.shape} (complete a 3 x n design first, e.g. with ftpin.design.realize)"
        )
    if not np.all(np.isfinite(A)):
        raise DesignError("the Jacobian has non-finite entries")
    n = A.shape[1]
    if n < 2:
        raise DesignError(f"a structure family needs at least 2 joints; got {n}")
    m, z = A[:3], A[3:]
    zn = np.linalg.norm(z, axis=0)
    for j in range(n):
        if zn[j] < tol:
            raise DesignError(
                f"column {j + 1} is a prismatic joint (zero angular part); the structure family "
                "handles revolute joint lines only"
            )
        if abs(zn[j] - 1) > tol or abs(float(m[:, j] @ z[:, j])) > tol:
            raise DesignError(
                f"column {j + 1} is not a revolute joint line (|z| = {zn[j]:.6g}, "
                f"m.z = {float(m[:, j] @ z[:, j]):.3g}; need |z| = 1 and m.z = 0 within {tol:g})"
            )
    z = z / zn
    return m, z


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
    twist, dist, tool = line_tables(J)
    n = twist.shape[0]
    p = np.arange(n) if perm is None else np.asarray(perm)
    if sorted(p.tolist()) != list(range(n)):
        raise DesignError(f"perm must be a permutation of 0..{n - 1}; got {list(p)}")
    out = np.zeros((n, 2))
    out[:-1, 0] = twist[p[:-1], p[1:]]
    out[:-1, 1] = dist[p[:-1], p[1:]]
    out[-1, 1] = tool[p[-1]]
    return out


def jacobian_variant(
    J: ArrayLike, perm: Sequence[int], signs: Sequence[int] | None = None
) -> FloatArray:
    """J[:, perm] with column k multiplied by signs[k]: same fault tolerance, another arm."""
    A = float_array(J, "the Jacobian")
    if A.ndim != 2:
        raise DesignError(f"a Jacobian is 2-D (rows x joints); got shape {A.shape}")
    n = A.shape[1]
    p = np.asarray(perm)
    if p.shape != (n,) or sorted(p.tolist()) != list(range(n)):
        raise DesignError(f"perm must be a permutation of 0..{n - 1}; got {list(perm)}")
    s = np.ones(n) if signs is None else np.asarray(signs, dtype=float)
    if s.shape != (n,) or not np.all(np.abs(s) == 1):
        raise DesignError(f"signs must be {n} values, each +1 or -1; got {signs}")
    return A[:, p] * s[None, :]


@dataclass(frozen=True)
class StructureGroup:
    """One distinct structure.

    Attributes:
        links: (n, 2) folded |alpha_i| [deg] and a_i [m] per link (last: tool distance).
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
class FamilyResult:
    """All column permutations and sign flips of a design, grouped into structures.

    Attributes:
        n: Joints.
        variants: n! 2^n column permutations with sign flips.
        permutations: n!.
        structures: Number of distinct structures.
        groups: The structures, most frequent first.
        decimals: Rounding used to compare parameters (degrees and metres).
    """

    n: int
    variants: int
    permutations: int
    structures: int
    groups: tuple[StructureGroup, ...]
    decimals: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "n": self.n,
            "variants": self.variants,
            "permutations": self.permutations,
            "structures": self.structures,
            "decimals": self.decimals,
            "groups": [g.to_dict() for g in self.groups],
        }

    def text(self, limit: int = 10) -> str:
        """Readable summary (the ``limit`` most frequent structures)."""
        lines = [
            f"{self.variants} variants ({self.permutations} column permutations x 2^{self.n} "
            f"sign flips) form {self.structures} distinct structures (|alpha|, a per link; "
            "sign flips never change the structure)."
        ]
        for g in self.groups[:limit]:
            al = " ".join(f"{x:7.2f}" for x in g.links[:-1, 0])
            aa = " ".join(f"{x:7.4f}" for x in g.links[:, 1])
            lines.append(f"  x{g.permutations:<6d} e.g. perm {list(g.representative)}")
            lines.append(f"           |alpha| [deg] {al}")
            lines.append(f"           a [m]         {aa}")
        if len(self.groups) > limit:
            lines.append(f"  ... {len(self.groups) - limit} more")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.text()


def structure_family(J: ArrayLike, *, decimals: int = 6) -> FamilyResult:
    """Group every column permutation and sign flip of a 6 x n design into structures.

    Args:
        J: (6, n) spatial Jacobian of revolute joint lines, n <= :data:`MAX_FAMILY_JOINTS`.
        decimals: Parameters are compared after rounding to this many decimals (deg, m).

    Raises:
        DesignError: Not 6 x n revolute lines, or n too large to enumerate.
    """
    twist, dist, tool = line_tables(J)
    n = twist.shape[0]
    if n > MAX_FAMILY_JOINTS:
        raise DesignError(
            f"{n}! = {factorial(n)} permutations are too many to enumerate; the structure "
            f"family handles n <= {MAX_FAMILY_JOINTS}"
        )
    P = np.array(list(permutations(range(n))), dtype=np.intp)
    a, b = P[:, :-1], P[:, 1:]
    keys = np.concatenate([twist[a, b], dist[a, b], tool[P[:, -1]][:, None]], axis=1)
    keys = np.round(keys, decimals) + 0.0  # + 0.0 turns -0.0 into 0.0
    uniq, first, inverse, counts = np.unique(
        keys, axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    order = np.lexsort((first, -counts))
    flips = 2**n
    groups = []
    for k in order:
        row = uniq[k]
        links = np.zeros((n, 2))
        links[:-1, 0] = row[: n - 1]
        links[:-1, 1] = row[n - 1 : 2 * (n - 1)]
        links[-1, 1] = row[-1]
        groups.append(
            StructureGroup(
                links=links,
                permutations=int(counts[k]),
                variants=int(counts[k]) * flips,
                representative=tuple(int(x) for x in P[first[k]]),
            )
        )
    del inverse
    return FamilyResult(
        n=n,
        variants=len(P) * flips,
        permutations=len(P),
        structures=len(uniq),
        groups=tuple(groups),
        decimals=decimals,
    )
