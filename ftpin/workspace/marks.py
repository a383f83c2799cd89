"""Mark tables of the general workspace method: lock-angle keys and OR-reductions.

docs/theory.md §7.3. A sample q marks the pair (cell of x(q), bins of its lock angles q_F)
in the table of failure set F; :func:`lock_keys` turns cells and angles into table keys,
:func:`required_bins` says which bins must be marked, and :class:`PackedMarks` /
:class:`WordMarks` OR the chunks' marks together (packed bits, or ``uint64`` words of
azimuth bitmasks for the cylinder tables of :mod:`ftpin.workspace.cylinder`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.workspace.limits import JointLimits

__all__ = [
    "PackedMarks",
    "WordMarks",
    "lock_keys",
    "required_bins",
    "sample_share",
    "worst_bins",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def lock_keys(
    art: JointLimits,
    joints: tuple[int, ...],
    bins: tuple[int, ...],
    base: NDArray[np.int64],
    Q: FloatArray,
) -> tuple[NDArray[np.int64], BoolArray]:
    """Table keys (cell, lock bins) of samples, and which samples count.

    Joint k's B bins of width Δ = span(A_k) / B cover A_k, and one more bin on each side,
    [a - Δ, a] and [b, b + Δ] (cut at the physical limits): a cell meets W_k(θ) for θ in
    both [a - Δ, a] and [a, a + Δ] only if the set of its lock angles reaches a itself (when
    that set is an interval), so the ends of A_k are tested exactly rather than within a bin.
    """
    lo, hi = art.lo, art.hi
    ok = base >= 0
    key = base.copy()
    for k, b in zip(joints, bins, strict=True):
        q = Q[:, k]
        d = (hi[k] - lo[k]) / b
        ok &= (q >= lo[k] - d) & (q <= hi[k] + d)
        kb = np.clip(np.floor((q - (lo[k] - d)) / d).astype(np.int64), 0, b + 1)
        key = key * (b + 2) + kb
    return key, ok


def required_bins(
    art: JointLimits, phys: JointLimits, joints: tuple[int, ...], bins: tuple[int, ...]
) -> BoolArray:
    """Table bins that must be marked: all but the outer bins that lie beyond Φ."""
    req = np.ones(1, dtype=bool)
    for k, b in zip(joints, bins, strict=True):
        r = np.ones(b + 2, dtype=bool)
        tol = 1e-9 * max(1.0, abs(phys.upper[k] - phys.lower[k]))
        r[0] = art.lower[k] - phys.lower[k] > tol
        r[-1] = phys.upper[k] - art.upper[k] > tol
        req = np.logical_and.outer(req, r).reshape(-1)
    return req


class PackedMarks:
    """OR-reduction of packed marks, with a snapshot after the first half of the chunks."""

    def __init__(self, sizes: Sequence[int], chunks: int) -> None:
        self.packed = [np.zeros((s + 7) // 8, dtype=np.uint8) for s in sizes]
        self.sizes = list(sizes)
        self.half_at = (chunks - 1) // 2
        self.half: list[BoolArray] = []
        self.fk = 0.0
        self.other = 0.0

    def __call__(self, i: int, res: tuple[list[Any], float, float]) -> None:
        """Reduce the result ``res`` of chunk ``i``: (marks per table, FK [s], other [s])."""
        t0 = time.perf_counter()
        for acc, part in zip(self.packed, res[0], strict=True):
            acc |= part
        if i == self.half_at:
            self.half = self.unpacked()
        self.fk += res[1]
        self.other += res[2] + time.perf_counter() - t0

    def unpacked(self) -> list[BoolArray]:
        """The tables as booleans."""
        return [
            np.unpackbits(a, count=s).astype(bool)
            for a, s in zip(self.packed, self.sizes, strict=True)
        ]


class WordMarks:
    """OR-reduction of (word ids, bits) marks into ``uint64`` tables (cylinder chunks)."""

    def __init__(self, sizes: Sequence[int]) -> None:
        self.tables = [np.zeros(s, dtype=np.uint64) for s in sizes]
        self.fk = 0.0
        self.other = 0.0

    def __call__(self, i: int, res: tuple[list[Any], float, float]) -> None:
        """Reduce the result ``res`` of chunk ``i``: (marks per table, FK [s], other [s])."""
        t0 = time.perf_counter()
        for table, (words, bits) in zip(self.tables, res[0], strict=True):
            table[words] |= bits  # the word ids of one chunk are unique
        self.fk += res[1]
        self.other += res[2] + time.perf_counter() - t0

    def unpacked(self) -> list[Any]:
        """The tables (words)."""
        return self.tables


def worst_bins(
    art: JointLimits,
    phys: JointLimits,
    joint_sets: Sequence[tuple[int, ...]],
    bins: Sequence[tuple[int, ...]],
) -> float:
    """The largest lock-bin count per unit of sampling share over ``joint_sets``."""
    return max(
        int(np.prod(np.add(b, 2))) / sample_share(art, phys, js)
        for js, b in zip(joint_sets, bins, strict=True)
    )


def sample_share(art: JointLimits, phys: JointLimits, joints: tuple[int, ...]) -> float:
    """Probability that a sample of Φ has q_F ∈ A_F."""
    out = 1.0
    for k in joints:
        out *= (art.upper[k] - art.lower[k]) / (phys.upper[k] - phys.lower[k])
    return out
