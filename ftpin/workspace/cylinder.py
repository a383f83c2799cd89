"""Cylindrical mark tables about the base axis: rings and azimuth bitmasks.

docs/theory.md §7.3. When the first joint is revolute with its axis fixed in the world
(:attr:`KinematicChain.base_axis`) and normal to the task plane (or the task is 3-D), every
set the arm reaches with that joint healthy is swept by it:

    x(q_0, q_rest) = c + Rot(a, q_0) (x(0, q_rest) - c),

so in cylindrical coordinates about the axis (ρ distance from it, z height along it,
φ azimuth) a point x = (ρ, φ, z) is reached with q_0 ∈ [a_0, b_0] iff some point
(ρ, φ', z) of the set reached with q_0 = 0 has φ − φ' ∈ [a_0, b_0] (mod 2π).

A table therefore keys the q_0 = 0 samples by their *ring* (a cell of (ρ[, z]) of edge
:attr:`Cylinder.step`) and their azimuth bin (:attr:`Cylinder.azimuths` bins over the
circle, a multiple of 64, so a ring's azimuths are a bitmask of whole ``uint64`` words), and
:func:`Cylinder.sweep` turns each bitmask into the azimuths reached over the base range (a
cyclic dilation of the bitmask by the range, in log₂ steps of shifted ORs). A cell is then
tested by its centre's ring and azimuth bin. The azimuth bins add an over-approximation of
at most one bin on each side of the swept range: an arc of ρ_max · 2π / n_φ ≤ the ring step
at the outer radius. For a full-circle range the sweep is "any azimuth marked".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["WORD_BITS", "Cylinder", "pack_bits"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
WordArray = NDArray[np.uint64]

WORD_BITS = 64
"""Azimuth bins per ``uint64`` word."""


def pack_bits(keys: IntArray) -> tuple[IntArray, WordArray]:
    """Word ids and OR-ed bits of bit ``keys`` (bit k is bit k % 64 of word k // 64).

    The pairs are unique by word and sorted, so ``table[words] |= bits`` sets them all.
    """
    k = np.asarray(keys, dtype=np.int64)
    if k.size and int(k.max()) < 2**32:  # sorting 32-bit keys is about 3 times faster
        k = np.sort(k.astype(np.uint32)).astype(np.int64)
    else:
        k = np.sort(k)
    words = k >> 6
    bits = np.left_shift(np.uint64(1), (k & 63).astype(np.uint64))
    if k.size == 0:
        return words, bits
    start = np.flatnonzero(np.r_[True, words[1:] != words[:-1]])
    return words[start], np.bitwise_or.reduceat(bits, start)


@dataclass(frozen=True)
class Cylinder:
    """Rings and azimuth bins about the base axis.

    Attributes:
        point: A point on the axis [m] (world).
        axis: Unit axis (world).
        u: Unit direction of azimuth 0 (normal to the axis); azimuth π/2 is ``axis × u``.
        step: Ring edge [m] (in ρ and z).
        shape: Rings per coordinate: ``(n_ρ,)`` for a 2-D task, ``(n_ρ, n_z)`` for 3-D
            (z cells centred on the axis point).
        azimuths: Azimuth bins over the circle (a multiple of :data:`WORD_BITS`).
    """

    point: FloatArray
    axis: FloatArray
    u: FloatArray
    step: float
    shape: tuple[int, ...]
    azimuths: int

    @classmethod
    def around(
        cls, point: FloatArray, axis: FloatArray, radius: float, step: float, dim: int
    ) -> Cylinder:
        """Rings covering the ball of ``radius`` [m] about ``point``, azimuth arcs <= ``step``
        at that radius."""
        a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        e = np.eye(3)[int(np.argmin(np.abs(a)))]
        u = e - (e @ a) * a
        u /= np.linalg.norm(u)
        nr = math.ceil(radius / step) + 1
        shape = (nr,) if dim == 2 else (nr, 2 * nr)
        words = max(1, math.ceil(2 * math.pi * radius / step / WORD_BITS))
        return cls(np.asarray(point, dtype=float), a, u, float(step), shape, words * WORD_BITS)

    @property
    def rings(self) -> int:
        """Number of rings."""
        return int(np.prod(self.shape))

    @property
    def words(self) -> int:
        """``uint64`` words of one ring's azimuth bitmask."""
        return self.azimuths // WORD_BITS

    @property
    def bin_width(self) -> float:
        """Angle of one azimuth bin [rad]."""
        return 2 * math.pi / self.azimuths

    def keys(self, P: FloatArray) -> tuple[IntArray, IntArray]:
        """Ring ids (-1 outside the table) and azimuth bins of world points P (N, 3)."""
        v = [P[:, i] - self.point[i] for i in range(3)]
        z, x, y = (_dot(e, v) for e in (self.axis, self.u, np.cross(self.axis, self.u)))
        rho = np.sqrt(x * x + y * y)  # u, axis x u and the axis are orthonormal
        ir = (rho * (1.0 / self.step)).astype(np.int64)  # rho >= 0: truncation is floor
        ok = ir < self.shape[0]
        ring = ir
        if len(self.shape) == 2:
            iz = np.floor(z * (1.0 / self.step)).astype(np.int64) + self.shape[1] // 2
            ok &= (iz >= 0) & (iz < self.shape[1])
            ring = ir * self.shape[1] + iz
        # float32 atan2 (several times faster than float64; error ~1e-7 rad << a bin)
        phi = np.arctan2(y.astype(np.float32), x.astype(np.float32)).astype(np.float64)
        az = np.floor(phi * (1.0 / self.bin_width)).astype(np.int64) % self.azimuths
        return np.where(ok, ring, -1), az

    def rows(self, points: FloatArray) -> IntArray:
        """Ring id -> table row, numbering the rings of world ``points`` (N, 3); -1 for the
        other rings."""
        ring = self.keys(points)[0]
        used = np.unique(ring[ring >= 0])
        rows = np.full(self.rings, -1, dtype=np.int64)
        rows[used] = np.arange(used.size)
        return rows

    def sweep(self, masks: WordArray, lower: float, upper: float) -> WordArray:
        """Azimuths reached from the marked ones by base angles in [lower, upper] [rad].

        Args:
            masks: (..., :attr:`words`) azimuth bitmasks of the q_0 = 0 set.
            lower, upper: The base joint's range.

        Returns:
            Bitmasks of the bins j that some marked bin j' reaches: a base angle in the range
            and a pair of angles in bins j and j' differ by it, i.e. j − j' ∈
            [⌊lower/δ⌋, ⌈upper/δ⌉] (δ :attr:`bin_width`).
        """
        d_lo = math.floor(lower / self.bin_width)
        d_hi = math.ceil(upper / self.bin_width)
        length = d_hi - d_lo + 1
        if length >= self.azimuths:
            full = np.any(masks != 0, axis=-1, keepdims=True)
            return np.where(full, ~np.uint64(0), np.uint64(0)).repeat(self.words, axis=-1)
        acc = masks.copy()
        span = 1
        while span < length:
            step = min(span, length - span)
            acc |= self._roll(acc, step)
            span += step
        return self._roll(acc, d_lo % self.azimuths)

    def _roll(self, m: WordArray, s: int) -> WordArray:
        """Cyclic shift of the bitmasks by ``s`` bins (bin i moves to bin i + s)."""
        q, t = divmod(s, WORD_BITS)
        r = np.roll(m, q, axis=-1) if q else m
        if not t:
            return r.copy() if r is m else r
        return (r << np.uint64(t)) | (np.roll(r, 1, axis=-1) >> np.uint64(WORD_BITS - t))

    @staticmethod
    def bit(masks: WordArray, rows: IntArray, az: IntArray) -> NDArray[np.bool_]:
        """Bit ``az`` of row ``rows`` of ``masks`` (R, words), per point."""
        w = masks[rows, az >> 6]
        return ((w >> (az & 63).astype(np.uint64)) & np.uint64(1)).astype(bool)


def _dot(e: FloatArray, v: list[FloatArray]) -> FloatArray:
    """sum_i e[i] v[i], skipping zero coefficients (coordinate axes cost nothing)."""
    out: FloatArray | None = None
    for c, x in zip(e, v, strict=True):
        if abs(c) <= 1e-15:
            continue
        term = x if c == 1.0 else (-x if c == -1.0 else c * x)
        out = term if out is None else out + term
    return out if out is not None else np.zeros_like(v[0])
