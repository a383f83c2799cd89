"""Probability of task completion: how likely a task point stays reachable as joints fail.

docs/theory.md §7.5 (after Xie & Maciejewski, IEEE T-RO 38(1):616, 2022). Joints
fail independently, joint i with probability p_i over the task's duration, and a failed
joint locks at an angle of A_i nobody chooses. A point x of W is *completed* under a failure
set F when it stays reachable for every lock angle, x ∈ ⋂_{θ ∈ A_F} W_F(θ) (the tolerant set
of F; the empty set of failures: x ∈ W). With at most f failures tolerated,

    P(x) = Σ_{F, |F| ≤ f, x tolerant to F}  Π_{i ∈ F} p_i  Π_{j ∉ F} (1 − p_j),

and more than f failures count as not completed. P = 1 − (probability of a failure) on the
FTW when every set of up to f joints is tolerated, and P(x) ≥ Π_j (1 − p_j) on W.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.errors import FtpinError
from ftpin.io.files import check_writable, write_figure, write_npz
from ftpin.workspace.errors import ProbabilityError
from ftpin.workspace.ftw import FailureTolerantWorkspace
from ftpin.workspace.grid import POSITION_ROWS, TaskGrid

__all__ = ["CompletionMap", "completion_probability", "failure_probabilities"]

FloatArray = NDArray[np.float64]


def failure_probabilities(
    joint_names: Sequence[str], p: float | Sequence[float] | Mapping[str, float]
) -> FloatArray:
    """Per-joint failure probabilities (n,) from one number, a list, or ``{joint: p}``.

    Raises:
        ProbabilityError: A value outside [0, 1], the wrong count, or an unknown joint.
    """
    n = len(joint_names)
    if isinstance(p, Mapping):
        out = np.zeros(n)
        for name, v in p.items():
            if name not in joint_names:
                raise ProbabilityError(
                    f"failure probability for {name!r}, which is not an arm joint; the arm's "
                    f"joints are {', '.join(joint_names)}"
                )
            out[list(joint_names).index(name)] = _prob(v, name)
        return out
    if isinstance(p, (str, int, float, np.floating, np.integer)) and not isinstance(p, bool):
        return np.full(n, _prob(p, "every joint"))
    try:
        if isinstance(p, bool):
            raise TypeError("bool")
        vals = list(p)  # type: ignore[arg-type]
    except TypeError:
        raise ProbabilityError(
            f"failure probabilities must be one number, one per joint, or {{joint: p}}; got "
            f"{p!r:.80} of type {type(p).__name__}"
        ) from None
    if len(vals) != n:
        raise ProbabilityError(
            f"{len(vals)} failure probabilities for {n} joints ({', '.join(joint_names)})"
        )
    return np.array([_prob(v, j) for v, j in zip(vals, joint_names, strict=True)])


def _prob(v: Any, what: str) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ProbabilityError(
            f"failure probability of {what} must be a number; got {v!r}"
        ) from None
    if not (0.0 <= x <= 1.0) or math.isnan(x):
        raise ProbabilityError(f"failure probability of {what} must be in [0, 1]; got {v!r}")
    return x


@dataclass(frozen=True)
class CompletionMap:
    """The probability of task completion over W.

    Attributes:
        robot: The arm's name.
        grid: The task-space grid.
        probability: (size,) P(x) on cells of W, NaN elsewhere.
        p: Per-joint failure probabilities.
        joint_names: The arm's joints.
        failures: f, the failures tolerated.
    """

    robot: str
    grid: TaskGrid
    probability: FloatArray
    p: FloatArray
    joint_names: tuple[str, ...]
    failures: int

    @property
    def mean(self) -> float:
        """Mean of P over W (a task point drawn uniformly from W)."""
        v = self.probability[np.isfinite(self.probability)]
        return float(v.mean()) if v.size else 0.0

    @property
    def minimum(self) -> float:
        """Smallest P over W."""
        v = self.probability[np.isfinite(self.probability)]
        return float(v.min()) if v.size else 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON summary."""
        return {
            "robot": self.robot,
            "failures": self.failures,
            "failure_probability": dict(zip(self.joint_names, map(float, self.p), strict=True)),
            "mean_over_w": self.mean,
            "min_over_w": self.minimum,
            "no_failure": float(np.prod(1 - self.p)),
            "resolution": self.grid.resolution,
        }

    def save_npz(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """Write ``probability`` (grid-shaped, NaN outside W) and the grid's geometry."""
        check_writable(path, force=force)
        write_npz(
            path,
            dict(
                probability=self.probability.reshape(self.grid.shape),
                origin=np.array(self.grid.origin),
                resolution=np.array(self.grid.resolution),
                axes=np.array([POSITION_ROWS[a] for a in self.grid.axes]),
                p=self.p,
            ),
            force=force,
        )

    def plot(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """PNG of P over W (3-D: the horizontal slice through the middle of W)."""
        check_writable(path, force=force)
        from matplotlib.figure import Figure  # not pyplot: the caller's backend stays

        g = self.grid
        P = self.probability.reshape(g.shape)
        title = f"{self.robot}: probability of task completion (f = {self.failures})"
        if g.dim == 3:
            zs = np.flatnonzero(np.isfinite(P).any(axis=(0, 1)))
            iz = int(zs[len(zs) // 2]) if zs.size else 0
            P = P[:, :, iz]
            title += f", z = {g.coordinates(2)[iz]:.2f} m"
        fig = Figure(figsize=(6.4, 5.4))
        ax = fig.subplots()
        im = ax.imshow(
            P.T, origin="lower", extent=g.extent(), cmap="viridis", interpolation="nearest"
        )
        fig.colorbar(im, ax=ax, label="P(task completed)")
        ax.set_aspect("equal")
        ax.set_xlabel(f"{POSITION_ROWS[g.axes[0]][1]} [m]")
        ax.set_ylabel(f"{POSITION_ROWS[g.axes[1]][1]} [m]")
        ax.set_title(title, fontsize=9)
        write_figure(path, fig, dpi=110, force=force)


def completion_probability(
    ftw: FailureTolerantWorkspace, p: float | Sequence[float] | Mapping[str, float]
) -> CompletionMap:
    """P(x) over W from the tolerant sets of ``ftw`` (see the module docstring).

    Args:
        ftw: A failure-tolerant workspace (its f bounds the failures tolerated).
        p: Failure probability of every joint, one per joint, or ``{joint: p}`` (others 0).

    Raises:
        FtpinError: ``ftw`` is not a :class:`FailureTolerantWorkspace`.
        ProbabilityError: Bad probabilities (see :func:`failure_probabilities`).
    """
    if not isinstance(ftw, FailureTolerantWorkspace):
        raise FtpinError(
            f"completion_probability needs a FailureTolerantWorkspace (from "
            f"failure_tolerant_workspace); got {ftw!r:.80} of type {type(ftw).__name__}"
        )
    names = ftw.artificial.joint_names
    pv = failure_probabilities(names, p)
    w = ftw.w
    total = np.zeros(w.shape)
    total[w] = float(np.prod(1 - pv))
    for joints, tol in ftw.tolerant.items():
        idx = [names.index(j) for j in joints]
        prob = float(np.prod(pv[idx]) * np.prod(np.delete(1 - pv, idx)))
        total[tol & w] += prob
    out = np.where(w, total, np.nan)
    return CompletionMap(ftw.robot, ftw.grid, out, pv, names, ftw.failures)
