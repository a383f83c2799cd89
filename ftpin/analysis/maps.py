"""Configuration-space maps: any index over a grid of two joints, the others held fixed.

:func:`configuration_map` evaluates an index (see :data:`MAP_INDICES`) on a grid over two arm
joints of any index, with every other joint at a fixed configuration (default: the arm's
reference). The result, a :class:`ConfigurationMap`, saves the raw grid as ``.npz`` and plots
it as a contour plot or a 3-D mesh (PNG/SVG, matplotlib). The dissertation's Figures 6.3, 6.4,
6.6-6.13 are such maps of its planar 3R over (theta2, theta3).

Index names (``J`` is an arm joint name, or several joined by ``+``; ``f`` defaults to 1):

===================================== ===========================================================
``manipulability``                     w = sqrt(det J J^T) (4.1)
``min_singular_value``                 sigma_min of J (0 where singular)
``condition_number``                   sigma_max / sigma_min (6.7) (inf where singular)
``dynamic_manipulability``             d = w(J H^-1) (4.8)
``min_relative[:f]``                   min over f-joint locked sets of rho_S (4.4); alias
                                       ``worst_relative[:f]``; undefined (nan) where singular
``min_reduced[:f]``                    min over f-joint locked sets of w_S (4.3) (Figure 6.3)
``relative:J`` / ``reduced:J``         rho_S / w_S of the locked set J
``dynamic_locked:J``                   w(J_A (H_AA)^-1), physical (docs/theory.md §3 and §8)
``dynamic_locked_published:J``         the dissertation's w(J_A (H^-1)_AA) (4.10), (6.20)
                                       (Figure 6.8)
``dynamic_free:J``                     w((J H^-1)[:, A]) (4.19), (6.19) (Figure 6.6)
``relative_dynamic_locked:J``          dynamic_locked / d (also ``_published``, ``_free``)
``min_dynamic_locked[:f]``             min over f-joint sets of dynamic_locked (also ``_free``)
``holding_margin[:J]``                 under gravity (``gravity``), min over the healthy joints
                                       (J locked) of 1 - |tau_j| / tau_max_j [1] (docs/theory.md
                                       §9.1): < 0 where they cannot hold the arm
``holding_torque:J``                   the holding torque g_J(q) of one joint [N m | N]
``arrest_margin:J``                    J free-swinging: min over them of min(-lower, upper), the
                                       smaller acceleration the healthy joints can give a free
                                       joint [rad/s^2 | m/s^2] (§9.3): > 0 where arrestable
===================================== ===========================================================
"""

from __future__ import annotations

import math
import os
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin import kernel
from ftpin.analysis.matrices import fill_matrices
from ftpin.analysis.request import (
    DEFAULT_CHUNK,
    AnalysisRequest,
    Scales,
    check_arm,
    check_chunk,
    limit_scales,
)
from ftpin.analysis.statistics import image_format
from ftpin.analysis.units import MIXED, IndexUnits, index_words, labelled
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError, FtpinError
from ftpin.execution import resolve_execution
from ftpin.io.files import check_writable, write_figure, write_npz
from ftpin.limits import MAX_MAP_GRID_POINTS, limit_error
from ftpin.physics import actuator_limits, arrest, check_gravity, holding_torques
from ftpin.progress import ProgressCallback, progress_meter
from ftpin.tasks import Task

__all__ = [
    "MAP_INDICES",
    "MAX_GRID_POINTS",
    "ConfigurationMap",
    "MapIndex",
    "configuration_map",
    "parse_map_index",
]

FloatArray = NDArray[np.float64]

MAP_INDICES: tuple[str, ...] = (
    "manipulability",
    "min_singular_value",
    "condition_number",
    "dynamic_manipulability",
    "min_relative[:f]",
    "worst_relative[:f]",
    "min_reduced[:f]",
    "relative:JOINT[+JOINT...]",
    "reduced:JOINT[+JOINT...]",
    "dynamic_locked:JOINT[+...]",
    "dynamic_locked_published:JOINT[+...]",
    "dynamic_free:JOINT[+...]",
    "relative_dynamic_locked:JOINT[+...]",
    "relative_dynamic_locked_published:JOINT[+...]",
    "relative_dynamic_free:JOINT[+...]",
    "min_dynamic_locked[:f]",
    "min_dynamic_free[:f]",
    "holding_margin[:JOINT+...]",
    "holding_torque:JOINT",
    "arrest_margin:JOINT[+...]",
)
"""The index names :func:`configuration_map` understands."""

MAX_GRID_POINTS: int = MAX_MAP_GRID_POINTS
"""Largest number of grid points (configurations) of one map
(:data:`ftpin.limits.MAX_MAP_GRID_POINTS`)."""

_US_PER_POINT = 8.0  # rough cost per configuration of the batched math [µs] (benchmarks/)

_PLAIN = ("manipulability", "min_singular_value", "condition_number", "dynamic_manipulability")
_WORST = ("min_relative", "worst_relative", "min_reduced", "min_dynamic_locked", "min_dynamic_free")
_NAMED = (
    "relative",
    "reduced",
    "dynamic_locked",
    "dynamic_locked_published",
    "dynamic_free",
    "relative_dynamic_locked",
    "relative_dynamic_locked_published",
    "relative_dynamic_free",
)
_PHYSICS = {  # under gravity (docs/theory.md §9): their words
    "holding_margin": "holding margin under gravity",
    "holding_torque": "holding torque under gravity",
    "arrest_margin": "arrest margin under gravity",
}

CLIP_QUANTILE = 0.95
"""A condition-number map's colour scale stops at this quantile of its finite values (cond -> inf
near singularities); the plot says so (:attr:`ConfigurationMap.clip_note`)."""


def _unknown_index(name: str) -> FtpinError:
    return FtpinError(
        f"unknown index {name!r}; valid indices: {', '.join(MAP_INDICES)} "
        "(JOINT is an arm joint name, f a number of failed joints)"
    )


@dataclass(frozen=True)
class MapIndex:
    """A parsed map index.

    Attributes:
        name: The name as given.
        kind: Base name (e.g. ``"dynamic_free"``).
        joints: Column indices of the named failure set (``relative:J`` kinds), else ``()``.
        f: Failure-set size of the ``min_*`` kinds, else ``len(joints)``.
        dynamic: Whether it needs the inertia matrix.
        label: Its words (:func:`ftpin.analysis.units.index_words`), for plots.
    """

    name: str
    kind: str
    joints: tuple[int, ...]
    f: int
    dynamic: bool
    label: str

    def failures(self, n: int) -> list[tuple[tuple[int, ...], tuple[int, ...]]]:
        """The (locked, free) failures the kernel computes for this index on an n-joint arm."""
        if self.kind in _WORST:
            sets = [tuple(int(j) for j in s) for s in ix.failure_sets(n, self.f)]
            return [((), s) if self.kind.endswith("free") else (s, ()) for s in sets]
        if self.kind in _NAMED:
            free = self.kind.endswith("dynamic_free")
            return [((), self.joints) if free else (self.joints, ())]
        return []

    def evaluate(self, res: kernel.KernelResult) -> FloatArray:
        """The index at every configuration of a kernel result, ``(N,)``."""
        k = self.kind
        if k in _PLAIN:
            return np.asarray(getattr(res, k), dtype=float)
        field = "relative" if k in ("min_relative", "worst_relative", "relative") else "dynamic"
        if k in ("min_reduced", "reduced"):
            field = "reduced"
        elif k.endswith("published"):
            field = "published"
        v = getattr(res, field)
        if k in _WORST:
            return np.asarray(np.min(v, axis=1), dtype=float)  # nan stays nan (singular rows)
        return res.over_d(v[:, 0]) if k.startswith("relative_") else np.asarray(v[:, 0], float)

    def physics_unit(self, arm: Arm) -> str:
        """The unit of a physics index: ``"1"`` (margin), ``"N m"``/``"N"`` (torque),
        ``"rad/s^2"``/``"m/s^2"`` (arrest margin; ``"mixed"`` over both joint types)."""
        if self.kind == "holding_margin":
            return "1"
        prismatic = {arm.joint_types[j] == "prismatic" for j in self.joints}
        if self.kind == "holding_torque":
            return "N" if prismatic == {True} else "N m"
        return MIXED if len(prismatic) > 1 else "m/s^2" if prismatic == {True} else "rad/s^2"

    def physics(self, arm: Arm, Q: FloatArray, gravity: FloatArray) -> FloatArray:
        """A physics index (``holding_margin``, ``holding_torque``, ``arrest_margin``) at the
        configurations ``Q`` ``(N, n)`` under ``gravity`` [m/s²], ``(N,)``."""
        if self.kind == "arrest_margin":
            a = arrest(arm, Q, list(self.joints), (), gravity)
            return np.asarray(np.min(np.minimum(-a.lower, a.upper), axis=-1), dtype=float)
        locked = self.joints if self.kind == "holding_margin" else ()
        h = holding_torques(arm, Q, locked, gravity)
        if self.kind == "holding_torque":
            return np.asarray(h.torque[:, self.joints[0]], dtype=float)
        return np.asarray(h.holding_margin, dtype=float)


def parse_map_index(name: str, arm: Arm) -> MapIndex:
    """Parse an index name (see :data:`MAP_INDICES`) for ``arm``.

    Raises:
        FtpinError: Unknown index name (lists the valid ones) or a bad ``:f``.
        UnknownJointError: A joint of ``name:JOINT`` is not an arm joint (lists them).
    """
    if not isinstance(name, str) or not name.strip():
        raise _unknown_index(str(name))
    text = name.strip()
    base, colon, arg = text.partition(":")
    base = base.strip().lower()
    if base in _PLAIN:
        if colon:
            raise FtpinError(f"index {base!r} takes no ':' argument; got {name!r}")
        return MapIndex(text, base, (), 0, base == "dynamic_manipulability", index_words(base))
    if base in _WORST:
        f = 1
        if colon:  # 'min_relative:' with nothing after the ':' is not min_relative:1
            try:
                f = int(arg)
            except ValueError:
                raise FtpinError(
                    f"index {name!r}: the number of failures after ':' must be an "
                    f"integer in 1..{arm.n - 1}"
                ) from None
        if not 1 <= f <= arm.n - 1:
            raise FtpinError(
                f"index {name!r}: the number of failures must be in "
                f"1..{arm.n - 1} for an arm of {arm.n} joints"
            )
        label = index_words(f"{base}:{f}")
        return MapIndex(text, base, (), f, base.startswith("min_dynamic"), label)
    if base == "holding_margin" and not arg.strip():
        if colon:
            raise FtpinError(f"index {name!r}: name the locked joint(s) after ':', or drop it")
        return MapIndex(text, base, (), 0, True, _PHYSICS[base])
    if base in _NAMED or base in _PHYSICS:
        if not arg.strip():
            raise FtpinError(
                f"index {base!r} needs the failed joint(s): {base}:JOINT "
                f"(JOINT one of {', '.join(arm.joint_names)}; several joined by +)"
            )
        names = [j.strip() for j in arg.split("+")]
        cols = arm.joint_indices(names)  # UnknownJointError lists the arm's joints
        if len(cols) >= arm.n:
            raise FtpinError(f"index {name!r} fails all {arm.n} joints; at least one must work")
        if base == "holding_torque" and len(cols) != 1:
            raise FtpinError(f"index {name!r} names one joint; got {len(cols)}")
        if base in _PHYSICS:
            label = f"{_PHYSICS[base]}, {'+'.join(names)}"
        else:
            label = index_words(f"{base}:{'+'.join(names)}")
        dynamic = "dynamic" in base or base in _PHYSICS
        return MapIndex(text, base, tuple(sorted(cols)), len(cols), dynamic, label)
    raise _unknown_index(name)


@dataclass(frozen=True)
class ConfigurationMap:
    """An index on a grid over two joints.

    Attributes:
        robot, task: The arm and task.
        index: The index name; ``label`` its words, ``unit`` the unit of its values
            (:mod:`ftpin.analysis.units`).
        joints: Names of the two grid joints (x, then y).
        columns: Their column indices.
        x, y: Grid values of the two joints [rad | m], shapes ``(gx,)`` and ``(gy,)``.
        values: The index, shape ``(gy, gx)``: ``values[i, j]`` is at ``(x[j], y[i])``;
            ``nan`` where undefined (e.g. relative indices at singular configurations).
        q_fixed: The configuration of the other joints (and the grid joints' reference).
        angular: Whether each grid joint is angular (plots use degrees then).
        q_units: The unit of each joint value, ``"rad"`` or ``"m"`` (of ``x``, ``y`` and
            ``q_fixed``).
    """

    robot: str
    task: str
    index: str
    label: str
    joints: tuple[str, str]
    columns: tuple[int, int]
    x: FloatArray
    y: FloatArray
    values: FloatArray
    q_fixed: FloatArray
    angular: tuple[bool, bool]
    unit: str
    q_units: tuple[str, ...]

    def value_at(self, x: float, y: float) -> float:
        """The value at the grid point nearest to ``(x, y)`` [rad | m]."""
        j = int(np.argmin(np.abs(self.x - x)))
        i = int(np.argmin(np.abs(self.y - y)))
        return float(self.values[i, j])

    def save_npz(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """Save the raw grid as ``.npz``, atomically.

        Keys: ``x``, ``y`` (the grid joints' values), ``values`` (``(gy, gx)``, unclipped),
        ``q_fixed``; ``x_unit``, ``y_unit``, ``values_unit``, ``q_fixed_unit`` (one per joint)
        their units (``"rad"``, ``"m"``, ``"1"``, ``"kg^-2 m^-2"``, ``"mixed"``); ``label``
        the index in words; ``index``, ``joints``, ``columns``, ``robot``, ``task``; ``note``
        (:attr:`degenerate` or ``""``).
        """
        if os.path.splitext(os.fspath(path))[1].lower() != ".npz":
            raise FtpinError(f"raw-grid file {os.fspath(path)!r} must end in .npz")
        check_writable(path, force=force)
        write_npz(
            path,
            dict(
                x=self.x,
                y=self.y,
                values=self.values,
                q_fixed=self.q_fixed,
                joints=np.array(self.joints),
                columns=np.array(self.columns),
                index=np.array(self.index),
                robot=np.array(self.robot),
                task=np.array(self.task),
                note=np.array(self.degenerate or ""),
                label=np.array(self.label),
                values_unit=np.array(self.unit),
                x_unit=np.array(self.q_units[self.columns[0]]),
                y_unit=np.array(self.q_units[self.columns[1]]),
                q_fixed_unit=np.array(self.q_units),
            ),
            force=force,
            compressed=False,
        )

    @property
    def degenerate(self) -> str | None:
        """Why the map shows no variation, or ``None``: a sentence saying that it is undefined
        at every grid point, identically 0, or constant on the grid.

        ``ftpin map`` prints it; :meth:`figure` writes it on the plot.
        """
        finite = self.values[np.isfinite(self.values)]
        if finite.size == 0:
            return (
                f"{self.label} is undefined at every grid point (J is singular, or the index "
                "infinite, everywhere on the grid)"
            )
        lo, hi = float(finite.min()), float(finite.max())
        if hi - lo > 1e-12 * max(abs(lo), abs(hi)):
            return None
        where = "" if finite.size == self.values.size else " where defined"
        if hi == 0.0:
            return f"{self.label} is identically 0 on this grid{where}"
        return f"{self.label} is constant ({hi:.6g}) on this grid{where}"

    @property
    def clip(self) -> float | None:
        """The top of the plots' colour scale when values above it are drawn at it, else
        ``None``: a condition-number map's :data:`CLIP_QUANTILE` quantile (cond -> inf near
        singularities), when its largest finite value is above it. The raw grid is unclipped."""
        finite = self.values[np.isfinite(self.values)]
        if not self.index.startswith("condition_number") or not finite.size:
            return None
        top = float(np.quantile(finite, CLIP_QUANTILE))
        return top if float(finite.max()) > top else None

    @property
    def clip_note(self) -> str | None:
        """What :attr:`clip` does, in words (on the plot and in ``ftpin map``'s text), or
        ``None``."""
        top = self.clip
        if top is None:
            return None
        high = float(np.max(self.values[np.isfinite(self.values)]))
        pct = f"{100 * CLIP_QUANTILE:g}th percentile"
        return f"colour scale clipped at {top:.4g}, the {pct}; max {high:.4g}"

    def figure(self, *, surface: bool = False) -> Any:
        """A matplotlib figure (contour plot, or a 3-D mesh with ``surface=True``), with a
        colorbar.

        Angular joints are shown in degrees; the colour bar names the index with its unit.
        Undefined values (nan) are left blank; a condition-number map is drawn with values
        above its 95th percentile at it (:attr:`clip`), since cond -> inf near singularities,
        and says so on its colour bar and title (the raw grid keeps them). A map without
        variation (:attr:`degenerate`) says so in a text on the figure.

        The figure is a plain :class:`matplotlib.figure.Figure`, not managed by pyplot: the
        caller's backend is left alone and nothing needs closing (a notebook shows it when it
        is a cell's value; ``fig.savefig`` writes it).
        """
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure

        xs = np.degrees(self.x) if self.angular[0] else self.x
        ys = np.degrees(self.y) if self.angular[1] else self.y
        X, Y = np.meshgrid(xs, ys)
        V = np.where(np.isfinite(self.values), self.values, np.nan)
        finite = V[np.isfinite(V)]
        top, clipped = self.clip, self.clip_note
        if top is not None:
            V = np.where(V > top, top, V)
        xl = f"{self.joints[0]} [{'deg' if self.angular[0] else 'm'}]"
        yl = f"{self.joints[1]} [{'deg' if self.angular[1] else 'm'}]"
        lo, hi = (float(np.nanmin(V)), float(np.nanmax(V))) if finite.size else (0.0, 1.0)
        flat = self.degenerate is not None
        if flat and finite.size:  # one value: 0 at the bottom of [0, 1], else centred
            lo, hi = (0.0, 1.0) if hi == 0.0 else (lo - 0.5 * abs(lo), hi + 0.5 * abs(hi))
        norm = Normalize(vmin=lo, vmax=hi)
        Vm = np.ma.masked_invalid(V)
        if surface:
            fig = Figure(figsize=(7.6, 5.6))
            ax = fig.add_subplot(projection="3d")
            ax.plot_surface(
                X,
                Y,
                Vm,
                cmap="viridis",
                norm=norm,
                linewidth=0,
                antialiased=True,
                rstride=max(1, len(ys) // 60),
                cstride=max(1, len(xs) // 60),
            )
            # the index is named on the colorbar: a z-label would crowd the z tick labels
            ax.set_box_aspect(None, zoom=0.9)
        else:
            fig = Figure(figsize=(6.4, 5.2))
            ax = fig.subplots()
            if hi > lo and not flat:
                pad = 1e-9 * (hi - lo)  # the extreme values belong to the outer levels
                levels = np.linspace(lo - pad, hi + pad, 21)
                ax.contourf(X, Y, Vm, levels=levels, cmap="viridis", norm=norm)
                ax.contour(X, Y, Vm, levels=levels[1:-1:2], colors="k", linewidths=0.3, alpha=0.6)
            else:
                ax.pcolormesh(X, Y, Vm, cmap="viridis", norm=norm, shading="auto")
            ax.set_aspect("auto")
        fig.colorbar(
            ScalarMappable(norm=norm, cmap="viridis"),
            ax=ax,
            label=labelled(self.label, self.unit) + (f"\n{clipped}" if clipped else ""),
            shrink=0.7 if surface else 1.0,
            pad=0.1 if surface else 0.05,
        )
        if flat:
            put = ax.text2D if surface else ax.text
            put(
                0.5,
                0.5,
                _wrap(str(self.degenerate), 36),
                transform=ax.transAxes,
                ha="center",
                va="center",
                fontsize=11,
                bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.9},
            )
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        how = f"task {self.task}" + (f"; {clipped}" if clipped else "")
        ax.set_title(f"{self.robot}: {self.label}\n({how})", fontsize=10)
        return fig

    def plot(
        self, path: str | os.PathLike[str], *, surface: bool = False, force: bool = False
    ) -> None:
        """Save the contour plot (or 3-D mesh) as PNG or SVG, by the file extension.

        Written atomically; never overwrites a file unless ``force``.
        """
        fmt = image_format(path)
        check_writable(path, force=force)
        write_figure(path, self.figure(surface=surface), dpi=120, fmt=fmt, force=force)


def _wrap(text: str, width: int) -> str:
    return "\n".join(textwrap.wrap(text, width))


def _grid_sizes(grid: int | Sequence[int]) -> tuple[int, int]:
    if isinstance(grid, (int, np.integer)) and not isinstance(grid, bool):
        g = (int(grid), int(grid))
    else:
        try:
            vals = [int(v) for v in grid]  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise FtpinError(f"grid must be an integer or two integers; got {grid!r}") from None
        if len(vals) not in (1, 2):
            raise FtpinError(f"grid must be one or two integers; got {grid!r}")
        g = (vals[0], vals[-1])
    if min(g) < 2:
        raise FtpinError(f"grid must have at least 2 points per joint; got {g[0]} x {g[1]}")
    pts = g[0] * g[1]
    if pts > MAX_GRID_POINTS:
        secs = pts * _US_PER_POINT * 1e-6
        mb = pts * 8 * 3 / 1e6
        raise limit_error(
            f"grid {g[0]} x {g[1]}",
            f"{pts:,}",
            "MAX_MAP_GRID_POINTS",
            unit="points",
            hint=f"it would take about {secs:,.0f} s of computation (dynamic indices more) "
            f"and {mb:,.0f} MB for the grid alone; use at most "
            f"{math.isqrt(MAX_GRID_POINTS)} x {math.isqrt(MAX_GRID_POINTS)} points",
        )
    return g


def configuration_map(
    arm: Arm,
    index: str,
    joints: Sequence[str | int],
    *,
    grid: int | Sequence[int] = 181,
    x_range: tuple[float, float] | None = None,
    y_range: tuple[float, float] | None = None,
    q: ArrayLike | None = None,
    request: AnalysisRequest | None = None,
    task: str | Sequence[str] | Task | None = None,
    rtol: float | None = None,
    tol: float | None = None,
    weighted: str | None = None,
    gravity: ArrayLike | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool | ProgressCallback | None = None,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> ConfigurationMap:
    """Evaluate ``index`` on a grid over two joints, the others fixed.

    Args:
        arm: The arm.
        index: Index name, see :data:`MAP_INDICES`.
        joints: The two grid joints (names or column indices), any of the arm's joints.
        grid: Points per joint (one number for both, or ``(gx, gy)``), at least 2.
        x_range, y_range: Ranges [rad | m] of the two joints; default their limits
            (``[-pi, pi]`` for unlimited joints). Both ends are grid points.
        q: Configuration of the other joints (n values); default ``arm.q_ref``.
        request: The task and tolerances as an :class:`~ftpin.analysis.AnalysisRequest`, or:
        task: Task rows; default ``arm.default_task``.
        rtol, tol: Tolerances (:data:`ftpin.indices.SINGULAR_RTOL`, ``INTOLERANT_TOL``).
            The index names the failures (and whether dynamics are needed).
        weighted: ``"effort"`` for a dynamic index of J H⁻¹ T, T = diag(τ_max), or
            ``"velocity"`` for a kinematic index of J diag(q̇_max) (docs/theory.md §3,
            *Limit-weighted indices*); ``None`` unweighted.
        gravity: Gravity [m/s²] in the URDF world frame of the physics indices
            (``holding_margin``, ``holding_torque``, ``arrest_margin``); ``None`` is
            (0, 0, −9.81).
        chunk: Configurations per chunk.
        progress: Progress bar (``None``: on a terminal, after 1 s).
        client, workers, scheduler: Where the chunks of grid points run: a Dask client, a
            local cluster of this many worker processes, or a scheduler address
            (``tcp://HOST:PORT``); default this process (see
            :func:`ftpin.execution.resolve_execution`). The values are the same, bit for bit.

    Raises:
        ExecutionError: Bad ``workers``/``scheduler``, an unreachable scheduler.
        FtpinError: Unknown index (lists the valid ones), grid below 2 or above
            :data:`MAX_GRID_POINTS` (says what it would cost), bad ranges.
        ConfigurationError: ``chunk`` is not a positive integer.
        UnknownJointError: A grid joint is not an arm joint (lists them).
        DynamicsUnavailableError: A dynamic index on an arm without physical inertia.
        ActuatorLimitError: ``weighted`` on an arm whose URDF lacks those limits (names the
            joints), or a physics index on one without effort limits.
        PhysicsError: ``gravity`` not 3 finite numbers.
    """
    check_arm(arm)
    spec = parse_map_index(index, arm)
    if isinstance(joints, (str, bytes)) or not isinstance(joints, (Sequence, np.ndarray)):
        raise FtpinError(f"a map needs a list of two joints (names or columns); got {joints!r}")
    js = list(joints)
    if len(js) != 2:
        raise FtpinError(f"a map needs exactly two joints; got {len(js)}: {js!r}")
    cx, cy = arm.joint_indices(js)  # UnknownJointError lists the arm's joints
    gx, gy = _grid_sizes(grid)
    step = check_chunk(chunk)
    req = AnalysisRequest.given(
        request, {"task": task, "rtol": rtol, "tol": tol, "weighted": weighted}
    )
    t = Task.parse(req.task if req.task is not None else arm.default_task)
    physics = spec.kind in _PHYSICS
    g = check_gravity(gravity)
    if physics:
        actuator_limits(arm, "effort")  # before the grid runs
    elif gravity is not None:
        raise FtpinError(
            f"gravity changes only the physics indices ({', '.join(_PHYSICS)}); "
            f"{spec.name!r} is not one"
        )
    if physics and req.weighted is not None:
        raise FtpinError(f"weighted applies to the indices of J and H, not to {spec.name!r}")
    if req.weighted is not None and (req.weighted == "effort") != spec.dynamic:
        kind, other = ("torques", "dynamic") if req.weighted == "effort" else ("rates", "kinematic")
        raise FtpinError(
            f"weighted={req.weighted!r} scales the joint {kind}: it changes only the {other} "
            f"indices, and {spec.name!r} is not one"
        )
    scales = limit_scales(req.weighted, actuator_limits(arm, req.weighted) if req.weighted else ())
    if spec.dynamic:
        arm.require_dynamics()
    q0 = np.array(
        arm.q_ref if q is None else arm.check_configuration(q, warn_limits=False), dtype=float
    )
    if q0.ndim != 1:
        raise ConfigurationError(
            f"the fixed configuration q is one configuration of shape ({arm.n},); "
            f"got shape {q0.shape}"
        )

    def rng_of(c: int, given: tuple[float, float] | None, which: str) -> tuple[float, float]:
        if given is None:
            lo, hi = arm.lower[c], arm.upper[c]
            lo = -np.pi if not np.isfinite(lo) else lo
            hi = np.pi if not np.isfinite(hi) else hi
        else:
            try:
                lo, hi = float(given[0]), float(given[1])
            except (TypeError, ValueError, IndexError):
                raise FtpinError(
                    f"{which} must be two numbers (low, high); got {given!r}"
                ) from None
        if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
            raise FtpinError(
                f"{which} of joint {arm.joint_names[c]!r} must be finite with "
                f"low < high; got ({lo}, {hi})"
            )
        return float(lo), float(hi)

    xr = rng_of(cx, x_range, "x_range")
    yr = rng_of(cy, y_range, "y_range")
    xs = np.linspace(xr[0], xr[1], gx)
    ys = np.linspace(yr[0], yr[1], gy)
    job = _MapJob(arm, spec, t, q0, cx, cy, xs, ys, req.rtol, req.tol, scales, g)
    spans = [(s, min(s + step, gx * gy)) for s in range(0, gx * gy, step)]
    with resolve_execution(client, workers, scheduler) as ex:
        with progress_meter(progress, f"map {spec.name}", unit="config") as meter:
            parts = ex.map(
                _map_chunk, spans, shared=job, weight=lambda sp: sp[1] - sp[0], progress=meter
            )
    out = np.concatenate(parts)
    angular = tuple(arm.joint_types[c] != "prismatic" for c in (cx, cy))
    units = IndexUnits.of(t.rows, arm.joint_types, req.weighted)
    return ConfigurationMap(
        robot=arm.name,
        task=t.name,
        index=spec.name,
        label=spec.label + (f" ({req.weighted}-weighted)" if req.weighted else ""),
        joints=(arm.joint_names[cx], arm.joint_names[cy]),
        columns=(cx, cy),
        x=xs,
        y=ys,
        values=out.reshape(gy, gx),
        q_fixed=q0,
        angular=(bool(angular[0]), bool(angular[1])),
        unit=spec.physics_unit(arm) if physics else units.of_index(spec.kind),
        q_units=units.q,
    )


@dataclass(frozen=True)
class _MapJob:
    """What every chunk of :func:`configuration_map` shares (shipped once per worker)."""

    arm: Arm
    spec: MapIndex
    task: Task
    q0: FloatArray
    cx: int
    cy: int
    xs: FloatArray
    ys: FloatArray
    rtol: float
    tol: float
    scales: Scales
    gravity: FloatArray


def _map_chunk(job: _MapJob, span: tuple[int, int]) -> FloatArray:
    """The index at grid points ``start .. stop`` in row-major order (point ``k`` is at
    ``(xs[k % gx], ys[k // gx])``, the others at ``q0``)."""
    start, stop = span
    k = np.arange(start, stop)
    Q = np.repeat(job.q0[None, :], k.size, axis=0)
    Q[:, job.cx] = job.xs[k % job.xs.size]
    Q[:, job.cy] = job.ys[k // job.xs.size]
    if job.spec.kind in _PHYSICS:
        return job.spec.physics(job.arm, Q, job.gravity)
    J, H = fill_matrices(job.arm, Q, job.task, dynamics=job.spec.dynamic)
    failures = job.spec.failures(job.arm.n)
    res = kernel.evaluate(J, H, failures, rtol=job.rtol, tol=job.tol, **job.scales)
    return job.spec.evaluate(res)
