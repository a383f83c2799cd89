"""Holding over the post-failure workspace: where the tool can be, with some joints locked,
and whether the healthy joints can hold the arm still there under gravity
(docs/theory.md §9.5)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import check_int
from ftpin.errors import ConfigurationError, FtpinError
from ftpin.execution import draw_seed
from ftpin.io.files import check_writable, write_figure, write_npz
from ftpin.physics.actuators import actuator_limits
from ftpin.physics.gravity import check_gravity
from ftpin.physics.holding import holding_torques
from ftpin.physics.scenario import check_arm, joint_set
from ftpin.workspace import (
    POSITION_ROWS,
    KinematicChain,
    ResolutionError,
    TaskGrid,
    default_resolution,
    default_task,
    physical_limits,
    position_axes,
)
from ftpin.workspace.chain import reach_bound
from ftpin.workspace.grid import check_resolution

__all__ = ["HoldingWorkspace", "holding_workspace"]

FloatArray = NDArray[np.float64]

CHUNK = 50_000
"""Configurations per batch of forward kinematics and holding torques."""


@dataclass(frozen=True)
class HoldingWorkspace:
    """The post-failure workspace W_F on a grid and the best holding margin in each cell.

    Attributes:
        robot: The arm's name.
        locked: The locked joints' names.
        lock_values: Their values [rad | m].
        gravity: Gravity [m/s²], world frame.
        grid: The task grid (its cells of edge ``grid.resolution`` [m]).
        cells: Flat ids of the cells of W_F (reached by a sample), ascending.
        best: max over the samples in each cell of the holding margin μ [1], ``(len(cells),)``.
        samples: Configurations sampled.
        seed: The random seed.
    """

    robot: str
    locked: tuple[str, ...]
    lock_values: tuple[float, ...]
    gravity: tuple[float, float, float]
    grid: TaskGrid
    cells: NDArray[np.int64]
    best: FloatArray
    samples: int
    seed: int

    @property
    def centres(self) -> FloatArray:
        """Cell centres ``(len(cells), d)`` [m], task coordinates (world axes ``grid.axes``)."""
        return self.grid.centres(self.cells)

    @property
    def held(self) -> NDArray[np.bool_]:
        """Per cell of W_F: some sampled configuration reaching it has μ >= 0."""
        return self.best >= 0

    @property
    def share(self) -> float:
        """Share of W_F's cells that can be held [1]."""
        return float(np.mean(self.held)) if self.cells.size else 0.0

    @property
    def unit(self) -> str:
        """``m^2`` (planar task) or ``m^3``."""
        return f"m^{self.grid.dim}"

    def to_dict(self) -> dict[str, Any]:
        """JSON form (the cells as centres [m] and best margins [1])."""
        return {
            "robot": self.robot,
            "locked": dict(zip(self.locked, self.lock_values, strict=True)),
            "gravity": list(self.gravity),
            "grid": self.grid.to_dict(),
            "samples": self.samples,
            "seed": self.seed,
            "cells": len(self.cells),
            "measure": len(self.cells) * self.grid.cell_measure,
            "held_measure": int(np.sum(self.held)) * self.grid.cell_measure,
            "share_held": self.share,
            "centres": self.centres.tolist(),
            "best_margin": self.best.tolist(),
        }

    def summary(self) -> str:
        """Two lines: W_F's size and the share of it that can be held."""
        locks = ", ".join(
            f"{j} = {v:.4g}" for j, v in zip(self.locked, self.lock_values, strict=True)
        )
        h, m = self.grid.resolution, self.grid.cell_measure
        return (
            f"{self.robot}, locked {locks or 'none'}: post-failure workspace of "
            f"{len(self.cells)} cells of {h:g} m ({len(self.cells) * m:.4g} {self.unit}, "
            f"{self.samples:,} samples, seed {self.seed})\n"
            f"held (best holding margin >= 0): {int(np.sum(self.held))} cells, "
            f"{100 * self.share:.1f} % of it (gravity {', '.join(f'{g:g}' for g in self.gravity)} "
            "m/s^2)"
        )

    def __str__(self) -> str:
        return self.summary()

    def _dense(self) -> FloatArray:
        out = np.full(self.grid.size, np.nan)
        out[self.cells] = self.best
        return out.reshape(self.grid.shape)

    def save_npz(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """Write ``cells``, ``centres`` [m], ``best_margin`` [1], the grid (``origin`` [m],
        ``resolution`` [m], ``shape``, ``axes``), ``locked``, ``lock_values``, ``gravity``.
        Never overwrites a file unless ``force``."""
        _check_file(path, ".npz", force=force)
        g = self.grid
        write_npz(
            path,
            dict(
                robot=np.array(self.robot),
                cells=self.cells,
                centres=self.centres,
                best_margin=self.best,
                origin=np.array(g.origin),
                resolution=np.array(g.resolution),
                shape=np.array(g.shape),
                axes=np.array([POSITION_ROWS[a] for a in g.axes]),
                locked=np.array(self.locked),
                lock_values=np.array(self.lock_values),
                gravity=np.array(self.gravity),
            ),
            force=force,
        )

    def plot(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """PNG of the best holding margin per cell of W_F: the plane of a 2-D task; for a
        3-D task its maximum along z, y and x. Never overwrites a file unless ``force``."""
        _check_file(path, ".png", force=force)
        from matplotlib.colors import TwoSlopeNorm
        from matplotlib.figure import Figure  # not pyplot: the caller's backend stays

        g, dense = self.grid, self._dense()
        views = [((0, 1), None)] if g.dim == 2 else [((0, 1), 2), ((0, 2), 1), ((1, 2), 0)]
        lo, hi = (float(np.min(self.best)), float(np.max(self.best))) if self.cells.size else (0, 0)
        norm = TwoSlopeNorm(0.0, min(lo, -1e-6), max(hi, 1e-6))
        fig = Figure(figsize=(5.6 * len(views), 5.0))
        axes = fig.subplots(1, len(views), squeeze=False)
        for ax, (plane, along) in zip(axes[0], views, strict=True):
            with np.errstate(all="ignore"):
                shown = dense if along is None else np.fmax.reduce(dense, axis=along)
            x, y = g.coordinates(plane[0]), g.coordinates(plane[1])
            mesh = ax.pcolormesh(x, y, shown.T, cmap="RdYlGn", norm=norm, shading="nearest")
            ax.set_xlabel(f"{POSITION_ROWS[g.axes[plane[0]]][1]} [m]")
            ax.set_ylabel(f"{POSITION_ROWS[g.axes[plane[1]]][1]} [m]")
            ax.set_aspect("equal")
            if along is not None:
                ax.set_title(f"maximum along {POSITION_ROWS[g.axes[along]][1]}")
        fig.colorbar(mesh, ax=axes[0].tolist(), label="best holding margin μ [1] (>= 0: held)")
        fig.suptitle(self.summary(), fontsize=9)
        write_figure(path, fig, dpi=110, force=force)


def holding_workspace(
    arm: Arm,
    locked: object,
    *,
    gravity: ArrayLike | None = None,
    effort: ArrayLike | None = None,
    task: str | None = None,
    resolution: float | None = None,
    samples: int = 100_000,
    seed: int = 0,
) -> HoldingWorkspace:
    """The post-failure workspace W_F of the locked joints and, per cell, the best holding
    margin max μ_F(q) over the sampled configurations q reaching it (docs/theory.md §9.5).

    The healthy joints are sampled uniformly within their URDF limits (continuous joints in
    [-π, π]), the locked ones held at their lock values; the tool positions are binned into
    square (2-D task) or cubic cells of edge ``resolution``.

    Args:
        arm: The arm (with physical inertia).
        locked: Locked joints: names or column indices (locked at the reference
            configuration ``arm.q_ref``), or a mapping name -> lock value [rad | m] (``None``:
            the reference's).
        gravity: Gravity [m/s²] in the URDF world frame; ``None`` is (0, 0, −9.81).
        effort: Effort limits ``(n,)`` [N m | N]; default the URDF's.
        task: Positional task rows (e.g. ``"vx,vy"``); default the arm's.
        resolution: Cell edge [m]; default that of the workspace (reach / 60 or / 30).
        samples: Configurations sampled, 1..``ftpin.limits.MAX_HOLDING_SAMPLES``.
        seed: Random seed.

    Raises:
        UnknownJointError, FailureSetError: Bad ``locked``.
        ConfigurationError: A lock value that is not finite or outside the joint's limits.
        PhysicsError, ActuatorLimitError: Bad ``gravity`` or effort limits.
        ftpin.ResolutionError, TaskError: Bad ``resolution`` or ``task``.
        LimitError: ``samples`` over ``MAX_HOLDING_SAMPLES``, or the grid over
            ``MAX_WORKSPACE_CELLS``.
    """
    check_arm(arm)
    L, values = _locks(arm, locked)
    g = check_gravity(gravity)
    limits = actuator_limits(arm, "effort", effort)
    n = check_int(
        samples, "samples", 1, limit="MAX_HOLDING_SAMPLES", unit="samples", error=ConfigurationError
    )
    seed = draw_seed(seed)
    t = default_task(arm) if task is None else task
    axes = position_axes(t)
    h = default_resolution(arm, t) if resolution is None else check_resolution(resolution)
    chain = KinematicChain.from_arm(arm)
    reach = reach_bound(chain, physical_limits(arm))
    grid = TaskGrid.around(axes, chain.base_point, reach + h, h)  # checks h, the cells
    if grid.resolution > 2 * reach:
        raise ResolutionError(
            f"resolution {h:g} m is coarser than the diameter of the arm's reach "
            f"(2 x {reach:.3g} m); use a finer resolution"
        )
    flat, mu = _sample(arm, chain, grid, L, values, g, limits, n, seed)
    cells, inverse = np.unique(flat, return_inverse=True)
    best = np.full(cells.size, -np.inf)
    np.maximum.at(best, inverse, mu)
    names = tuple(arm.joint_names[k] for k in L)
    gt = (float(g[0]), float(g[1]), float(g[2]))
    return HoldingWorkspace(arm.name, names, tuple(values), gt, grid, cells, best, n, seed)


def _check_file(path: str | os.PathLike[str], ext: str, *, force: bool) -> None:
    """Refuse a file name without ``ext``, or an existing file unless ``force``."""
    if os.path.splitext(os.fspath(path))[1].lower() != ext:
        raise FtpinError(f"file {os.fspath(path)!r} must end in {ext}")
    check_writable(path, force=force)


def _locks(arm: Arm, locked: object) -> tuple[tuple[int, ...], list[float]]:
    """The locked columns and their checked lock values (default the reference's)."""
    pairs = list(locked.items()) if isinstance(locked, Mapping) else None
    L = joint_set(arm, [j for j, _ in pairs] if pairs is not None else locked, "locked")
    given = {arm.joint_index(j): v for j, v in pairs} if pairs is not None else {}
    phys = physical_limits(arm)
    values = []
    for k in L:
        raw = given.get(k)
        raw = arm.q_ref[k] if raw is None else raw
        try:
            v = float(raw)
        except (TypeError, ValueError):
            v = math.nan
        lo, hi = phys.lower[k], phys.upper[k]
        if not (math.isfinite(v) and (arm.joint_types[k] == "continuous" or lo <= v <= hi)):
            raise ConfigurationError(
                f"the lock value of joint {arm.joint_names[k]!r} must be a finite number "
                f"within its limits [{lo:.6g}, {hi:.6g}]; got {raw!r:.40}"
            )
        values.append(v)
    return L, values


def _sample(
    arm: Arm,
    chain: KinematicChain,
    grid: TaskGrid,
    L: tuple[int, ...],
    values: list[float],
    gravity: FloatArray,
    limits: FloatArray,
    n: int,
    seed: int,
) -> tuple[NDArray[np.int64], FloatArray]:
    """Cell id and holding margin μ of each of ``n`` sampled configurations, in batches."""
    rng = np.random.default_rng(seed)
    flats, mus = [], []
    for start in range(0, n, CHUNK):
        Q = arm.sample(min(CHUNK, n - start), rng=rng)
        Q[:, list(L)] = values
        flat = grid.index(chain.positions(Q))
        mu = holding_torques(arm, Q, L, gravity, effort=limits).holding_margin
        keep = flat >= 0  # the grid covers the reach bound: every point is inside
        flats.append(flat[keep])
        mus.append(np.atleast_1d(mu)[keep])
    return np.concatenate(flats), np.concatenate(mus)
