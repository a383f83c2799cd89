"""Tool paths: the task targets a motion has to meet, sample by sample.

A :class:`ToolPath` holds the tool's world position and orientation at each sample time and the
task rows that count (docs/theory.md §10.1). It is either the path a joint trajectory traces
(:meth:`ToolPath.traced`) or a path of points read from a CSV file ``t,x,y[,z]`` [s, m]
(:func:`read_path`; the rows are then the coordinates given). Between two samples the target
moves on the straight segment and on the rotation geodesic between them.

The task error of a tool placement (p, R) against the target (p_d, R_d) is the task's rows of
e = (p_d - p, log3(R_d R^T)) in world axes [m | rad], the quantity Newton's method drives to
zero with the world-aligned Jacobian.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.io.files import shown_path
from ftpin.motion.errors import TrajectoryError
from ftpin.motion.trajectory import Trajectory, check_times, read_csv_columns
from ftpin.tasks import Task

__all__ = ["ToolPath", "read_path"]

FloatArray = NDArray[np.float64]

_COORDINATES = ("x", "y", "z")


@dataclass(frozen=True)
class ToolPath:
    """Targets of the tool at sample times.

    Attributes:
        t: Sample times, shape ``(S,)`` [s].
        positions: Tool positions, shape ``(S, 3)``, world [m].
        rotations: Tool orientations, shape ``(S, 3, 3)``, world (the identity for a path of
            points, whose task has no orientation row).
        task: The rows that count: the task error has these rows.
    """

    t: FloatArray
    positions: FloatArray
    rotations: FloatArray
    task: Task

    @property
    def samples(self) -> int:
        """The number of samples S."""
        return int(self.t.shape[0])

    @classmethod
    def traced(cls, arm: Arm, trajectory: Trajectory, task: str | Task) -> ToolPath:
        """The path the tool traces along ``trajectory`` (Pinocchio forward kinematics)."""
        P = np.empty((trajectory.samples, 3))
        R = np.empty((trajectory.samples, 3, 3))
        model, data = arm.model, arm.model.createData()
        for k, q in enumerate(arm.to_pinocchio_batch(trajectory.q)):
            pin.forwardKinematics(model, data, q)
            M = pin.updateFramePlacement(model, data, arm.tip_id)
            P[k], R[k] = M.translation, M.rotation
        return cls(trajectory.t, P, R, Task.parse(task))

    def target(self, k: int, s: float) -> tuple[FloatArray, FloatArray]:
        """The target a fraction ``s`` in [0, 1] of the way from sample ``k`` to ``k + 1``:
        p = (1 - s) p_k + s p_{k+1}, R = R_k exp(s log(R_k^T R_{k+1}))."""
        if s <= 0.0:
            return self.positions[k], self.rotations[k]
        if s >= 1.0:
            return self.positions[k + 1], self.rotations[k + 1]
        p = (1.0 - s) * self.positions[k] + s * self.positions[k + 1]
        Rk = self.rotations[k]
        R = Rk @ pin.exp3(s * pin.log3(Rk.T @ self.rotations[k + 1]))
        return p, R

    def progress(self) -> FloatArray:
        """Share of the path's length covered at each sample, ``(S,)`` in [0, 1]: arc length of
        the positions, or of the rotation angle for a path that does not move the tool point,
        or the share of the duration for a path that does not move at all."""
        d = np.linalg.norm(np.diff(self.positions, axis=0), axis=1)
        if not d.sum() > 1e-12:
            d = np.array(
                [
                    np.linalg.norm(pin.log3(a.T @ b))
                    for a, b in zip(self.rotations[:-1], self.rotations[1:], strict=True)
                ]
            )
        if not d.sum() > 1e-12:
            d = np.diff(self.t)
        s = np.concatenate([[0.0], np.cumsum(d)])
        return s / s[-1]


def read_path(path: str | os.PathLike[str]) -> ToolPath:
    """A path of tool points from a CSV file with the header ``t`` and two or three of
    ``x, y, z`` [s, m]; the task is the coordinates given (``x,y`` -> rows ``vx,vy``).

    Raises:
        TrajectoryError: A malformed file, a header that is not ``t`` then distinct
            coordinates, NaN, time not increasing.
        LimitError: The file or its sample count over its limit.
    """
    header, values, lines = read_csv_columns(path, "tool path")
    shown = shown_path(os.fspath(path))
    names = tuple(h.lower() for h in header)
    coords = names[1:]
    if (
        not names
        or names[0] != "t"
        or not 2 <= len(coords) <= 3
        or len(set(coords)) != len(coords)
        or not set(coords) <= set(_COORDINATES)
    ):
        raise TrajectoryError(
            "the header must be t and two or three of x, y, z (e.g. t,x,y); got "
            f"{','.join(header)!r}",
            source=shown,
        )
    t = check_times(values[:, 0], values.shape[0], shown, lines)
    P = np.zeros((t.shape[0], 3))
    for j, c in enumerate(coords):
        P[:, _COORDINATES.index(c)] = values[:, 1 + j]
    R = np.broadcast_to(np.eye(3), (t.shape[0], 3, 3)).copy()
    task = Task.parse([f"v{c}" for c in coords])
    return ToolPath(t, P, R, task)
