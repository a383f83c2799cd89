"""Ranking arms by global fault tolerance: the size of their failure-tolerant workspace.

docs/theory.md §7.7: structures from the same optimal Jacobian (column permutations
and sign flips, ``ftpin design family``) are locally identical but globally different
(Ben-Gharbia, Maciejewski & Roberts, IEEE T-RO 30(2):516, 2014).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ftpin.arm import Arm
from ftpin.errors import FtpinError
from ftpin.workspace.ftw import failure_tolerant_workspace
from ftpin.workspace.limits import JointLimits
from ftpin.workspace.optimize import optimal_limits

__all__ = ["RankedArm", "rank_by_workspace"]


@dataclass(frozen=True)
class RankedArm:
    """One arm of a ranking.

    Attributes:
        rank: 1 for the largest FTW.
        name: The arm's name.
        measure: FTW area [m^2] or volume [m^3].
        share: FTW / W.
        limits: The artificial limits used.
    """

    rank: int
    name: str
    measure: float
    share: float
    limits: JointLimits

    def to_dict(self) -> dict[str, Any]:
        """JSON description."""
        return {
            "rank": self.rank,
            "name": self.name,
            "ftw": self.measure,
            "share_of_w": self.share,
            "artificial_limits": self.limits.to_dict(),
        }


def rank_by_workspace(
    arms: Sequence[Arm | str],
    limits: str | Mapping[str, tuple[float, float]] | None = None,
    *,
    task: str | None = None,
    failures: int = 1,
    resolution: float = 0.05,
    starts: int = 40,
    seed: int | None = 0,
) -> list[RankedArm]:
    """Arms sorted by FTW measure, largest first.

    Args:
        arms: Arms, or URDF texts / paths / known names (loaded with :meth:`Arm.load`).
        limits: ``"optimal"`` (each arm's optimal artificial limits, :func:`optimal_limits`),
            ``None`` (physical limits) or the same ``{joint: (lower, upper)}`` for every arm.
        task: Positional task (default each arm's).
        failures: f = 1 or 2.
        resolution: Cell edge [m].
        starts: Random starts of the optimiser (``limits="optimal"``).
        seed: Random seed.

    Raises:
        FtpinError: No arms, or ``limits`` is a string other than ``"optimal"``.
    """
    if not arms:
        raise FtpinError("rank_by_workspace needs at least one arm")
    if isinstance(limits, str) and limits != "optimal":
        raise FtpinError(f"limits must be 'optimal', None or a mapping; got {limits!r}")
    rows = []
    for a in arms:
        arm = a if isinstance(a, Arm) else Arm.load(a)
        lim: JointLimits | Mapping[str, tuple[float, float]] | None
        if limits == "optimal":
            lim = optimal_limits(
                arm,
                task=task,
                failures=failures,
                resolution=resolution,
                starts=starts,
                polish=1,
                seed=seed,
            ).limits
        else:
            lim = limits  # type: ignore[assignment]
        r = failure_tolerant_workspace(
            arm,
            lim,
            task=task,
            failures=failures,
            resolution=resolution,
            seed=seed,
            progress=False,
        )
        rows.append((r.ftw_measure, r.share, arm.name, r.artificial))
    rows.sort(key=lambda t: (-t[0], t[2]))
    return [RankedArm(i + 1, n, m, s, lim_) for i, (m, s, n, lim_) in enumerate(rows)]
