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

__all__ = ["WORD_BITS", "Cylinder"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
WordArray = NDArray[np.uint64]

WORD_BITS = 64
"""Azimuth bins per ``uint64`` word."""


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
        cls,
        point: FloatArray,
        axis: FloatArray,
        radius: float,
        step: float,
        dim: int,
        full: bool = False,
    ) -> Cylinder:
        """Rings covering the ball of ``radius`` [m] about ``point``, azimuth arcs <= ``step``
        at that radius; one azimuth bin for a ``full``-circle base joint (every set is then
        symmetric about the axis: a ring is in it or not)."""
        a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        e = np.eye(3)[int(np.argmin(np.abs(a)))]
        u = e - (e @ a) * a
        u /= np.linalg.norm(u)
        nr = math.ceil(radius / step) + 1
        shape = (nr,) if dim == 2 else (nr, 2 * nr)
        words = max(1, math.ceil(2 * math.pi * radius / step / WORD_BITS))
        az = 1 if full else words * WORD_BITS
        return cls(np.asarray(point, dtype=float), a, u, float(step), shape, az)

    @property
    def rings(self) -> int:
        """Number of rings."""
        return int(np.prod(self.shape))

    def rings_within(self, radius: float) -> int:
        """Rings whose centre lies within ``radius`` [m] of :attr:`point` (those a sample
        of an arm of that reach can mark)."""
        rho = (np.arange(self.shape[0]) + 0.5) * self.step
        if len(self.shape) == 1:
            return int(np.count_nonzero(rho <= radius))
        z = (np.arange(self.shape[1]) - self.shape[1] // 2 + 0.5) * self.step
        return int(np.count_nonzero(rho[:, None] ** 2 + z[None] ** 2 <= radius**2))

    @property
    def words(self) -> int:
        """``uint64`` words of one ring's azimuth bitmask (1 for a single azimuth bin)."""
        return max(1, self.azimuths // WORD_BITS)

    @property
    def bin_width(self) -> float:
        """Angle of one azimuth bin [rad]."""
        return 2 * math.pi / self.azimuths

    def _coords(self, P: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """ρ, z and φ of world points P (N, 3) [m, m, rad] (φ in float32 precision: several
        times faster, an error ~1e-7 rad far below a bin)."""
        v = [P[:, i] - self.point[i] for i in range(3)]
        z, x, y = (_dot(e, v) for e in (self.axis, self.u, np.cross(self.axis, self.u)))
        if self.azimuths == 1:
            phi = np.zeros_like(z)
        else:
            phi = np.arctan2(y.astype(np.float32), x.astype(np.float32)).astype(np.float64)
        return np.sqrt(x * x + y * y), z, phi  # u, axis x u and the axis are orthonormal

    def _ring(self, ir: IntArray, iz: IntArray | None) -> IntArray:
        """Ring ids of (ρ, z) cell indices (-1 outside the table)."""
        ok = ir < self.shape[0]
        if iz is None:
            return np.where(ok, ir, -1)
        iz = iz + self.shape[1] // 2
        ok &= (iz >= 0) & (iz < self.shape[1])
        return np.where(ok, ir * self.shape[1] + iz, -1)

    def keys(self, P: FloatArray) -> tuple[IntArray, IntArray]:
        """Ring ids (-1 outside the table) and azimuth bins of world points P (N, 3)."""
        rho, z, phi = self._coords(P)
        iz = None if len(self.shape) == 1 else np.floor(z / self.step).astype(np.int64)
        ring = self._ring((rho * (1.0 / self.step)).astype(np.int64), iz)
        az = np.floor(phi * (1.0 / self.bin_width)).astype(np.int64) % self.azimuths
        return ring, az

    def corners(self, P: FloatArray) -> tuple[IntArray, IntArray]:
        """The rings (N, 2 or 4) about the (ρ[, z]) ring corner nearest to each world point
        (N, 3) and the azimuth bin edge nearest to it (N,): the corner rule of
        :meth:`ftpin.workspace.TaskGrid.corner_cells` in cylindrical coordinates (the ring
        inside ρ = 0 is the first ring, mirrored)."""
        rho, z, phi = self._coords(P)
        cr = np.rint(rho / self.step).astype(np.int64)
        rings = [np.maximum(cr - 1, 0), cr]
        if len(self.shape) == 2:
            cz = np.rint(z / self.step).astype(np.int64)
            out = [self._ring(r, dz) for r in rings for dz in (cz - 1, cz)]
        else:
            out = [self._ring(r, None) for r in rings]
        edge = np.rint(phi / self.bin_width).astype(np.int64) % self.azimuths
        return np.stack(out, axis=1), edge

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
            acc |= self.roll(acc, step)
            span += step
        return self.roll(acc, d_lo % self.azimuths)

    def roll(self, m: WordArray, s: int) -> WordArray:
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
