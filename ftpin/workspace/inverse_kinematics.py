"""Fine cells of W that uniform samples miss, found by inverse kinematics.

docs/theory.md §7.3. Uniform samples of A under-sample W where few configurations reach:
on a planar 3R at 2 cm, 83 interior cells that are reached only with every joint 0.4-2.4°
inside its limits were never hit with any random stream tried (W 1.3 % low). A cell is in
W when the fine cells about its centre are all hit (the corner rule), so every cell next to
W whose fine cells are not all hit is sought by damped least squares from random
configurations of A, each step clipped to A (a full-circle joint wraps): first its centre
(within half a fine cell), then, from the configuration found, each fine cell about it that
is not hit yet. A configuration of A that puts the tool point in a fine cell is what a
sample does, so a cell is never added that W lacks. Cells found join W and their
neighbours are sought in turn.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ftpin.workspace.chunks import SamplingProblem
from ftpin.workspace.grid import TaskGrid

__all__ = ["IK_STARTS", "IK_STEPS", "fill_missed"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

IK_STARTS = 4
"""Random configurations of A from which each unhit centre is sought."""

IK_STEPS = 30
"""Damped least-squares steps per start (a reachable centre takes a few; on the planar 3R
at 2 cm 25 and 40 steps find the same cells)."""

_ROUNDS = 16  # at most this many rings of cells grown from W
_TRIES = 3  # a cell is sought from at most this many sets of random starts
_NEAR = 0.1  # a fine cell is sought this share of the way from the centre to its own centre
_DELTA = 1e-4  # finite-difference step of the Jacobian [rad | m] (float32 trig: ~1e-7)


def fill_missed(
    p: SamplingProblem, hits: BoolArray, where: BoolArray, seed: np.random.SeedSequence
) -> BoolArray:
    """The fine hits (``p.fine``, (size,)) with those that inverse kinematics adds for the
    grid cells of ``where`` next to W (see the module docstring)."""
    grid, fine = p.grid, p.fine
    hits = hits.copy()
    corners = fine.corner_cells(p.world(np.arange(grid.size)))

    def in_w(cells: NDArray[np.intp]) -> BoolArray:
        c = corners[cells]
        return np.asarray(np.all((c >= 0) & hits[np.maximum(c, 0)], axis=1))

    w = in_w(np.arange(grid.size))
    tries = np.where(w, _TRIES, 0)
    rng = np.random.default_rng(seed)
    tol = fine.resolution / 2
    for _ in range(_ROUNDS):
        cand = np.flatnonzero(_next_to(grid, w) & ~w & where & (tries < _TRIES))
        if cand.size == 0:
            break
        tries[cand] += 1
        found, Q = _reached(p, p.world(cand), tol, rng)
        cand, Q = cand[found], Q[found]
        idx = fine.index(p.chain.positions(Q, single_trig=True))
        hits[idx[idx >= 0]] = True
        c = corners[cand]
        row, col = np.nonzero((c >= 0) & ~hits[np.maximum(c, 0)])
        if row.size:
            ids = c[row, col]  # sought next to the shared corner (the centre), inside
            centre = p.world(cand[row])  # the fine cell: a centre within W reaches them all
            target = centre.copy()
            target[:, list(fine.axes)] += _NEAR * (fine.centres(ids) - centre[:, list(fine.axes)])
            ok, _ = _reached(p, target, _NEAR * tol, rng, starts=Q[row])
            hits[ids[ok]] = True
        w[cand] = in_w(cand)
    return hits


def _next_to(grid: TaskGrid, mask: BoolArray) -> BoolArray:
    """Cells (size,) that share a face, an edge or a corner with ``mask``."""
    shape = grid.shape
    m = mask.reshape(shape)
    out = np.zeros_like(m)
    pad = np.pad(m, 1)
    for shift in np.ndindex(*(3,) * m.ndim):
        out |= pad[tuple(slice(s, s + n) for s, n in zip(shift, shape, strict=True))]
    return out.reshape(-1)


def _reached(
    p: SamplingProblem,
    targets: FloatArray,
    tolerance: float,
    rng: np.random.Generator,
    starts: FloatArray | None = None,
) -> tuple[BoolArray, FloatArray]:
    """Which world ``targets`` (M, 3) a configuration of A reaches within ``tolerance`` in
    every task coordinate, and such a configuration (M, n) (from :data:`IK_STARTS` random
    starts each, or from the given ``starts`` (M, n))."""
    chain, axes = p.chain, list(p.grid.axes)
    lo, hi, full = p.art.lo, p.art.hi, p.art.full_circle
    M, n = targets.shape[0], chain.n
    k = IK_STARTS if starts is None else 1
    Q = lo + (hi - lo) * rng.random((M * k, n)) if starts is None else starts.copy()
    goal = np.repeat(targets[:, axes], k, axis=0)
    damping = (p.grid.resolution / 4) ** 2
    hit = np.zeros(M * k, dtype=bool)
    live = np.arange(M * k)
    for _ in range(IK_STEPS + 1):
        P = chain.positions(Q[live], single_trig=True)[:, axes]
        e = goal[live] - P
        ok = np.all(np.abs(e) < tolerance, axis=1)
        hit[live[ok]] = True
        live, Q_live, P, e = live[~ok], Q[live[~ok]], P[~ok], e[~ok]
        if live.size == 0:
            break
        J = np.empty((live.size, len(axes), n))
        for j in range(n):
            dq = Q_live.copy()
            dq[:, j] += _DELTA
            J[:, :, j] = (chain.positions(dq, single_trig=True)[:, axes] - P) / _DELTA
        JJt = J @ np.swapaxes(J, 1, 2) + damping * np.eye(len(axes))
        Q_new = Q_live + np.einsum("mdn,md->mn", J, np.linalg.solve(JJt, e[..., None])[..., 0])
        wrapped = lo + np.mod(Q_new - lo, 2 * math.pi)
        Q[live] = np.where(full, wrapped, np.clip(Q_new, lo, hi))
    hit = hit.reshape(M, k)
    first = np.argmax(hit, axis=1)
    return np.asarray(hit.any(axis=1)), Q.reshape(M, k, n)[np.arange(M), first]
