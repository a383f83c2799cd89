"""Ranking arms by global fault tolerance: the size of their failure-tolerant workspace.

docs/theory.md §7.7: structures from the same optimal Jacobian (column permutations
and sign flips, ``ftpin design family``) are locally identical but globally different
(Ben-Gharbia, Maciejewski & Roberts, IEEE T-RO 30(2):516, 2014). :func:`family_arms` turns
each structure of a family into an arm (its representative Jacobian variant, the DH table of
its joint lines, the URDF); :func:`rank_by_workspace` computes every arm's FTW, one task per
arm through :func:`ftpin.execution.resolve_execution` (in this process, or on Dask workers
that build the arm from its URDF text), and sorts them, largest FTW first.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ftpin.arm import Arm
from ftpin.checks import float_array
from ftpin.design import FamilyResult, dh_from_lines, permute_columns
from ftpin.dh import DHTable
from ftpin.errors import DesignError, FtpinError
from ftpin.execution import draw_seed, resolve_execution
from ftpin.io.urdf import from_dh
from ftpin.limits import MAX_RANKED_ARMS, limit_error
from ftpin.progress import progress_meter
from ftpin.tasks import Task
from ftpin.workspace.ftw import check_failures, failure_tolerant_workspace
from ftpin.workspace.grid import check_resolution, position_axes
from ftpin.workspace.joint_limits import JointLimits
from ftpin.workspace.optimum import optimal_limits

__all__ = ["FamilyArm", "RankedArm", "family_arms", "rank_by_workspace"]

LimitsSpec = str | Mapping[str, tuple[float, float]] | JointLimits | None


@dataclass(frozen=True)
class RankedArm:
    """One arm of a ranking.

    Attributes:
        rank: 1 for the largest FTW.
        name: The arm's name.
        measure: FTW area [m^2] or volume [m^3].
        share: FTW / W.
        limits: The artificial limits used [rad | m].
        index: The arm's position in the list given to :func:`rank_by_workspace` (0-based).
        w_measure: W's area [m^2] or volume [m^3] with those limits.
    """

    rank: int
    name: str
    measure: float
    share: float
    limits: JointLimits
    index: int = 0
    w_measure: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON description (rad | m, m^2 or m^3)."""
        return {
            "rank": self.rank,
            "name": self.name,
            "index": self.index,
            "ftw": self.measure,
            "w": self.w_measure,
            "share_of_w": self.share,
            "artificial_limits": self.limits.to_dict(),
        }


@dataclass(frozen=True)
class FamilyArm:
    """One structure of a family made into an arm.

    Attributes:
        group: Index of the structure in ``FamilyResult.groups`` (0-based).
        permutation: The representative column permutation (new column k = old column
            ``permutation[k]``; no sign flips: they never change the structure).
        table: The standard DH table of the variant's joint lines (docs/theory.md §5).
        urdf: The URDF text of the table (:func:`ftpin.io.urdf.from_dh`).
    """

    group: int
    permutation: tuple[int, ...]
    table: DHTable
    urdf: str


def family_arms(J: ArrayLike, family: FamilyResult, *, name: str = "structure") -> list[FamilyArm]:
    """Each structure of ``family`` as an arm: Jacobian variant -> DH table -> URDF.

    The variant of group g is ``J[:, representative]``; its columns are revolute joint lines
    (m; z) with the tool point at the origin (checked by :func:`ftpin.design.structure_family`),
    so each joint passes through its foot point z x m, and the DH table follows from the
    lines (:func:`ftpin.design.dh_from_lines`, docs/theory.md §5).

    Args:
        J: The (6, n) design Jacobian the family was computed from.
        family: Its :func:`ftpin.design.structure_family` result.
        name: Robot names are ``f"{name}{g + 1}"``.

    Raises:
        DesignError: ``family`` is not a FamilyResult; ``J`` is not finite or does not have
            the family's number of columns.
        LimitError: More groups than :data:`ftpin.limits.MAX_RANKED_ARMS`.
    """
    if not isinstance(family, FamilyResult):
        raise DesignError(
            f"family must be a FamilyResult (from ftpin.design.structure_family); got "
            f"{family!r:.80} of type {type(family).__name__}"
        )
    A = float_array(J, "the design Jacobian")
    if not np.all(np.isfinite(A)):
        raise DesignError("the design Jacobian has non-finite entries (NaN or inf)")
    if A.ndim != 2 or A.shape != (6, family.n):
        raise DesignError(
            f"the family has {family.n} joints, so J must be 6 x {family.n}; got shape {A.shape}"
        )
    _check_count(len(family.groups), "structures")
    out = []
    for g, group in enumerate(family.groups):
        V = permute_columns(A, group.representative)
        z, m = V[3:], V[:3]
        z = z / np.linalg.norm(z, axis=0)
        feet = np.cross(z.T, m.T).T  # the foot point of the tool point on each axis
        table = dh_from_lines(z, feet, "R" * family.n, name=f"{name}{g + 1}")
        out.append(FamilyArm(g, tuple(group.representative), table, from_dh(table)))
    return out


def _check_count(n: int, what: str) -> None:
    if n > MAX_RANKED_ARMS:
        raise limit_error(
            f"ranking {n} {what} by workspace",
            n,
            "MAX_RANKED_ARMS",
            unit=what,
            hint="rank fewer (e.g. --limit)",
        )


@dataclass(frozen=True)
class _Settings:
    """What every ranking task needs (shipped once per worker)."""

    limits: LimitsSpec
    task: str | None
    failures: int
    resolution: float
    starts: int
    seed: int | None


def _rank_one(
    s: _Settings, item: tuple[int, Arm | str]
) -> tuple[int, str, float, float, float, JointLimits]:
    """One arm's FTW, in this process: (index, name, FTW, W, share, limits).

    A string is a URDF text, path or known name: the worker builds the arm.
    """
    index, robot = item
    arm = robot if isinstance(robot, Arm) else Arm.load(robot)
    lim: LimitsSpec = s.limits
    if lim == "optimal":  # in-process on this worker: never a cluster inside a worker
        lim = optimal_limits(
            arm,
            task=s.task,
            failures=s.failures,
            resolution=s.resolution,
            starts=s.starts,
            polish=1,
            seed=s.seed,
        ).limits
    r = failure_tolerant_workspace(
        arm,
        lim,  # type: ignore[arg-type]
        task=s.task,
        failures=s.failures,
        resolution=s.resolution,
        seed=s.seed,
        progress=False,
    )
    return index, arm.name, r.ftw_measure, r.w_measure, r.share, r.artificial


def rank_by_workspace(
    arms: Sequence[Arm | str],
    limits: LimitsSpec = None,
    *,
    task: str | Task | None = None,
    failures: int = 1,
    resolution: float = 0.05,
    starts: int = 40,
    seed: int | None = 0,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | None = None,
) -> list[RankedArm]:
    """Arms sorted by FTW measure, largest first (ties: by name, then input order).

    One task per arm runs :func:`~ftpin.workspace.failure_tolerant_workspace` (and, with
    ``limits="optimal"``, :func:`~ftpin.workspace.optimal_limits` first, its starts too)
    in-process on its worker; a task carries the arm's URDF text (or the pickled
    :class:`Arm`). The result is the same wherever the tasks run.

    Args:
        arms: Arms, or URDF texts / paths / known names (loaded with :meth:`Arm.load`), at
            most :data:`ftpin.limits.MAX_RANKED_ARMS`.
        limits: ``"optimal"`` (each arm's optimal artificial limits), ``None`` or
            ``"physical"`` (physical limits) or the same ``{joint: (lower, upper)}`` [rad | m]
            for every arm.
        task: Positional task (default each arm's).
        failures: f = 1 or 2.
        resolution: Cell edge [m].
        starts: Random starts of the optimiser (``limits="optimal"``).
        seed: Random seed (``None``: one drawn here, used for every arm).
        client, workers, scheduler: Where the tasks run (a Dask client, a local cluster of
            this many workers, a scheduler address; default this process), as in
            :func:`ftpin.execution.resolve_execution`.
        progress: Progress bar over the arms (None: on a terminal).

    Raises:
        FtpinError: No arms, or ``limits`` is a string other than ``"optimal"``/``"physical"``.
        TaskError, FailureSetError, ResolutionError: A task that is not positional, f not 1
            or 2, a resolution <= 0 (before any work).
        LimitError: More than :data:`ftpin.limits.MAX_RANKED_ARMS` arms (before any work).
        ftpin.ExecutionError: Bad ``client``/``workers``/``scheduler`` or ``seed``.
    """
    if not arms:
        raise FtpinError("rank_by_workspace needs at least one arm")
    _check_count(len(arms), "arms")
    if isinstance(limits, str):
        if limits not in ("optimal", "physical"):
            raise FtpinError(
                f"limits must be 'optimal', 'physical', None or a mapping; got {limits!r}"
            )
        limits = None if limits == "physical" else limits
    t = None if task is None else ",".join(Task.parse(task).rows)
    if t is not None:
        position_axes(t)  # a task that is not positional fails before any work
    check_failures(failures)
    h = check_resolution(resolution)
    # one seed for every arm, drawn here (seed=None), so no worker draws its own
    settings = _Settings(limits, t, int(failures), h, int(starts), draw_seed(seed))
    items = [(i, a) for i, a in enumerate(arms)]
    with resolve_execution(client, workers, scheduler) as ex:
        with progress_meter(progress, "ranking by workspace", unit="arm") as meter:
            rows = ex.map(_rank_one, items, shared=settings, progress=meter)
    rows.sort(key=lambda r: (-r[2], r[1], r[0]))
    return [
        RankedArm(k + 1, name, ftw, share, lim, index, w)
        for k, (index, name, ftw, w, share, lim) in enumerate(rows)
    ]
