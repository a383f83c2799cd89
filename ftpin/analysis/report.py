"""The result of an analysis: :class:`Report`, for one configuration or a batch of them.

A report has a batch shape: ``()`` for one configuration, ``(N,)`` for N. Every value field
is a float (shape ``()``) or an array of the batch shape, ``report[k]`` is the report of
configuration ``k`` (shape ``()``), and the same holds for its parts (:class:`FailureResult`,
:class:`WorstCaseResult`). ``str(report)`` is the readable text (the table of one
configuration, the sample statistics of a batch), :meth:`Report.summary` a short form, and
:meth:`Report.to_dict` the JSON.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any, Generic, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from ftpin.analysis.errors import NotAnalysedError, ScenarioNotAnalysedError
from ftpin.analysis.statistics import SampleStatistics, batch_statistics, jsonable
from ftpin.analysis.units import IndexUnits

__all__ = [
    "FailureResult",
    "Report",
    "WorstCaseMap",
    "WorstCaseResult",
    "find_failure",
]

V = TypeVar("V")
"""A value of a report: ``float`` for one configuration, an array of the batch shape for many."""
T = TypeVar("T")
FloatArray = NDArray[np.float64]
Flag = bool | NDArray[np.bool_]


def _at(v: Any, k: int) -> Any:
    """Entry k of a batch value as a Python scalar (``None`` stays ``None``)."""
    if v is None:
        return None
    x = v[k]
    return bool(x) if isinstance(x, np.bool_) else float(x)


class WorstCaseMap(Mapping[int, T]):
    """Read-only mapping f -> worst case whose missing keys raise :class:`NotAnalysedError`."""

    def __init__(self, items: Mapping[int, T]) -> None:
        self._items = dict(items)

    def __getitem__(self, f: int) -> T:
        try:
            return self._items[f]
        except (KeyError, TypeError):
            raise NotAnalysedError(
                f"no worst case for f = {f!r}: the analysis computed f in "
                f"{sorted(self._items) or '(none)'}; pass failures= to analyse larger sets"
            ) from None

    def __iter__(self) -> Iterator[int]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return repr(self._items)


@dataclass(frozen=True)
class FailureResult(Generic[V]):
    """Indices of one failure scenario: floats for one configuration, arrays for a batch.

    Fields that do not apply to the scenario are ``None`` (kinematic indices when some joint
    swings free, dynamic indices without inertia). A fault-intolerant failure has every index
    exactly 0 (docs/theory.md §3).

    Attributes:
        locked: Joints held at zero velocity (brake).
        free: Joints that swing free (zero torque).
        reduced_manipulability: w_S (4.3), units of J; locked-only scenarios.
        relative_manipulability: rho_S = w_S / w (4.4); locked-only scenarios.
        fault_intolerant: Whether :attr:`relative_index` is 0 (at most
            :data:`ftpin.indices.INTOLERANT_TOL`); ``None`` (False in a batch) where J is
            singular.
        dynamic_locked: w(J_A (H_AA)^-1), physical (docs/theory.md §3 and §8); locked-only.
        dynamic_locked_published: w(J_A (H^-1)_AA), the dissertation's (4.10); locked-only.
        dynamic_free: w((J H^-1)[:, A]) (4.19); free-only.
        dynamic_mixed: w(J_R (H_RR)^-1 [:, A]); locked and free.
        dynamic_mixed_published: w(J_R (H^-1)_{R,A}) (4.23); locked and free.
        relative_dynamic: The scenario's (physical) dynamic index over d = w(J H^-1).
        relative_index: The unit-free index that decides fault intolerance, in [0, 1]:
            rho_L locked, rho^u_F = d^u_F / d free-swinging, rho_L rho^u_F mixed
            (docs/theory.md §3); ``nan`` where J is singular.
    """

    locked: tuple[str, ...]
    free: tuple[str, ...] = ()
    reduced_manipulability: V | None = None
    relative_manipulability: V | None = None
    fault_intolerant: Flag | None = None
    dynamic_locked: V | None = None
    dynamic_locked_published: V | None = None
    dynamic_free: V | None = None
    dynamic_mixed: V | None = None
    dynamic_mixed_published: V | None = None
    relative_dynamic: V | None = None
    relative_index: V | None = None

    def __getitem__(self, k: int) -> FailureResult[float]:
        """The result at configuration ``k`` of a batch."""
        values = {f.name: _at(getattr(self, f.name), k) for f in fields(self)[2:]}
        if values["relative_index"] is not None and math.isnan(values["relative_index"]):
            values["fault_intolerant"] = None  # singular: neither tolerant nor intolerant
        return FailureResult(self.locked, self.free, **values)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict with only the fields that apply to the scenario."""
        out: dict[str, Any] = {"locked": list(self.locked), "free": list(self.free)}
        for f in fields(self)[2:]:
            v = getattr(self, f.name)
            if v is not None:
                out[f.name] = jsonable(v)
        return out


@dataclass(frozen=True)
class WorstCaseResult(Generic[V]):
    """The worst f-joint locked failure, at one configuration or at each of a batch.

    Attributes:
        f: Number of failed joints.
        relative_manipulability: min over all C(n, f) sets of rho_S (``nan`` where J is
            singular).
        joint_indices: Columns of the set attaining it, ``(*shape, f)`` (first in joint order
            on ties; ``-1`` where J is singular).
        bound: sqrt(C(r, f) / C(n, f)) (4.37).
        joint_names: The arm's joints (what :attr:`joint_indices` index).
        all_values: rho_S of every set, ``(*shape, C(n, f))``, ordered as :attr:`sets`.
        sets: The sets, ``(C(n, f), f)``.
    """

    f: int
    relative_manipulability: V
    joint_indices: NDArray[np.intp]
    bound: float
    joint_names: tuple[str, ...]
    all_values: FloatArray
    sets: NDArray[np.intp]

    def _names(self, idx: NDArray[np.intp]) -> tuple[str, ...]:
        return () if np.any(idx < 0) else tuple(self.joint_names[int(i)] for i in idx)

    @property
    def joints(self) -> Any:
        """The worst set's joint names: a tuple for one configuration, a tuple of them (one per
        configuration) for a batch; empty where J is singular."""
        idx = self.joint_indices
        if idx.ndim == 1:
            return self._names(idx)
        return tuple(self._names(row) for row in idx)

    @property
    def attaining(self) -> Any:
        """Every set within 1e-9 of the minimum (names), per configuration for a batch."""

        def one(v: float, values: FloatArray) -> tuple[tuple[str, ...], ...]:
            if math.isnan(v):
                return ()
            return tuple(self._names(self.sets[c]) for c in np.nonzero(values <= v + 1e-9)[0])

        if self.all_values.ndim == 1:
            return one(float(self.relative_manipulability), self.all_values)  # type: ignore[arg-type]
        rho = np.asarray(self.relative_manipulability)
        return tuple(one(float(v), a) for v, a in zip(rho, self.all_values, strict=True))

    def __getitem__(self, k: int) -> WorstCaseResult[float]:
        """The worst case at configuration ``k`` of a batch."""
        rho = float(np.asarray(self.relative_manipulability)[k])
        return replace(
            cast("WorstCaseResult[Any]", self),
            relative_manipulability=rho,
            joint_indices=self.joint_indices[k],
            all_values=self.all_values[k],
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: joints and the sets attaining the minimum for one configuration,
        the joint indices per configuration for a batch."""
        head: dict[str, Any]
        if self.joint_indices.ndim == 1:
            head = {"joints": list(self.joints)}
        else:
            head = {"joint_indices": jsonable(self.joint_indices)}
        out = {
            **head,
            "relative_manipulability": jsonable(self.relative_manipulability),
            "bound": jsonable(self.bound),
        }
        if self.joint_indices.ndim == 1:
            out["attaining"] = [list(s) for s in self.attaining]
        return out


def find_failure(
    failures: Iterable[FailureResult[Any]],
    scenario: FailureResult[Any] | None,
    locked: Iterable[str],
    free: Iterable[str],
) -> FailureResult[Any]:
    """The result among ``failures`` (then ``scenario``) whose joints are ``locked``/``free``,
    the order of the names aside.

    Raises:
        ScenarioNotAnalysedError: No result has these joints (a ``KeyError`` too).
    """
    failures = tuple(failures)
    locked, free = tuple(locked), tuple(free)
    key = (frozenset(locked), frozenset(free))
    for fr in (*failures, *(() if scenario is None else (scenario,))):
        if (frozenset(fr.locked), frozenset(fr.free)) == key:
            return fr
    raise ScenarioNotAnalysedError(locked, free, failures, scenario)


@dataclass(frozen=True)
class Report(Generic[V]):
    """Fault-tolerance indices of an arm at one configuration (shape ``()``) or a batch.

    Attributes:
        robot: Robot name.
        tip: Tool frame.
        task: Task name (e.g. ``"spatial"``, ``"vx,vy"``).
        task_rows: Row names of the task.
        joints: Arm joint names (columns of J).
        q: Configuration(s) ``(*shape, n)`` [rad | m].
        m, n: Task dimension and number of joints.
        jacobian: J, ``(*shape, m, n)``.
        inertia: H, ``(*shape, n, n)``, or ``None`` without dynamics.
        manipulability: w (4.1); 0 when singular.
        min_singular_value: sigma_min; 0 when singular.
        condition_number: sigma_max / sigma_min (6.7); ``inf`` when singular.
        dynamic_manipulability: d = w(J H^-1) (4.8), or ``None`` without dynamics.
        singular: Whether J has lost rank (sigma_min <= rtol sigma_max).
        failures: Every locked set of size 1..f, then every free-swinging one, size by size.
        worst_case: Keyed by f.
        scenario: The named ``locked``/``free`` scenario, if one was asked for.
        dynamics_unavailable: Why dynamic indices are missing, or ``None``.
        tolerances: The rank and fault-intolerance tolerances used.
        joint_types: Type of each joint (``revolute``, ``continuous``, ``prismatic``);
            empty means all revolute. Gives the units (:attr:`units`).
        weighted: ``"effort"`` (the dynamic indices are those of J H⁻¹ T, T = diag(τ_max)),
            ``"velocity"`` (the kinematic ones those of J diag(q̇_max)) or ``None``
            (docs/theory.md §3, *Limit-weighted indices*).
        limits: The weighting's limits, one per joint [N m | N] or [rad/s | m/s].
    """

    robot: str
    tip: str
    task: str
    task_rows: tuple[str, ...]
    joints: tuple[str, ...]
    q: FloatArray
    m: int
    n: int
    jacobian: FloatArray
    inertia: FloatArray | None
    manipulability: V
    min_singular_value: V
    condition_number: V
    dynamic_manipulability: V | None
    singular: Flag
    failures: tuple[FailureResult[V], ...]
    worst_case: Mapping[int, WorstCaseResult[V]]
    scenario: FailureResult[V] | None = None
    dynamics_unavailable: str | None = None
    tolerances: Mapping[str, float] = field(default_factory=dict)
    joint_types: tuple[str, ...] = ()
    weighted: str | None = None
    limits: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.worst_case, WorstCaseMap):
            object.__setattr__(self, "worst_case", WorstCaseMap(self.worst_case))

    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape: ``()`` for one configuration, ``(N,)`` for N."""
        return tuple(np.shape(self.q)[:-1])

    @property
    def redundancy(self) -> int:
        """r = n - m."""
        return self.n - self.m

    @property
    def units(self) -> IndexUnits:
        """The unit of every quantity (:mod:`ftpin.analysis.units`)."""
        types = self.joint_types or ("revolute",) * self.n
        return IndexUnits.of(self.task_rows, types, self.weighted)

    def __len__(self) -> int:
        if not self.shape:
            raise TypeError("a report of one configuration has no length (its shape is ())")
        return self.shape[0]

    def __getitem__(self, k: int) -> Report[float]:
        """The report of configuration ``k`` (shape ``()``)."""
        N = len(self)
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not -N <= k < N:
            raise IndexError(f"configuration index {k!r} out of range for a batch of {N}")
        k = int(k) % N
        return replace(
            cast("Report[Any]", self),
            q=self.q[k].copy(),
            jacobian=self.jacobian[k].copy(),
            inertia=None if self.inertia is None else self.inertia[k].copy(),
            manipulability=_at(self.manipulability, k),
            min_singular_value=_at(self.min_singular_value, k),
            condition_number=_at(self.condition_number, k),
            dynamic_manipulability=_at(self.dynamic_manipulability, k),
            singular=bool(np.asarray(self.singular)[k]),
            failures=tuple(fr[k] for fr in self.failures),
            worst_case={f: wc[k] for f, wc in self.worst_case.items()},
            scenario=None if self.scenario is None else self.scenario[k],
        )

    def failure(self, locked: Iterable[str] = (), free: Iterable[str] = ()) -> FailureResult[V]:
        """The result for a scenario among :attr:`failures` (order-insensitive).

        Raises:
            ScenarioNotAnalysedError: Scenario not analysed (a ``KeyError`` too).
        """
        return find_failure(self.failures, self.scenario, locked, free)

    def statistics(self) -> SampleStatistics:
        """Sample statistics of a batch (:func:`ftpin.analysis.statistics.batch_statistics`)."""
        return batch_statistics(self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict; the keys documented in the README (``nan``/``inf`` -> ``null``). A
        batch has ``count`` and no ``jacobian`` and ``inertia``; its values are lists."""
        one = not self.shape
        return {
            "robot": self.robot,
            "tip": self.tip,
            "task": self.task,
            "task_rows": list(self.task_rows),
            "joints": list(self.joints),
            **({} if one else {"count": len(self)}),
            "q": jsonable(self.q),
            "m": self.m,
            "n": self.n,
            **(
                {"jacobian": jsonable(self.jacobian), "inertia": jsonable(self.inertia)}
                if one
                else {}
            ),
            "manipulability": jsonable(self.manipulability),
            "min_singular_value": jsonable(self.min_singular_value),
            "condition_number": jsonable(self.condition_number),
            "dynamic_manipulability": jsonable(self.dynamic_manipulability),
            "singular": jsonable(self.singular),
            "failures": [fr.to_dict() for fr in self.failures],
            "worst_case": {str(f): wc.to_dict() for f, wc in self.worst_case.items()},
            "scenario": None if self.scenario is None else self.scenario.to_dict(),
            "dynamics_unavailable": self.dynamics_unavailable,
            "tolerances": dict(self.tolerances),
            "joint_types": list(self.joint_types or ("revolute",) * self.n),
            "units": self.units.to_dict(),
            "weighted": self.weighted,
            "limits": list(self.limits) if self.weighted else None,
        }

    def summary(self) -> str:
        """A short form: the intact arm's indices and the worst cases (one configuration), or
        the sample statistics table (a batch)."""
        if self.shape:
            return str(self.statistics())
        return "\n".join(_head(self) + _worst_lines(self))

    def __str__(self) -> str:
        """The readable table of one configuration (what ``ftpin analyze`` prints), or the
        sample statistics of a batch."""
        if self.shape:
            return self.summary()
        return "\n".join(_head(self) + _single_lines(self) + _worst_lines(self) + _scenario(self))


# --------------------------------------------------------------------------- text
def _num(x: float | None, digits: int = 6) -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and math.isnan(x):
        return "undefined"
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return f"{x:.{digits}g}"


def _q_line(r: Report[Any], units: IndexUnits) -> str:
    """The configuration: revolute joints in degrees, prismatic ones in metres."""
    linear = [u == "m" for u in units.q]
    values = [
        f"{j}={v:.4g} m" if lin else f"{j}={np.degrees(v):.4g}"
        for j, v, lin in zip(r.joints, r.q, linear, strict=True)
    ]
    label = "q [deg; m for prismatic]" if any(linear) else "q [deg]"
    return f"{label}: " + "  ".join(values)


def _head(r: Report[Any]) -> list[str]:
    u = r.units
    lines = [
        f"robot {r.robot}   tool frame {r.tip}   task {r.task} ({' '.join(r.task_rows)})",
        f"{r.n} joints, task dimension m = {r.m}, redundancy r = {r.redundancy}",
        _q_line(r, u),
        "",
    ]
    if r.singular:
        lines.append(
            "SINGULAR configuration: J has lost rank; relative manipulabilities are undefined."
        )
    d_unit = f"[{u.dynamic}]" if r.dynamic_manipulability is not None else ""
    lines += [
        f"manipulability w            {_num(r.manipulability)} [{u.manipulability}]",
        f"min singular value          {_num(r.min_singular_value)} [{u.min_singular_value}]",
        f"condition number            {_num(r.condition_number)} [{u.condition_number}]",
        f"dynamic manipulability d    {_num(r.dynamic_manipulability)} {d_unit}".rstrip(),
    ]
    if r.dynamics_unavailable:
        lines.append(f"(dynamic indices unavailable: {r.dynamics_unavailable})")
    if r.weighted:
        kind = "joint torques" if r.weighted == "effort" else "joint rates"
        lines.append(
            f"(limit-weighted: {kind} scaled by the URDF's {r.weighted} limits "
            f"{', '.join(f'{v:g}' for v in r.limits)}; docs/theory.md §3)"
        )
    return lines


def _single_lines(r: Report[Any]) -> list[str]:
    singles = [fr for fr in r.failures if len(fr.locked) == 1 and not fr.free]
    if not singles:
        return []
    u = r.units
    frees = {fr.free[0]: fr for fr in r.failures if len(fr.free) == 1 and not fr.locked}
    tol = r.tolerances.get("intolerant_tol")
    rule = f" <= {tol:g}" if tol is not None else " = 0"
    dyn = f"[{u.dynamic}]" if r.dynamic_manipulability is not None else ""
    lines = [
        "",
        f"single joint failures (! = fault-intolerant: relative index{rule}; all its indices 0)",
        f"  {'joint':<22} {'rho locked':>11} {'d locked':>11} {'d published':>11} {'d free':>11}",
        f"  {'':<22} {'[' + u.relative + ']':>11} " + " ".join(f"{dyn:>11}" for _ in range(3)),
    ]
    for fr in singles:
        j = fr.locked[0]
        fz = frees.get(j)
        mark = "!" if fr.fault_intolerant else " "
        free_mark = "!" if fz is not None and fz.fault_intolerant else " "
        lines.append(
            f"{mark} {j:<22} {_num(fr.relative_manipulability):>11} "
            f"{_num(fr.dynamic_locked):>11} {_num(fr.dynamic_locked_published):>11} "
            f"{_num(fz.dynamic_free if fz else None):>11}{free_mark}"
        )
    return lines


def _worst_lines(r: Report[Any]) -> list[str]:
    if not r.worst_case:
        return []
    lines = [
        "",
        "worst case over all locked sets of size f",
        f"  {'f':>2} {'rho min':>10} {'bound':>10}  joints   (rho, bound [{r.units.relative}])",
    ]
    for f, wc in r.worst_case.items():
        mark = "!" if wc.relative_manipulability == 0 else " "
        lines.append(
            f"{mark} {f:>2} {_num(wc.relative_manipulability):>10} "
            f"{_num(wc.bound):>10}  {', '.join(wc.joints)}"
        )
    return lines


_SCENARIO_UNITS = {
    "reduced_manipulability": "manipulability",
    "relative_manipulability": "relative",
    "relative_dynamic": "relative",
    "relative_index": "relative",
}


def _scenario(r: Report[Any]) -> list[str]:
    s = r.scenario
    if s is None:
        return []
    units = r.units
    lines = ["", f"scenario: locked [{', '.join(s.locked)}]  free [{', '.join(s.free)}]"]
    for k, v in s.to_dict().items():
        if k in ("locked", "free"):
            continue
        if isinstance(v, bool):
            lines.append(f"  {k:<26} {v}")
            continue
        u = getattr(units, _SCENARIO_UNITS.get(k, "dynamic"))
        lines.append(f"  {k:<26} {_num(v)} [{u}]")
    return lines
