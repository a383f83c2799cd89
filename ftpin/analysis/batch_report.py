"""Results of a batched analysis: :class:`BatchReport` and its parts, per configuration."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.analysis.report import (
    FAILURE_FIELDS,
    FailureResult,
    Report,
    ReportShape,
    WorstCaseResult,
    failure_dict,
    find_failure,
    jsonable,
    report_dict,
)
from ftpin.analysis.statistics import SampleStatistics, batch_statistics

__all__ = ["BatchFailureResult", "BatchReport", "BatchWorstCase"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BatchFailureResult:
    """Indices of one failure scenario at every configuration of a batch.

    The fields of :class:`ftpin.analysis.FailureResult` with a leading batch axis: each
    numeric field is an ``(N,)`` array, or ``None`` where it does not apply to the scenario.
    ``fault_intolerant`` is False on singular rows (see :attr:`BatchReport.singular`).
    """

    locked: tuple[str, ...]
    free: tuple[str, ...] = ()
    reduced_manipulability: FloatArray | None = None
    relative_manipulability: FloatArray | None = None
    fault_intolerant: NDArray[np.bool_] | None = None
    dynamic_locked: FloatArray | None = None
    dynamic_locked_published: FloatArray | None = None
    dynamic_free: FloatArray | None = None
    dynamic_mixed: FloatArray | None = None
    dynamic_mixed_published: FloatArray | None = None
    relative_dynamic: FloatArray | None = None

    _FIELDS = FAILURE_FIELDS

    def row(self, k: int, singular: bool = False) -> FailureResult:
        """The :class:`FailureResult` of configuration ``k``."""
        kw: dict[str, Any] = {}
        for name in self._FIELDS:
            v = getattr(self, name)
            if v is None:
                kw[name] = None
            elif name == "fault_intolerant":
                kw[name] = None if singular else bool(v[k])
            else:
                kw[name] = float(v[k])
        return FailureResult(locked=self.locked, free=self.free, **kw)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict of the fields that apply (arrays become lists)."""
        return failure_dict(self)


@dataclass(frozen=True)
class BatchWorstCase:
    """Worst f-joint locked failure at every configuration.

    Attributes:
        f: Number of failed joints.
        relative_manipulability: min over all C(n, f) sets of rho_S, ``(N,)`` (``nan`` where
            J is singular).
        joint_indices: Columns of the set attaining it, ``(N, f)`` (first in lexicographic
            order on ties; ``-1`` where J is singular).
        bound: sqrt(C(r, f) / C(n, f)) (4.37).
        joint_names: The arm's joints, to name :attr:`joint_indices`.
        all_values: rho_S for every set, ``(N, C(n, f))``, ordered as :attr:`sets`.
        sets: The sets, ``(C(n, f), f)``.
    """

    f: int
    relative_manipulability: FloatArray
    joint_indices: NDArray[np.intp]
    bound: float
    joint_names: tuple[str, ...]
    all_values: FloatArray
    sets: NDArray[np.intp]

    def joints(self, k: int) -> tuple[str, ...]:
        """Names of the worst set at configuration ``k`` (empty where J is singular)."""
        idx = self.joint_indices[k]
        return () if np.any(idx < 0) else tuple(self.joint_names[int(i)] for i in idx)

    def row(self, k: int) -> WorstCaseResult:
        """The :class:`WorstCaseResult` of configuration ``k``."""
        v = float(self.relative_manipulability[k])
        att: tuple[tuple[str, ...], ...] = ()
        if not np.isnan(v):
            hit = np.nonzero(self.all_values[k] <= v + 1e-9)[0]
            att = tuple(tuple(self.joint_names[int(j)] for j in self.sets[c]) for c in hit)
        return WorstCaseResult(
            f=self.f,
            joints=self.joints(k),
            relative_manipulability=v,
            bound=self.bound,
            attaining=att,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (per-configuration lists)."""
        return {
            "joint_indices": jsonable(self.joint_indices),
            "relative_manipulability": jsonable(self.relative_manipulability),
            "bound": jsonable(self.bound),
        }


@dataclass(frozen=True)
class BatchReport(ReportShape):
    """Fault-tolerance indices of an arm at N configurations (see :class:`Report`).

    Every per-configuration field of :class:`Report` is here with a leading axis of length N;
    ``batch[k]`` is the :class:`Report` of configuration ``k`` and :meth:`statistics` the
    sample statistics (:mod:`ftpin.analysis.stats`).

    Attributes:
        robot, tip, task, task_rows, joints, m, n: As in :class:`Report`.
        q: Configurations ``(N, n)`` [rad | m].
        jacobian: ``(N, m, n)``.
        inertia: ``(N, n, n)`` or ``None``.
        manipulability, min_singular_value, condition_number: ``(N,)``.
        dynamic_manipulability: ``(N,)`` or ``None``.
        singular: ``(N,)`` bool.
        failures: Every locked set of size 1..f, then every free set of size 1..f (with
            dynamics), as in :class:`Report`, each a :class:`BatchFailureResult`.
        worst_case: :class:`BatchWorstCase` keyed by f.
        scenario: The named scenario, if any.
        dynamics_unavailable: Why dynamic indices are missing, or ``None``.
        tolerances: The tolerances used.
        joint_types: As in :class:`Report` (the units, :attr:`units`).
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
    manipulability: FloatArray
    min_singular_value: FloatArray
    condition_number: FloatArray
    dynamic_manipulability: FloatArray | None
    singular: NDArray[np.bool_]
    failures: tuple[BatchFailureResult, ...]
    worst_case: Mapping[int, BatchWorstCase]
    scenario: BatchFailureResult | None = None
    dynamics_unavailable: str | None = None
    tolerances: Mapping[str, float] = field(default_factory=dict)
    joint_types: tuple[str, ...] = ()

    def __len__(self) -> int:
        return int(self.q.shape[0])

    def failure(self, locked: Sequence[str] = (), free: Sequence[str] = ()) -> BatchFailureResult:
        """The result for a scenario among :attr:`failures` (order-insensitive).

        Raises:
            ScenarioNotAnalysedError: Scenario not analysed (a ``KeyError`` too).
        """
        return find_failure(self.failures, self.scenario, locked, free)

    def __getitem__(self, k: int) -> Report:
        """The single-configuration :class:`Report` of row ``k``."""
        N = len(self)
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not -N <= k < N:
            raise IndexError(f"configuration index {k!r} out of range for a batch of {N}")
        k = int(k) % N
        sing = bool(self.singular[k])
        return Report(
            robot=self.robot,
            tip=self.tip,
            task=self.task,
            task_rows=self.task_rows,
            joints=self.joints,
            q=self.q[k].copy(),
            m=self.m,
            n=self.n,
            jacobian=self.jacobian[k].copy(),
            inertia=None if self.inertia is None else self.inertia[k].copy(),
            manipulability=float(self.manipulability[k]),
            min_singular_value=float(self.min_singular_value[k]),
            condition_number=float(self.condition_number[k]),
            dynamic_manipulability=None
            if self.dynamic_manipulability is None
            else float(self.dynamic_manipulability[k]),
            singular=sing,
            failures=tuple(fr.row(k, sing) for fr in self.failures),
            worst_case={f: wc.row(k) for f, wc in self.worst_case.items()},
            scenario=None if self.scenario is None else self.scenario.row(k, sing),
            dynamics_unavailable=self.dynamics_unavailable,
            tolerances=self.tolerances,
            joint_types=self.joint_types,
        )

    def statistics(self) -> SampleStatistics:
        """Sample statistics of this batch (:func:`ftpin.analysis.statistics.batch_statistics`)."""
        return batch_statistics(self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict with the keys of :meth:`Report.to_dict` (without ``jacobian`` and
        ``inertia``; with ``count``), values per configuration."""
        return report_dict(self, {}, {"count": len(self)})

    def summary(self) -> str:
        """A readable summary: the sample statistics table."""
        return str(self.statistics().to_text())

    def to_text(self) -> str:
        """Same as :meth:`summary`."""
        return self.summary()

    def __str__(self) -> str:
        return self.summary()
