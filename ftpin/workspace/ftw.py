"""The failure-tolerant workspace of an arm: W, the post-failure sets and their intersection.

docs/theory.md §7.1: W = x(A_1 × … × A_n); joint k locked at θ ∈ A_k leaves
W_k(θ) = x({θ} × Π_{j≠k} Φ_j); FTW = W ∩ ⋂_k ⋂_{θ ∈ A_k} W_k(θ), and for up to f failures
the intersection runs over every set of at most f joints and every combination of their lock
angles. :func:`failure_tolerant_workspace` computes it with the exact planar method
(:mod:`ftpin.workspace.planar`) or the general sampled method (:mod:`ftpin.workspace.sampled`).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.checks import is_real
from ftpin.errors import FailureSetError, FtpinError
from ftpin.execution import Execution, draw_seed, resolve_execution
from ftpin.io.files import check_writable, write_figure, write_npz
from ftpin.progress import ProgressCallback
from ftpin.tasks import Task
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.errors import PlanarArmError, ResolutionError
from ftpin.workspace.grid import POSITION_ROWS, TaskGrid, check_resolution, position_axes
from ftpin.workspace.joint_limits import JointLimits, artificial_limits, physical_limits
from ftpin.workspace.planar import Planar3R
from ftpin.workspace.sampled import failure_tables, reach_bound, sample_sets
from ftpin.workspace.tables import FailureTables

__all__ = [
    "METHODS",
    "FailureTolerantWorkspace",
    "check_failures",
    "default_resolution",
    "default_task",
    "failure_tolerant_workspace",
    "percent",
    "workspace_tables",
]

BoolArray = NDArray[np.bool_]

METHODS = ("auto", "exact", "sampled")
"""``exact``: planar 3R closed forms; ``sampled``: any arm; ``auto``: exact when it applies."""


@dataclass(frozen=True)
class FailureTolerantWorkspace:
    """W, the cells tolerant to each failure set, and the FTW, on a task-space grid.

    Attributes:
        robot: The arm's name.
        task: Task rows (e.g. ``("vx", "vy")``).
        grid: The task-space grid.
        method: ``"exact"`` or ``"sampled"``.
        failures: f, the number of simultaneous locked joints tolerated.
        artificial: Artificial limits A [rad | m].
        physical: Physical limits Φ [rad | m].
        w: (size,) cells of W.
        tolerant: For every set F of at most f arm joints (by name), the (size,) cells of W
            in ⋂_{θ ∈ A_F} W_F(θ).
        ftw: (size,) cells of the FTW.
        ftw_half: Cells of the FTW with half the samples (sampled method), else ``None``.
        seconds: Wall time [s].
        fk_seconds: Time in forward kinematics [s] (sampled method).
        set_seconds: Time in membership and set operations [s] (sampled method: cell and
            ring look-up, marking, reductions, tolerant sets).
        samples: Effective joint-space samples per pass (sampled method).
        note: Why the FTW is empty by dimension, or ``""``.
        symmetry: Kinematic structure the sampled method exploited.
        plane_point: The tool point at the arm's reference configuration (world) [m]: a
            2-D grid's plane passes through it.
    """

    robot: str
    task: tuple[str, ...]
    grid: TaskGrid
    method: str
    failures: int
    artificial: JointLimits
    physical: JointLimits
    w: BoolArray
    tolerant: dict[tuple[str, ...], BoolArray]
    ftw: BoolArray
    ftw_half: BoolArray | None = None
    seconds: float = 0.0
    fk_seconds: float = 0.0
    samples: dict[str, int] = field(default_factory=dict)
    note: str = ""
    symmetry: tuple[str, ...] = ()
    plane_point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    set_seconds: float = 0.0

    @property
    def measure_name(self) -> str:
        """``"area"`` (2-D task) or ``"volume"`` (3-D)."""
        return "area" if self.grid.dim == 2 else "volume"

    @property
    def unit(self) -> str:
        """``"m^2"`` or ``"m^3"``."""
        return f"m^{self.grid.dim}"

    @property
    def w_measure(self) -> float:
        """Area [m^2] or volume [m^3] of W."""
        return float(np.count_nonzero(self.w)) * self.grid.cell_measure

    @property
    def ftw_measure(self) -> float:
        """Area [m^2] or volume [m^3] of the FTW (cells counted whole)."""
        return float(np.count_nonzero(self.ftw)) * self.grid.cell_measure

    @property
    def share(self) -> float:
        """FTW / W (0 when W is empty)."""
        w = self.w_measure
        return self.ftw_measure / w if w > 0 else 0.0

    @property
    def band(self) -> float:
        """Measure of the FTW's boundary cells: the size of the resolution error.

        The sampled method counts every cell that meets the sets (an over-approximation by
        part of this band); the exact method counts cells by their centres (an error of
        either sign, well inside this band).
        """
        return float(np.count_nonzero(self.grid.boundary(self.ftw))) * self.grid.cell_measure

    @property
    def empty_within_band(self) -> bool:
        """The sampled method's FTW has cells, all of them boundary cells: the set may be
        empty (the method over-approximates by up to the boundary band, docs/theory.md §7.3;
        the planar 3R with full-circle limits, whose FTW is empty, shows 0.03-0.24 m^2)."""
        if self.method != "sampled" or not self.ftw.any():
            return False
        return not bool(np.any(self.ftw & ~self.grid.boundary(self.ftw)))

    def tolerant_measure(self, joints: tuple[str, ...]) -> float:
        """Measure of W ∩ ⋂_θ W_F(θ) for the failure set ``joints``."""
        return float(np.count_nonzero(self.tolerant[joints])) * self.grid.cell_measure

    @property
    def worst_failure(self) -> tuple[str, ...]:
        """The single-joint failure whose tolerant set is smallest."""
        singles = [k for k in self.tolerant if len(k) == 1]
        return min(singles, key=lambda k: (self.tolerant_measure(k), k))

    def to_dict(self) -> dict[str, Any]:
        """JSON description (angles in rad, measures in m^2 or m^3, times in s)."""
        out: dict[str, Any] = {
            "robot": self.robot,
            "task": list(self.task),
            "method": self.method,
            "failures": self.failures,
            "resolution": self.grid.resolution,
            "measure": self.measure_name,
            "unit": self.unit,
            "w": self.w_measure,
            "ftw": self.ftw_measure,
            "share_of_w": self.share,
            "boundary_band": self.band,
            "empty_within_band": self.empty_within_band,
            "tolerant": {
                ",".join(k): self.tolerant_measure(k) for k in sorted(self.tolerant, key=len)
            },
            "worst_failure": list(self.worst_failure),
            "artificial_limits": self.artificial.to_dict(),
            "physical_limits": self.physical.to_dict(),
            "grid": self.grid.to_dict(),
            "seconds": self.seconds,
        }
        if self.ftw_half is not None:
            out["ftw_half_samples"] = (
                float(np.count_nonzero(self.ftw_half)) * self.grid.cell_measure
            )
            out["samples"] = dict(self.samples)
            out["fk_seconds"] = self.fk_seconds
            out["symmetry"] = list(self.symmetry)
        if self.note:
            out["note"] = self.note
        return out

    def summary(self) -> str:
        """A few lines for the terminal."""
        u = self.unit
        lines = [
            f"{self.robot}: failure-tolerant workspace, task {','.join(self.task)}, "
            f"f = {self.failures}, {self.method} method, {self.grid.resolution:g} m cells",
            f"artificial limits: {self.artificial.describe()}",
            f"W {self.measure_name} {self.w_measure:.4g} {u}; FTW {self.ftw_measure:.4g} {u} "
            f"({percent(self.share)} of W; boundary band {self.band:.3g} {u})",
        ]
        if self.empty_within_band:
            lines.append(
                "empty within the boundary band: every FTW cell is a boundary cell, so the "
                "FTW may be empty (the sampled method over-approximates by up to the band)"
            )
        singles = sorted(k for k in self.tolerant if len(k) == 1)
        if singles:
            lines.append(
                "tolerant sets, each intersected with W (the points of W still reached "
                "wherever that joint locks in its artificial range):"
            )
        for k in singles:
            lines.append(f"  tolerant to {k[0]} locked: {self.tolerant_measure(k):.4g} {u}")
        if self.note:
            lines.append(self.note)
        lines.append(f"time {self.seconds:.2f} s")
        return "\n".join(lines)

    def save_npz(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """Write the grids (``w``, ``ftw``, ``tolerant__<joints>``), the grid's geometry
        (``origin``, ``resolution``, ``axes``, and ``plane_point``: a world point of a 2-D
        grid's plane [m]), the joints and their artificial and physical limits [rad | m].
        :func:`ftpin.workspace.load_workspace` reads it back."""
        check_writable(path, force=force)
        arrays: dict[str, Any] = {
            "plane_point": np.array(self.plane_point, dtype=float),
            "physical_lower": self.physical.lo,
            "physical_upper": self.physical.hi,
            "robot": np.array(self.robot),
            "w": self.w.reshape(self.grid.shape),
            "ftw": self.ftw.reshape(self.grid.shape),
            "origin": np.array(self.grid.origin),
            "resolution": np.array(self.grid.resolution),
            "axes": np.array([POSITION_ROWS[a] for a in self.grid.axes]),
            "joint_names": np.array(self.artificial.joint_names),
            "artificial_lower": self.artificial.lo,
            "artificial_upper": self.artificial.hi,
        }
        for k, v in self.tolerant.items():
            arrays["tolerant__" + "__".join(k)] = v.reshape(self.grid.shape)
        write_npz(path, arrays, force=force)

    def plot(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """PNG of W, the FTW and the boundary of the worst single failure's tolerant set: the
        plane of a 2-D task; for a 3-D task their projections along z, y and x (a column is
        drawn when any of its cells is in the set, so no cell is hidden)."""
        check_writable(path, force=force)
        from matplotlib.figure import Figure  # not pyplot: the caller's backend stays

        worst = self.worst_failure
        g = self.grid
        sets = [a.reshape(g.shape) for a in (self.w, self.ftw, self.tolerant[worst])]
        views: list[tuple[tuple[int, int], int | None]] = (
            [((0, 1), None)] if g.dim == 2 else [((0, 1), 2), ((0, 2), 1), ((1, 2), 0)]
        )
        fig = Figure(figsize=(5.6 * len(views), 5.6))
        axes = fig.subplots(1, len(views), squeeze=False)
        for ax, (plane, along) in zip(axes[0], views, strict=True):
            shown = sets if along is None else [np.any(m, axis=along) for m in sets]
            _panel(ax, g, plane, shown[0], shown[1], shown[2], worst[0])
            if along is not None:
                ax.set_title(f"projection along {POSITION_ROWS[g.axes[along]][1]}")
        fig.suptitle(
            f"{self.robot}: FTW {self.ftw_measure:.3g} {self.unit} "
            f"({percent(self.share)} of W), {g.resolution:g} m cells"
        )
        write_figure(path, fig, dpi=110, force=force)


def percent(share: float) -> str:
    """A share [1] as a percentage that shows a nonzero share as nonzero (0.16 %, 33 %)."""
    p = 100.0 * share
    if p == 0.0 or p >= 10.0:
        return f"{p:.0f} %"
    return "< 0.01 %" if p < 0.01 else f"{p:.2g} %"


def _panel(
    ax: Any,
    g: TaskGrid,
    plane: tuple[int, int],
    w: BoolArray,
    ftw: BoolArray,
    tol: BoolArray,
    worst: str,
) -> None:
    """W, the FTW and the tolerant set's boundary on the task axes ``plane`` of the grid."""
    from matplotlib.colors import ListedColormap

    x, y = (g.coordinates(a) for a in plane)
    img = np.where(ftw, 2, np.where(w, 1, 0))
    cmap = ListedColormap(["white", "#c8d7e6", "#2e8b57"])
    ext = g.extent(plane)
    ax.imshow(img.T, origin="lower", extent=ext, cmap=cmap, vmin=0, vmax=2, interpolation="nearest")
    if tol.any() and not tol.all():
        ax.contour(x, y, tol.T.astype(float), levels=[0.5], colors="crimson", linewidths=1.0)
    ax.plot([], [], color="#c8d7e6", lw=6, label="W")
    ax.plot([], [], color="#2e8b57", lw=6, label="FTW")
    empty = "" if tol.any() else ": empty"
    ax.plot([], [], color="crimson", lw=1, label=f"tolerant to {worst} locked (∩ W){empty}")
    ax.set_aspect("equal")
    for set_label, a in ((ax.set_xlabel, plane[0]), (ax.set_ylabel, plane[1])):
        set_label(f"{POSITION_ROWS[g.axes[a]][1]}, world frame [m]")
    ax.legend(loc="upper right", fontsize=8)


def default_task(arm: Arm) -> Task:
    """The arm's default task when it is positional, else ``position`` (x, y, z)."""
    t = Task.parse(arm.default_task)
    if len(t.rows) >= 2 and all(r in POSITION_ROWS for r in t.rows):
        return t
    if all(r in POSITION_ROWS for r in ("vx", "vy")) and t.name == "planar":
        return Task.parse("vx,vy")
    return Task.parse("position")


def default_resolution(arm: Arm, task: Task | str | None = None) -> float:
    """Reach / 60 for a 2-D task, reach / 30 for a 3-D one [m] (e.g. 5 cm for a Panda)."""
    t = default_task(arm) if task is None else Task.parse(task)
    chain = KinematicChain.from_arm(arm)
    r = reach_bound(chain, physical_limits(arm))
    return float(f"{r / (60 if len(t.rows) == 2 else 30):.2g}")


def failure_tolerant_workspace(
    arm: Arm,
    limits: JointLimits | Mapping[str, tuple[float, float]] | None = None,
    *,
    task: str | Task | None = None,
    failures: int = 1,
    resolution: float | None = None,
    method: str = "auto",
    hits: float = 20.0,
    seed: int | None = 0,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | ProgressCallback | None = None,
    w_area: bool = True,
    tables: FailureTables | None = None,
) -> FailureTolerantWorkspace:
    """The failure-tolerant workspace of ``arm`` (docs/theory.md §7.1).

    Args:
        arm: Any arm (revolute, continuous and prismatic joints).
        limits: Artificial limits ``{joint: (lower, upper)}`` [rad | m] (others: physical),
            or a :class:`JointLimits`; ``None``: the physical limits.
        task: Positional rows, e.g. ``"vx,vy"`` (area) or ``"position"`` (volume); default
            :func:`default_task`.
        failures: f = 1 or 2 locked joints.
        resolution: Cell edge h [m]; default :func:`default_resolution`.
        method: ``"exact"`` (planar 3R with full-circle joints), ``"sampled"`` or ``"auto"``.
        hits: Mean samples per cell and lock bin of the sampled method's first round.
        seed: Random seed of the sampled method.
        client, workers, scheduler: Where the sampled method's chunks run: a Dask client, a
            local cluster of this many worker processes, or a scheduler address
            (``tcp://HOST:PORT``); default this process (:func:`ftpin.execution.resolve_execution`).
            The result is the same wherever they run.
        progress: A :data:`ftpin.progress.ProgressCallback` (reports over the sampled
            method's samples, never backwards as rounds are added, with the time left), or the
            bar (None: on a terminal, True always, False never).
        w_area: ``False``: the exact method tests W only where the FTW can be (for
            optimisers; W's measure is then not W's).
        tables: The sampled method's failure tables of every A
            (:func:`ftpin.workspace.sampled.failure_tables`, for optimisers): only W is
            sampled, and completed only where the FTW can be.

    Raises:
        TaskError: A task that is not positional.
        FtpinError: ``arm`` is not an :class:`Arm`; ``hits`` is not a number > 0.
        ftpin.ExecutionError: ``seed`` is not a non-negative integer (or None).
        JointRangeError: Bad artificial limits.
        ResolutionError: resolution <= 0, or over the diameter of the arm's reach.
        LimitError: A grid or table over the bounds of :mod:`ftpin.limits`.
        FailureSetError: f not 1 or 2.
        PlanarArmError: ``method="exact"`` on an arm it does not cover.
    """
    t_start = time.perf_counter()
    _check_options(arm, failures, method, hits, seed)
    t = default_task(arm) if task is None else Task.parse(task)
    axes = position_axes(t)
    # bad options fail here; the cluster starts only if the sampled method uses it
    with resolve_execution(client, workers, scheduler, lazy=True) as ex:
        given_phys, given_art = physical_limits(arm), artificial_limits(arm, limits)
        # what the methods compute with (docs/theory.md §7.1)
        art = given_art.one_turn().centred(given_phys.full_circle)
        phys = given_phys.containing(art)
        h = check_resolution(resolution) if resolution is not None else default_resolution(arm, t)
        chain, grid = _chain_and_grid(arm, phys, axes, h)
        planar = _planar_method(arm, axes, phys, method)
        note = _degenerate_note(int(np.count_nonzero(~chain.inert)), failures, len(axes))
        names = arm.joint_names
        ftw_half: BoolArray | None = None
        samples: dict[str, int] = {}
        fk_s = set_s = 0.0
        symmetry: tuple[str, ...] = ()
        if planar is not None:
            w, tol_idx = planar.sets(grid, art, failures, full_w=w_area)
            used = "exact"
            tol_idx = {k: v & w for k, v in tol_idx.items()}
        else:
            res = sample_sets(
                chain,
                grid,
                art,
                phys,
                failures=failures if not note else 1,
                hits=hits,
                seed=seed,
                progress=progress,
                execution=ex,
                tables=tables,
            )
            w, tol_idx, used = res.w, dict(res.tolerant), "sampled"
            half = dict(res.tolerant_half)
            samples, fk_s, symmetry = res.samples, res.fk_seconds, res.symmetry
            set_s = res.other_seconds
            ftw_half = _intersect(w, half, chain, failures, names)[1]
        tolerant, ftw = _intersect(w, tol_idx, chain, failures, names)
        if note:
            ftw = np.zeros_like(w)
            ftw_half = None if ftw_half is None else np.zeros_like(w)
            for k in tolerant:
                if len(k) == failures:
                    tolerant[k] = np.zeros_like(w)
        return FailureTolerantWorkspace(
            arm.name,
            t.rows,
            grid,
            used,
            failures,
            given_art,
            given_phys,
            w,
            tolerant,
            ftw,
            ftw_half,
            time.perf_counter() - t_start,
            fk_s,
            samples,
            note,
            symmetry,
            tuple(float(v) for v in arm.tip_placement(arm.q_ref).translation),  # type: ignore[arg-type]
            set_s,
        )


def workspace_tables(
    arm: Arm,
    task: str | Task | None,
    failures: int,
    resolution: float,
    *,
    seed: int | None = 0,
    execution: Execution | None = None,
) -> FailureTables:
    """The sampled method's failure tables of ``arm`` for every artificial limits A on the
    grid of :func:`failure_tolerant_workspace` at ``resolution`` [m]
    (:func:`ftpin.workspace.sampled.failure_tables`; its ``tables``, for optimisers)."""
    t = default_task(arm) if task is None else Task.parse(task)
    phys = physical_limits(arm).one_turn()
    chain, grid = _chain_and_grid(arm, phys, position_axes(t), check_resolution(resolution))
    return failure_tables(
        chain, grid, phys, failures=failures, seed=seed, progress=False, execution=execution
    )


def _chain_and_grid(
    arm: Arm, phys: JointLimits, axes: Any, h: float
) -> tuple[KinematicChain, TaskGrid]:
    """The arm's kinematic chain and the task grid of cell edge ``h`` over its reach.

    Raises:
        FtpinError: The reach overflows float64.
        ResolutionError: ``h`` is over the diameter of the reach.
    """
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused below
        chain = KinematicChain.from_arm(arm)
        reach = reach_bound(chain, phys)
    if not np.isfinite(reach):
        raise FtpinError(
            f"the reach of {arm.name!r} overflows float64 (its links or prismatic limits "
            f"are too long for a workspace grid)"
        )
    if h > 2 * reach:  # one cell would hold all of W: its measure would be h^d
        raise ResolutionError(
            f"resolution {h:g} m is coarser than the diameter of the arm's reach "
            f"(2 x {reach:.3g} m); use a finer resolution"
        )
    grid = TaskGrid.around(axes, chain.base_point, reach + h, h)
    return chain, grid


def _check_options(
    arm: object, failures: object, method: object, hits: object, seed: int | None
) -> None:
    """Refuse an arm that is not an :class:`Arm`, a failure count other than 1 or 2, an
    unknown method, a mean sample count that is not a positive number, or a bad seed."""
    if not isinstance(arm, Arm):
        raise FtpinError(
            f"the arm must be an ftpin.Arm; got {arm!r:.80} of type {type(arm).__name__} "
            "(build one with ftpin.Arm.load(name_or_urdf))"
        )
    if not (is_real(hits) and math.isfinite(float(hits)) and float(hits) > 0):  # type: ignore[arg-type]
        raise FtpinError(f"hits (mean samples per cell) must be a number > 0; got {hits!r}")
    if seed is not None:
        draw_seed(seed)
    check_failures(failures, method)


def check_failures(failures: object, method: object = "auto") -> None:
    """Refuse a failure count other than 1 or 2 and a workspace method not in
    :data:`METHODS`.

    Raises:
        FailureSetError: ``failures`` is not the integer 1 or 2.
        FtpinError: An unknown method.
    """
    integer = isinstance(failures, (int, np.integer)) and not isinstance(failures, bool)
    if not integer or failures not in (1, 2):
        raise FailureSetError(f"failures must be 1 or 2 locked joints; got {failures!r}")
    if method not in METHODS:
        raise FtpinError(f"unknown workspace method {method!r}; use one of {', '.join(METHODS)}")


def _planar_method(arm: Arm, axes: Any, phys: JointLimits, method: str) -> Planar3R | None:
    """The exact planar-3R model when ``method`` allows it and the arm is one, else None."""
    if method not in ("auto", "exact"):
        return None
    try:
        return Planar3R.from_arm(arm, axes, phys)
    except PlanarArmError:
        if method == "exact":
            raise
        return None


def _degenerate_note(active: int, failures: int, dims: int) -> str:
    """Why the FTW is empty when fewer tool-moving joints than task dimensions remain."""
    if active - failures >= dims:
        return ""
    what = ("area", "volume")[dims - 2]
    return (
        f"with {failures} of the {active} joints that move the tool locked, fewer than "
        f"{dims} remain: every post-failure workspace has zero {what}, so the FTW is empty"
    )


def _intersect(
    w: BoolArray,
    tol_idx: Mapping[tuple[int, ...], BoolArray],
    chain: KinematicChain,
    failures: int,
    names: tuple[str, ...],
) -> tuple[dict[tuple[str, ...], BoolArray], BoolArray]:
    """Tolerant sets of every set of at most f joints (a joint that cannot move the tool
    adds no constraint) and their intersection with W."""
    tolerant: dict[tuple[str, ...], BoolArray] = {}
    ftw = w.copy()
    for f in range(1, failures + 1):
        for s in combinations(range(chain.n), f):
            act = tuple(k for k in s if not chain.inert[k])
            v = w.copy() if not act else (tol_idx.get(act, np.zeros_like(w)) & w)
            tolerant[tuple(names[k] for k in s)] = v
            ftw &= v
    return tolerant, ftw
