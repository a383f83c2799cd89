"""The result of an analysis: :class:`Report` and its parts, with JSON and text output."""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

from ftpin.analysis.units import IndexUnits
from ftpin.errors import FtpinKeyError

__all__ = [
    "FAILURE_FIELDS",
    "FailureResult",
    "NotAnalysedError",
    "Report",
    "ReportShape",
    "ScenarioNotAnalysedError",
    "WorstCaseMap",
    "WorstCaseResult",
    "failure_dict",
    "find_failure",
    "jsonable",
    "report_dict",
]


V = TypeVar("V")


class NotAnalysedError(FtpinKeyError):
    """A result was asked for that the analysis did not compute (e.g. ``worst_case[99]``).

    A ``KeyError`` too, so ``except KeyError`` keeps working.
    """


class ScenarioNotAnalysedError(NotAnalysedError):
    """:meth:`Report.failure` was asked for a scenario that is not among its results.

    Attributes:
        locked, free: The scenario asked for.
    """

    def __init__(
        self,
        locked: Iterable[str],
        free: Iterable[str],
        failures: Iterable[Any],
        scenario: Any | None,
    ) -> None:
        self.locked = tuple(locked)
        self.free = tuple(free)
        sizes = sorted({len(fr.locked) + len(fr.free) for fr in failures})
        known = f"failure sets of size {', '.join(map(str, sizes))}" if sizes else "no failures"
        if scenario is not None:
            known += f" and the scenario locked={list(scenario.locked)} free={list(scenario.free)}"
        super().__init__(
            f"scenario locked={list(self.locked)} free={list(self.free)} was not analysed; "
            f"the report holds {known} (joint names must be the arm's; raise failures= or "
            "name the scenario with locked=/free= in the analysis)"
        )


class _Scenario(Protocol):
    """A result that names its locked and free joints."""

    @property
    def locked(self) -> tuple[str, ...]: ...
    @property
    def free(self) -> tuple[str, ...]: ...


R = TypeVar("R", bound=_Scenario)


def find_failure(
    failures: Iterable[R], scenario: R | None, locked: Iterable[str], free: Iterable[str]
) -> R:
    """The result among ``failures`` (then ``scenario``) whose joints are ``locked``/``free``.

    The order of the names does not matter. What :meth:`Report.failure` and
    :meth:`~ftpin.analysis.batch_report.BatchReport.failure` look up.

    Args:
        failures: Results with ``locked`` and ``free`` joint names.
        scenario: The named scenario's result, or ``None``.
        locked, free: The scenario asked for (joint names).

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


class WorstCaseMap(Mapping[int, V]):
    """Read-only mapping f -> worst case whose missing keys raise :class:`NotAnalysedError`."""

    def __init__(self, items: Mapping[int, V]) -> None:
        self._items = dict(items)

    def __getitem__(self, f: int) -> V:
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


def jsonable(x: Any) -> Any:
    """Convert numpy values to JSON-ready Python; ``nan``/``inf`` become ``None``."""
    if isinstance(x, np.ndarray):
        return [jsonable(v) for v in x.tolist()] if x.ndim else jsonable(x.item())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, Mapping):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    return x


@dataclass(frozen=True)
class FailureResult:
    """Indices of one failure scenario.

    Fields that do not apply to the scenario are ``None`` (e.g. kinematic indices when some
    joint swings free, dynamic indices when the arm has no inertia).

    Attributes:
        locked: Joints held at zero velocity (brake).
        free: Joints that swing free (zero torque).
        reduced_manipulability: w_S (4.3), units of J; locked-only scenarios.
        relative_manipulability: rho_S = w_S / w (4.4); locked-only scenarios.
        fault_intolerant: rho_S == 0 (within :data:`ftpin.indices.INTOLERANT_TOL`), or the
            dynamic index is 0 for scenarios with free joints.
        dynamic_locked: w(J_A (H_AA)^-1), physical (docs/theory.md §3 and §8); locked-only.
        dynamic_locked_published: w(J_A (H^-1)_AA), the dissertation's (4.10); locked-only.
        dynamic_free: w((J H^-1)[:, A]) (4.19); free-only.
        dynamic_mixed: w(J_R (H_RR)^-1 [:, A]); locked and free.
        dynamic_mixed_published: w(J_R (H^-1)_{R,A}) (4.23); locked and free.
        relative_dynamic: The scenario's (physical) dynamic index over d = w(J H^-1).
    """

    locked: tuple[str, ...]
    free: tuple[str, ...] = ()
    reduced_manipulability: float | None = None
    relative_manipulability: float | None = None
    fault_intolerant: bool | None = None
    dynamic_locked: float | None = None
    dynamic_locked_published: float | None = None
    dynamic_free: float | None = None
    dynamic_mixed: float | None = None
    dynamic_mixed_published: float | None = None
    relative_dynamic: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict with only the fields that apply to the scenario."""
        return failure_dict(self)


FAILURE_FIELDS: tuple[str, ...] = (
    "reduced_manipulability",
    "relative_manipulability",
    "fault_intolerant",
    "dynamic_locked",
    "dynamic_locked_published",
    "dynamic_free",
    "dynamic_mixed",
    "dynamic_mixed_published",
    "relative_dynamic",
)
"""The index fields of a failure scenario, in report order (:class:`FailureResult`)."""


def failure_dict(result: Any) -> dict[str, Any]:
    """JSON-ready ``{locked, free, <fields that apply>}`` of a (batched) failure result."""
    out: dict[str, Any] = {"locked": list(result.locked), "free": list(result.free)}
    for name in FAILURE_FIELDS:
        v = getattr(result, name)
        if v is not None:
            out[name] = jsonable(v)
    return out


@dataclass(frozen=True)
class WorstCaseResult:
    """Worst f-joint locked failure.

    Attributes:
        f: Number of failed joints.
        joints: The set attaining the minimum (first in joint order on ties).
        relative_manipulability: min over all C(n, f) sets of rho_S.
        bound: sqrt(C(r, f) / C(n, f)) (4.37).
        attaining: Every set within 1e-9 of the minimum.
    """

    f: int
    joints: tuple[str, ...]
    relative_manipulability: float
    bound: float
    attaining: tuple[tuple[str, ...], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "joints": list(self.joints),
            "relative_manipulability": jsonable(self.relative_manipulability),
            "bound": jsonable(self.bound),
            "attaining": [list(s) for s in self.attaining],
        }


class ReportShape:
    """What :class:`Report` and :class:`~ftpin.analysis.batch_report.BatchReport` derive
    alike from their fields: the redundancy, the units, and the worst cases held as a
    :class:`WorstCaseMap` (a mixin of the two frozen dataclasses; it holds no fields).
    """

    m: int
    n: int
    task_rows: tuple[str, ...]
    joint_types: tuple[str, ...]
    worst_case: Mapping[int, Any]

    def __post_init__(self) -> None:
        if not isinstance(self.worst_case, WorstCaseMap):
            object.__setattr__(self, "worst_case", WorstCaseMap(self.worst_case))

    @property
    def redundancy(self) -> int:
        """r = n - m."""
        return self.n - self.m

    @property
    def units(self) -> IndexUnits:
        """The unit of every quantity, from the task rows and joint types (ftpin.analysis.units;
        no joint types means all revolute)."""
        return IndexUnits.of(self.task_rows, self.joint_types or ("revolute",) * self.n)


@dataclass(frozen=True)
class Report(ReportShape):
    """Fault-tolerance indices of an arm at one configuration.

    Attributes:
        robot: Robot name.
        tip: Tool frame.
        task: Task name (e.g. ``"spatial"``, ``"vx,vy"``).
        task_rows: Row names of the task.
        joints: Arm joint names (columns of J).
        q: Configuration [rad | m].
        m, n: Task dimension and number of joints.
        jacobian: J, ``(m, n)``.
        inertia: H, ``(n, n)``, or ``None`` without dynamics.
        manipulability: w (4.1); 0 when singular.
        min_singular_value: sigma_min; 0 when singular.
        condition_number: sigma_max / sigma_min (6.7); ``inf`` when singular.
        dynamic_manipulability: d = w(J H^-1) (4.8), or ``None`` without dynamics.
        singular: Whether J has lost rank (sigma_min <= rtol sigma_max).
        failures: Every locked set of size 1..f and every free-swinging set of size 1..f.
        worst_case: Keyed by f.
        scenario: The named ``locked``/``free`` scenario, if one was asked for.
        dynamics_unavailable: Why dynamic indices are missing, or ``None``.
        tolerances: The rank and fault-intolerance tolerances used.
        joint_types: Type of each joint (``revolute``, ``continuous``, ``prismatic``);
            empty means all revolute. Gives the units (:attr:`units`).
    """

    robot: str
    tip: str
    task: str
    task_rows: tuple[str, ...]
    joints: tuple[str, ...]
    q: NDArray[np.float64]
    m: int
    n: int
    jacobian: NDArray[np.float64]
    inertia: NDArray[np.float64] | None
    manipulability: float
    min_singular_value: float
    condition_number: float
    dynamic_manipulability: float | None
    singular: bool
    failures: tuple[FailureResult, ...]
    worst_case: Mapping[int, WorstCaseResult]
    scenario: FailureResult | None = None
    dynamics_unavailable: str | None = None
    tolerances: Mapping[str, float] = field(default_factory=dict)
    joint_types: tuple[str, ...] = ()

    def failure(
        self, locked: tuple[str, ...] | list[str] = (), free: tuple[str, ...] | list[str] = ()
    ) -> FailureResult:
        """The result for a given scenario among :attr:`failures` (order-insensitive).

        Raises:
            ScenarioNotAnalysedError: Scenario not analysed (a ``KeyError`` too).
        """
        return find_failure(self.failures, self.scenario, locked, free)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict; the keys documented in the README (``nan``/``inf`` -> ``null``)."""
        return report_dict(
            self,
            {
                "jacobian": jsonable(self.jacobian),
                "inertia": jsonable(self.inertia) if self.inertia is not None else None,
            },
        )

    def to_text(self) -> str:
        """A readable table (what ``ftpin analyze`` prints)."""
        return _format(self)

    def __str__(self) -> str:
        return self.to_text()


def _num(x: float | None, digits: int = 6) -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and math.isnan(x):
        return "undefined"
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return f"{x:.{digits}g}"


def report_dict(
    r: Any, extra: Mapping[str, Any], before: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The JSON dict of a :class:`Report` or :class:`~ftpin.analysis.BatchReport` (values per
    configuration for a batch): ``before`` goes after the joints, ``extra`` after ``n``."""
    return {
        "robot": r.robot,
        "tip": r.tip,
        "task": r.task,
        "task_rows": list(r.task_rows),
        "joints": list(r.joints),
        **(before or {}),
        "q": jsonable(r.q),
        "m": r.m,
        "n": r.n,
        **extra,
        "manipulability": jsonable(r.manipulability),
        "min_singular_value": jsonable(r.min_singular_value),
        "condition_number": jsonable(r.condition_number),
        "dynamic_manipulability": jsonable(r.dynamic_manipulability),
        "singular": jsonable(r.singular),
        "failures": [fr.to_dict() for fr in r.failures],
        "worst_case": {str(f): wc.to_dict() for f, wc in r.worst_case.items()},
        "scenario": r.scenario.to_dict() if r.scenario is not None else None,
        "dynamics_unavailable": r.dynamics_unavailable,
        "tolerances": dict(r.tolerances),
        "joint_types": list(r.joint_types or ("revolute",) * r.n),
        "units": r.units.to_dict(),
    }


def _unit(u: str) -> str:
    return f"[{u}]"


def _q_line(r: Report, units: IndexUnits) -> str:
    """The configuration: revolute joints in degrees, prismatic ones in metres."""
    linear = [u == "m" for u in units.q]
    values = [
        f"{j}={v:.4g} m" if lin else f"{j}={np.degrees(v):.4g}"
        for j, v, lin in zip(r.joints, r.q, linear, strict=True)
    ]
    label = "q [deg; m for prismatic]" if any(linear) else "q [deg]"
    return f"{label}: " + "  ".join(values)


_SCENARIO_UNITS = {
    "reduced_manipulability": "manipulability",
    "relative_manipulability": "relative",
    "relative_dynamic": "relative",
}


def _scenario_lines(r: Report, units: IndexUnits) -> list[str]:
    s = r.scenario
    if s is None:
        return []
    lines = ["", f"scenario: locked [{', '.join(s.locked)}]  free [{', '.join(s.free)}]"]
    for k, v in s.to_dict().items():
        if k in ("locked", "free"):
            continue
        if isinstance(v, bool):
            lines.append(f"  {k:<26} {v}")
            continue
        u = getattr(units, _SCENARIO_UNITS.get(k, "dynamic"))
        lines.append(f"  {k:<26} {_num(v)} {_unit(u)}")
    return lines


def _format(r: Report) -> str:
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
    d_unit = _unit(u.dynamic) if r.dynamic_manipulability is not None else ""
    lines += [
        f"manipulability w            {_num(r.manipulability)} {_unit(u.manipulability)}",
        f"min singular value          {_num(r.min_singular_value)} {_unit(u.min_singular_value)}",
        f"condition number            {_num(r.condition_number)} {_unit(u.condition_number)}",
        f"dynamic manipulability d    {_num(r.dynamic_manipulability)} {d_unit}".rstrip(),
    ]
    if r.dynamics_unavailable:
        lines.append(f"(dynamic indices unavailable: {r.dynamics_unavailable})")
    singles = [fr for fr in r.failures if len(fr.locked) == 1 and not fr.free]
    frees = {fr.free[0]: fr for fr in r.failures if len(fr.free) == 1 and not fr.locked}
    if singles:
        lines += [
            "",
            "single joint failures (! = fault-intolerant: rho = 0)",
            f"  {'joint':<22} {'rho locked':>11} {'d locked':>11} {'d published':>11} "
            f"{'d free':>11}",
            f"  {'':<22} {_unit(u.relative):>11} "
            + " ".join(
                f"{_unit(u.dynamic) if r.dynamic_manipulability is not None else '':>11}"
                for _ in range(3)
            ),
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
    if r.worst_case:
        lines += [
            "",
            "worst case over all locked sets of size f",
            f"  {'f':>2} {'rho min':>10} {'bound':>10}  joints   (rho, bound {_unit(u.relative)})",
        ]
        for f, wc in r.worst_case.items():
            mark = "!" if wc.relative_manipulability == 0 else " "
            lines.append(
                f"{mark} {f:>2} {_num(wc.relative_manipulability):>10} "
                f"{_num(wc.bound):>10}  {', '.join(wc.joints)}"
            )
    lines += _scenario_lines(r, u)
    return "\n".join(lines)
