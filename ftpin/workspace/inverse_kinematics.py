"""Cells of W that uniform samples miss, found by inverse kinematics of their centres.

docs/theory.md §7.3. Uniform samples of A under-sample W where few configurations reach:
on a planar 3R at 2 cm, 83 interior cells that are reached only with every joint 0.4-2.4°
inside its limits were never hit with any random stream tried (W 1.3 % low). The W pass
therefore tests every unhit cell next to W by damped least squares from random
configurations of A, each step clipped to A (a full-circle joint wraps): a cell joins W
when a configuration of A puts the tool point in the fine cell about its centre, the W
pass's own test, so a cell is never added that W lacks. Cells found join W and their
neighbours are tested in turn.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.joint_limits import JointLimits

__all__ = ["IK_STARTS", "IK_STEPS", "missed_cells"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

IK_STARTS = 4
"""Random configurations of A from which each unhit cell next to W is sought."""

IK_STEPS = 30
"""Damped least-squares steps per start (a reachable centre takes a few; on the planar 3R
at 2 cm 25 and 40 steps find the same cells)."""

_ROUNDS = 16  # at most this many rings of cells grown from W
_TRIES = 3  # a cell is sought from at most this many sets of random starts
_DELTA = 1e-4  # finite-difference step of the Jacobian [rad | m] (float32 trig: ~1e-7)


def missed_cells(
    chain: KinematicChain,
    grid: TaskGrid,
    art: JointLimits,
    w: BoolArray,
    centres: FloatArray,
    tolerance: float,
    seed: np.random.SeedSequence,
) -> BoolArray:
    """Cells (size,) not in ``w`` whose centre some configuration of A reaches within
    ``tolerance`` [m] in every task coordinate (the fine cell about it).

    Args:
        chain: The arm's kinematics.
        grid: The task grid (its axes are the task coordinates).
        art: Artificial limits A (one turn per full-circle joint).
        w: (size,) cells already in W.
        centres: (size, 3) world points of the cell centres [m].
        tolerance: Half the edge of the fine cell about a centre [m].
        seed: The random stream of the starts.
    """
    found = np.zeros(grid.size, dtype=bool)
    tries = np.where(w, _TRIES, 0)
    rng = np.random.default_rng(seed)
    for _ in range(_ROUNDS):
        cand = np.flatnonzero(_next_to(grid, w | found) & ~found & (tries < _TRIES))
        if cand.size == 0:
            break
        tries[cand] += 1
        hit = _reached(chain, grid, art, centres[cand], tolerance, rng)
        found[cand[hit]] = True
    return found


def _next_to(grid: TaskGrid, mask: BoolArray) -> BoolArray:
    """Cells (size,) that share a face, an edge or a corner with ``mask``."""
    m = mask.reshape(grid.shape)
    out = np.zeros_like(m)
    pad = np.pad(m, 1)
    for shift in np.ndindex(*(3,) * grid.dim):
        out |= pad[tuple(slice(s, s + n) for s, n in zip(shift, grid.shape, strict=True))]
    return out.reshape(-1)


def _reached(
    chain: KinematicChain,
    grid: TaskGrid,
    art: JointLimits,
    targets: FloatArray,
    tolerance: float,
    rng: np.random.Generator,
) -> BoolArray:
    """Which world ``targets`` (M, 3) a configuration of A reaches within ``tolerance``."""
    axes = list(grid.axes)
    lo, hi = art.lo, art.hi
    full = art.full_circle
    M, n = targets.shape[0], chain.n
    Q = lo + (hi - lo) * rng.random((M * IK_STARTS, n))
    goal = np.repeat(targets[:, axes], IK_STARTS, axis=0)
    damping = (grid.resolution / 4) ** 2
    hit = np.zeros(M * IK_STARTS, dtype=bool)
    live = np.arange(M * IK_STARTS)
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
        step = np.einsum("mdn,md->mn", J, np.linalg.solve(JJt, e[..., None])[..., 0])
        Q_new = Q_live + step
        wrapped = lo + np.mod(Q_new - lo, 2 * math.pi)
        Q[live] = np.where(full, wrapped, np.clip(Q_new, lo, hi))
    return np.asarray(hit.reshape(M, IK_STARTS).any(axis=1))
