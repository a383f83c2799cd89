"""An exact evaluation of a planar 3R's failure-tolerant workspace written for the tests,
independent of ftpin (docs/theory.md §7.2 gives the sets; nothing here calls ftpin).

Links l1, l2, l3, full-circle physical joints, artificial limits A_k = [a_k, b_k] of the
joint angles θ1 (link 1's direction), θ2, θ3 (relative). Per pixel centre p:

* tolerant to joint 1: every θ ∈ A_1 has |l2 - l3| <= |p - l1 e^{iθ}| <= l2 + l3: the extremes
  of |p - l1 e^{iθ}| are at the ends of A_1 or at θ = arg p, arg p + π when inside it;
* tolerant to joints 2 and 3: annuli about joint 1 whose radii come from the extremes of
  |l1 + l2 e^{iθ}| and |l2 + l3 e^{iθ}| over A_k (ends, or θ = 0, π inside);
* p ∈ W: a scan of θ1 ∈ A_1 at a step of at most ``step`` [rad]; for each θ1 the remaining
  2R's inverse kinematics (both elbows) gives θ2, θ3, tested against A_2, A_3, and between two
  consecutive θ1 the distances of θ2 and θ3 into their ranges (and of cos θ3 into [-1, 1])
  are taken as linear, so a valid θ1 between two scanned ones is found. (ftpin's own method
  scans θ2 instead.)
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2 * math.pi


def _inside(x: np.ndarray, a: float, b: float) -> np.ndarray:
    return np.mod(x - a, TWO_PI) <= (b - a) + 1e-12


def _margin(x: np.ndarray, a: float, b: float) -> np.ndarray:
    """Signed distance along the circle of x into [a, b]."""
    y = np.mod(x - a, TWO_PI)
    w = b - a
    return np.where(y <= w, np.minimum(y, w - y), -np.minimum(y - w, TWO_PI - y))


def _extremes(f, a: float, b: float, critical: list[float]) -> tuple[float, float]:
    """min and max of f over [a, b] (ends and the critical angles inside)."""
    xs = [a, b] + [c for c in critical if _inside(np.array(c), a, b)]
    vals = [f(x) for x in xs]
    return min(vals), max(vals)


def ftw_pixels(lengths, limits, h: float, step: float = 0.01, whole_w: bool = False):
    """(area of W, area of the FTW, FTW pixel centres) at pixel edge ``h`` [m], pixel
    centres on the lattice (i + 1/2) h about joint 1. W is tested on the pixels tolerant to
    every joint (``whole_w``: on every pixel within reach)."""
    l1, l2, l3 = lengths
    (a1, b1), (a2, b2), (a3, b3) = limits
    n = math.ceil((l1 + l2 + l3) / h) + 1
    c = (np.arange(-n, n) + 0.5) * h
    X, Y = np.meshgrid(c, c, indexing="ij")
    p = (X + 1j * Y).reshape(-1)
    r, phi = np.abs(p), np.angle(p)
    # joint 1 locked at θ: |p - l1 e^{iθ}|^2 = r^2 + l1^2 - 2 r l1 cos(θ - φ)
    cos_lo = np.minimum(np.cos(a1 - phi), np.cos(b1 - phi))
    cos_hi = np.maximum(np.cos(a1 - phi), np.cos(b1 - phi))
    cos_hi = np.where(_inside(phi, a1, b1), 1.0, cos_hi)
    cos_lo = np.where(_inside(phi + math.pi, a1, b1), -1.0, cos_lo)
    d_max = np.sqrt(np.maximum(r**2 + l1**2 - 2 * r * l1 * cos_lo, 0))
    d_min = np.sqrt(np.maximum(r**2 + l1**2 - 2 * r * l1 * cos_hi, 0))
    tol = (d_max <= l2 + l3) & (d_min >= abs(l2 - l3))
    # joint 2 locked: c = l1 + l2 e^{iθ}; W_2 = { ||c| - l3| <= |p| <= |c| + l3 }
    c_min, c_max = _extremes(lambda t: abs(l1 + l2 * np.exp(1j * t)), a2, b2, [0.0, math.pi])
    tol &= (r <= c_min + l3) & (r >= max(abs(c_min - l3), abs(c_max - l3)))
    # joint 3 locked: L = |l2 + l3 e^{iθ}|; W_3 = { |l1 - L| <= |p| <= l1 + L }
    L_min, L_max = _extremes(lambda t: abs(l2 + l3 * np.exp(1j * t)), a3, b3, [0.0, math.pi])
    tol &= (r <= l1 + L_min) & (r >= max(abs(l1 - L_min), abs(l1 - L_max)))
    test = np.flatnonzero((r <= l1 + l2 + l3) if whole_w else tol)
    w = np.zeros(p.size, dtype=bool)
    t1 = np.linspace(a1, b1, max(2, math.ceil((b1 - a1) / step) + 1))
    for s in range(0, test.size, 1000):
        q = p[test[s : s + 1000]]
        v = q[:, None] * np.exp(-1j * t1)[None, :] - l1  # the 2R's target, link 1 fixed
        cos3 = (np.abs(v) ** 2 - l2**2 - l3**2) / (2 * l2 * l3)
        hit = np.zeros(q.size, dtype=bool)
        for sgn in (1.0, -1.0):
            t3 = sgn * np.arccos(np.clip(cos3, -1, 1))
            t2 = np.angle(v) - np.arctan2(l3 * np.sin(t3), l2 + l3 * np.cos(t3))
            m = np.stack([1 - np.abs(cos3), _margin(t2, a2, b2), _margin(t3, a3, b3)])
            hit |= np.all(m >= 0, axis=0).any(axis=1)
            g0, g1 = m[..., :-1], m[..., 1:]  # margins linear between consecutive θ1
            with np.errstate(divide="ignore", invalid="ignore"):
                t = -g0 / (g1 - g0)
            lo = np.where(g1 > g0, t, np.where((g1 == g0) & (g0 < 0), 2.0, 0.0)).max(axis=0)
            hi = np.where(g1 < g0, t, 1.0).min(axis=0)
            hit |= (np.maximum(lo, 0) <= np.minimum(hi, 1)).any(axis=1)
        w[test[s : s + 1000]] = hit
    ftw = w & tol
    return float(np.count_nonzero(w) * h * h), float(np.count_nonzero(ftw) * h * h), p[ftw]
