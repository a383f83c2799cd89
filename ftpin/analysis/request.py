"""What an analysis is asked to compute: :class:`AnalysisRequest`, checked once.

``ftpin.analyze``, the batched analysis, the sample statistics and the viewer take the same
settings -- task rows, the largest failure-set size f, a named scenario of locked and
free-swinging joints, whether to compute dynamic indices, and the two tolerances. They are
checked here, once, against the arm, and travel as one frozen value.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ftpin import indices as ix
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError, FailureSetError, FtpinError
from ftpin.tasks import Task

__all__ = [
    "DEFAULT_CHUNK",
    "AnalysisRequest",
    "check_arm",
    "check_chunk",
    "check_tolerance",
    "default_failures",
]

DEFAULT_CHUNK: int = 4096
"""Configurations per chunk: the working memory of the batched math is O(chunk n^2)."""


def check_arm(arm: object) -> Arm:
    """The arm of an analysis, checked to be an :class:`~ftpin.arm.Arm`.

    Raises:
        FtpinError: Anything else (a robot name, a path, ``None``): says how to build one.
    """
    if not isinstance(arm, Arm):
        raise FtpinError(
            f"the arm must be an ftpin.Arm; got {arm!r} of type {type(arm).__name__} (build "
            "one with ftpin.Arm.load(name_or_urdf), Arm.from_example or Arm.from_urdf)"
        )
    return arm


def default_failures(n: int, m: int) -> int:
    """Default number of simultaneous failures analysed: min(2, r), at least 1."""
    return max(1, min(2, n - m))


def check_chunk(chunk: object) -> int:
    """Configurations per chunk, checked to be a positive integer.

    Raises:
        ConfigurationError: Not a positive integer.
    """
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ConfigurationError(f"chunk must be a positive integer; got {chunk!r}")
    return int(chunk)


def check_tolerance(value: object, name: str) -> float:
    """A relative tolerance, checked to be a real number in [0, 1).

    Raises:
        FtpinError: Not a finite real number in [0, 1) (names the tolerance).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise FtpinError(f"{name} must be a real number in [0, 1); got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and 0.0 <= v < 1.0):
        raise FtpinError(f"{name} must be a real number in [0, 1); got {v!r}")
    return v


@dataclass(frozen=True)
class AnalysisRequest:
    """The settings of one analysis, checked against its arm.

    Build it with :meth:`of`; every analysis entry point takes the loose keyword arguments
    and builds one.

    Attributes:
        task: Task rows.
        failures: Largest failure-set size f (1..n).
        locked: Column indices of the named scenario's locked joints, in the order named.
        free: Column indices of its free-swinging joints, in the order named.
        dynamics: Whether dynamic indices are computed.
        rtol: Rank tolerance (:data:`ftpin.indices.SINGULAR_RTOL`).
        tol: Fault-intolerance tolerance (:data:`ftpin.indices.INTOLERANT_TOL`).
    """

    task: Task
    failures: int
    locked: tuple[int, ...] = ()
    free: tuple[int, ...] = ()
    dynamics: bool = False
    rtol: float = ix.SINGULAR_RTOL
    tol: float = ix.INTOLERANT_TOL

    @classmethod
    def of(
        cls,
        arm: Arm,
        *,
        task: str | Sequence[str] | Task | None = None,
        failures: int | None = None,
        locked: Iterable[str | int] = (),
        free: Iterable[str | int] = (),
        dynamics: bool | None = None,
        rtol: float = ix.SINGULAR_RTOL,
        tol: float = ix.INTOLERANT_TOL,
    ) -> AnalysisRequest:
        """Check the settings of an analysis of ``arm``.

        Args:
            arm: The arm.
            task: Task rows; default ``arm.default_task``.
            failures: Largest failure-set size f; default min(2, r) (at least 1).
            locked: Joints of the named scenario that are locked (names or columns).
            free: Joints of the named scenario that swing free.
            dynamics: Compute dynamic indices; default: when the arm has physical inertia.
            rtol: Rank tolerance in [0, 1).
            tol: Fault-intolerance tolerance in [0, 1).

        Raises:
            TaskError: Unknown task row, or a task that is not a name or rows.
            FailureSetError: f out of range, a joint both locked and free or named twice,
                every joint failed, or free joints with ``dynamics=False``.
            UnknownJointError: ``locked``/``free`` name a joint that is not an arm joint.
            DynamicsUnavailableError: Dynamic indices asked for (``dynamics=True`` or free
                joints) on an arm without physical inertia.
            FtpinError: A tolerance that is not a real number in [0, 1).
            LimitError: More failure sets than :data:`ftpin.limits.MAX_FAILURE_SETS`.
            FtpinError: ``arm`` is not an :class:`~ftpin.arm.Arm`.
        """
        check_arm(arm)
        t = Task.parse(arm.default_task if task is None else task)
        n = arm.n
        f = default_failures(n, t.m) if failures is None else ix.check_failure_count(failures, n)
        ix.count_failure_sets(n, f)
        L = arm.joint_indices(locked)
        F = arm.joint_indices(free)
        ix.check_disjoint(L, F, arm.joint_names)
        if len(L) + len(F) >= n and (L or F):
            raise FailureSetError(f"the scenario fails all {n} joints; at least one must work")
        if dynamics is None:
            dyn = arm.has_dynamics
        elif not isinstance(dynamics, (bool, np.bool_)):
            raise FtpinError(f"dynamics must be True, False or None; got {dynamics!r}")
        else:
            dyn = bool(dynamics)
            if dyn:
                arm.require_dynamics()
        if F and not dyn:
            # a free-swinging failure only has dynamic indices: asking for one asks for dynamics
            arm.require_dynamics()
            raise FailureSetError(
                "free-swinging joints have only dynamic indices; do not switch "
                "dynamics off for a scenario with free joints"
            )
        return cls(
            task=t,
            failures=f,
            locked=tuple(L),
            free=tuple(F),
            dynamics=bool(dyn),
            rtol=check_tolerance(rtol, "rtol"),
            tol=check_tolerance(tol, "tol"),
        )

    def failure_sets(self, n: int) -> int:
        """Failure sets analysed per configuration of an n-joint arm: sum of C(n, k), k <= f."""
        return sum(math.comb(n, k) for k in range(1, self.failures + 1))

    def bytes_per_configuration(self, n: int) -> int:
        """Estimated memory a batch report keeps per configuration [bytes]: q, J, H, the
        summary indices, and about seven numbers per failure set (rho, w_S, three locked
        and two free-swinging dynamic values), eight bytes each."""
        per_set = 7 if self.dynamics else 2
        m = self.task.m
        return 8 * (
            n + m * n + (n * n if self.dynamics else 0) + 6 + per_set * self.failure_sets(n)
        )

    @property
    def has_scenario(self) -> bool:
        """Whether a named scenario (some locked or free joint) is asked for."""
        return bool(self.locked or self.free)

    @property
    def tolerances(self) -> dict[str, float]:
        """The tolerances as reported: ``{"singular_rtol": rtol, "intolerant_tol": tol}``."""
        return {"singular_rtol": self.rtol, "intolerant_tol": self.tol}
