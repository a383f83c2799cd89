"""Proofs that task points are out of reach once some joints lock (docs/theory.md §10.2).

A point x is outside the post-failure workspace W_F(θ_F) (the free joints on their physical
ranges) by more than a tolerance d when

* the arm is a planar 3R with full-circle joints and one joint locks: x and its four
  neighbours at ±d along the task axes lie outside the exact annulus of
  :meth:`ftpin.workspace.Planar3R.tolerant` (docs/theory.md §7.2);
* or x is farther than L_j + d from the origin of the first free joint j, L_j the reach bound
  of the joints from j on (:func:`ftpin.workspace.sampled.reach_bound`); that origin depends
  on the locked joints before j alone.

The check of a motion (:mod:`ftpin.motion.survival`) and the safe lock angles
(:mod:`ftpin.motion.lock_angles`) both use :class:`ReachProof`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.errors import FtpinError
from ftpin.motion.continuation import Tracker
from ftpin.tasks import Task
from ftpin.workspace import (
    POSITION_ROWS,
    JointLimits,
    KinematicChain,
    Planar3R,
    PlanarArmError,
    physical_limits,
)
from ftpin.workspace.sampled import reach_bound

__all__ = ["ReachProof"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class ReachProof:
    """What an arm's post-failure workspaces are known to exclude.

    Attributes:
        names: The arm's joint names.
        rows: The positional task rows, as indices into x, y, z.
        physical: The physical limits Φ.
        planar: The closed forms when the arm is a planar 3R on a 2-D task, else ``None``.
        bounds: The reach bound L_j of the joints from j on [m], per joint (empty when the
            arm is not a serial chain of one-axis joints: no reach proof).
    """

    names: tuple[str, ...]
    rows: tuple[int, ...]
    physical: JointLimits
    planar: Planar3R | None
    bounds: tuple[float, ...]

    @classmethod
    def of(cls, arm: Arm, task: Task) -> ReachProof:
        """The proofs for ``arm`` on the positional rows of ``task``."""
        phys = physical_limits(arm)
        rows = tuple(POSITION_ROWS.index(r) for r in task.rows if r in POSITION_ROWS)
        planar = None
        if len(rows) == 2 == len(task.rows):
            try:
                planar = Planar3R.from_arm(arm, rows, phys)
            except PlanarArmError:
                planar = None
        try:
            chain = KinematicChain.from_arm(arm)
            bounds = tuple(reach_bound(chain, phys, j) for j in range(arm.n))
        except FtpinError:  # not a serial chain of one-axis joints
            bounds = ()
        return cls(arm.joint_names, rows, phys, planar, bounds)

    def outside(
        self,
        tracker: Tracker,
        locked: Sequence[int],
        q: FloatArray,
        points: FloatArray,
        tol: float,
    ) -> tuple[BoolArray, str]:
        """Which ``points`` (M, 3) [m] are proven outside W_F(q_F) by more than ``tol``, F the
        joints ``locked`` at their values in ``q`` (n,), and by which proof (module
        docstring): a mask (M,) and a phrase ("" when none is)."""
        none = np.zeros(points.shape[0], dtype=bool)
        if not self.rows or points.shape[0] == 0 or not locked:
            return none, ""
        if self.planar is not None and len(locked) == 1:
            k = int(locked[0])
            lim = self.physical.replace({k: (q[k], q[k])})
            xy = points[:, list(self.rows)]
            out = np.ones(xy.shape[0], dtype=bool)
            for shift in ((0, 0), (tol, 0), (-tol, 0), (0, tol), (0, -tol)):
                out &= ~self.planar.tolerant(xy + np.array(shift), k, lim)
            if np.any(out):
                return out, "outside the post-failure workspace (exact annulus)"
        first = min(set(range(len(self.names))) - {int(j) for j in locked})
        if not self.bounds or first == 0:
            return none, ""
        tracker.jacobian6(q)
        origin = tracker.data.oMi[first + 1].translation[list(self.rows)]
        far = np.linalg.norm(points[:, list(self.rows)] - origin, axis=1) > self.bounds[first] + tol
        return far, f"beyond the reach of the joints from {self.names[first]}" if far.any() else ""
