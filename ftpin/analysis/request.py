"""What an analysis is asked to compute, as one frozen value: :class:`AnalysisRequest`.

``ftpin.analyze``, :func:`~ftpin.analysis.iter_analyze`, the sample statistics and the
configuration maps take ``request=AnalysisRequest(...)`` or the same settings as keywords
(not both). The request checks its own values when it is made; :meth:`AnalysisRequest.bind`
checks it once against the arm and gives the :class:`BoundRequest` that the inner code
receives and never checks again.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin import indices as ix
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError, FailureSetError, FtpinError
from ftpin.physics import actuator_limits
from ftpin.tasks import Task

__all__ = [
    "DEFAULT_CHUNK",
    "WEIGHTINGS",
    "AnalysisRequest",
    "BoundRequest",
    "Scales",
    "Settings",
    "check_arm",
    "check_chunk",
    "default_failures",
    "limit_scales",
]

FloatArray = NDArray[np.float64]

DEFAULT_CHUNK: int = 4096
"""Configurations per chunk (what a progress bar counts and a Dask task holds at least)."""


WEIGHTINGS: dict[str, str] = {
    "effort": "dynamic indices with the joint torques scaled by the effort limits, "
    "w(J H^-1 T), T = diag(tau_max)",
    "velocity": "kinematic indices with the joint rates scaled by the velocity limits, "
    "w(J V), V = diag(qdot_max)",
}
"""The limit weightings of the indices (docs/theory.md §3, *Limit-weighted indices*), with
what each scales."""


class Scales(TypedDict, total=False):
    """The keywords :func:`ftpin.kernel.evaluate` takes for a weighting."""

    rate_scale: FloatArray
    torque_scale: FloatArray


def limit_scales(weighted: str | None, limits: ArrayLike) -> Scales:
    """The kernel's joint scales of a weighting (:func:`ftpin.kernel.evaluate`'s
    ``torque_scale`` for ``"effort"``, ``rate_scale`` for ``"velocity"``), empty for none."""
    if weighted is None:
        return {}
    key = "torque_scale" if weighted == "effort" else "rate_scale"
    return {key: np.array(limits, dtype=float)}  # type: ignore[misc]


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


def _tolerance(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise FtpinError(f"{name} must be a real number in [0, 1); got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and 0.0 <= v < 1.0):
        raise FtpinError(f"{name} must be a real number in [0, 1); got {v!r}")
    return v


def _joints(value: object, what: str) -> tuple[str | int, ...]:
    if isinstance(value, (str, int, np.integer)):
        return (value.item() if isinstance(value, np.integer) else value,)
    try:
        return tuple(value)  # type: ignore[call-overload, arg-type]
    except TypeError:
        raise FailureSetError(
            f"{what} must be joint names or column indices; got {value!r}"
        ) from None


class Settings(TypedDict, total=False):
    """The settings of an analysis given as keywords: the attributes of
    :class:`AnalysisRequest` (``ftpin.analyze(arm, q, task="position", failures=2)``)."""

    task: str | Sequence[str] | Task | None
    failures: int | None
    locked: Sequence[str | int] | str | int
    free: Sequence[str | int] | str | int
    dynamics: bool | None
    rtol: float | None
    tol: float | None
    weighted: str | None


@dataclass(frozen=True)
class AnalysisRequest:
    """The settings of an analysis; each is checked when the request is made.

    Attributes:
        task: Task rows (``spatial``, ``position``, ``"vx,vy"``, ...); ``None``: the arm's
            default task.
        failures: Largest failure-set size f; ``None``: min(2, r), at least 1.
        locked: Joints (names or columns) of a named scenario that are locked.
        free: Joints of the named scenario that swing free.
        dynamics: Compute dynamic indices; ``None``: when the arm has physical inertia.
        rtol: Rank tolerance in [0, 1) (:data:`ftpin.indices.SINGULAR_RTOL`).
        tol: Fault-intolerance tolerance in [0, 1) (:data:`ftpin.indices.INTOLERANT_TOL`).
        weighted: ``"effort"``, ``"velocity"`` or ``None`` (``"none"``): the limit-weighted
            indices (:data:`WEIGHTINGS`; docs/theory.md §3, *Limit-weighted indices*) from the
            URDF's effort or velocity limits.

    Raises:
        TaskError: Unknown task row.
        FailureSetError: ``failures`` not a positive integer, or joints that are not names
            or columns.
        FtpinError: ``dynamics`` not a bool or ``None``, a tolerance outside [0, 1), an
            unknown weighting.
    """

    task: str | Sequence[str] | Task | None = None
    failures: int | None = None
    locked: Sequence[str | int] | str | int = ()
    free: Sequence[str | int] | str | int = ()
    dynamics: bool | None = None
    rtol: float = ix.SINGULAR_RTOL
    tol: float = ix.INTOLERANT_TOL
    weighted: str | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if self.task is not None and not isinstance(self.task, Task):
            set_(self, "task", Task.parse(self.task))
        f = self.failures
        if f is not None:
            if isinstance(f, bool) or not isinstance(f, (int, np.integer)):
                raise FailureSetError(f"failures must be an integer in 1..n (n joints); got {f!r}")
            set_(self, "failures", int(f))  # its range is the arm's: checked by bind
        set_(self, "locked", _joints(self.locked, "locked"))
        set_(self, "free", _joints(self.free, "free"))
        if self.dynamics is not None:
            if not isinstance(self.dynamics, (bool, np.bool_)):
                raise FtpinError(f"dynamics must be True, False or None; got {self.dynamics!r}")
            set_(self, "dynamics", bool(self.dynamics))
        set_(self, "rtol", _tolerance(self.rtol, "rtol"))
        set_(self, "tol", _tolerance(self.tol, "tol"))
        if self.weighted is not None and self.weighted not in WEIGHTINGS:
            if self.weighted != "none":
                raise FtpinError(
                    f"weighted must be {', '.join(map(repr, WEIGHTINGS))} or None; got "
                    f"{self.weighted!r:.80}"
                )
            set_(self, "weighted", None)

    @classmethod
    def given(cls, request: AnalysisRequest | None, settings: Settings) -> AnalysisRequest:
        """``request``, or the request of the keyword ``settings`` (not both).

        Raises:
            FtpinError: Both a request and settings, a request that is not one, or a keyword
                that is not a setting (names the valid ones).
        """
        unknown = sorted(set(settings) - set(Settings.__annotations__))
        if unknown:
            raise FtpinError(
                f"unknown setting(s) {', '.join(unknown)}; the settings of an analysis are "
                f"{', '.join(Settings.__annotations__)}"
            )
        named = {k: v for k, v in settings.items() if v is not None and v != ()}
        if request is None:
            return cls(**named)  # type: ignore[arg-type]
        if not isinstance(request, AnalysisRequest):
            raise FtpinError(f"request must be an AnalysisRequest; got {request!r:.80}")
        if named:
            raise FtpinError(
                f"give request= or the settings {', '.join(sorted(named))} as keywords, not both"
            )
        return request

    def bind(self, arm: Arm) -> BoundRequest:
        """The request checked against ``arm`` (once; the inner code receives the result).

        Raises:
            FtpinError: ``arm`` is not an :class:`~ftpin.arm.Arm`.
            FailureSetError: f out of range, a joint both locked and free or named twice,
                every joint failed, or free joints with ``dynamics=False``.
            UnknownJointError: ``locked``/``free`` name a joint that is not an arm joint.
            DynamicsUnavailableError: Dynamic indices asked for (``dynamics=True`` or free
                joints) on an arm without physical inertia.
            LimitError: More failure sets than :data:`ftpin.limits.MAX_FAILURE_SETS`.
            ActuatorLimitError: A weighting whose limits the URDF lacks or states as zero
                or negative (names the joints).
        """
        check_arm(arm)
        t = Task.parse(arm.default_task if self.task is None else self.task)
        n = arm.n
        f = default_failures(n, t.m) if self.failures is None else self.failures
        ix.count_failure_sets(n, f)
        L = tuple(arm.joint_indices(self.locked))
        F = tuple(arm.joint_indices(self.free))
        ix.check_disjoint(L, F, arm.joint_names)
        if len(L) + len(F) >= n and (L or F):
            raise FailureSetError(f"the scenario fails all {n} joints; at least one must work")
        dyn = arm.has_dynamics if self.dynamics is None else self.dynamics
        if dyn or F:
            arm.require_dynamics()
        if F and not dyn:
            raise FailureSetError(
                "free-swinging joints have only dynamic indices; do not switch "
                "dynamics off for a scenario with free joints"
            )
        if self.weighted == "effort" and self.dynamics is False:
            raise FtpinError(
                "the effort weighting scales the joint torques of the dynamic indices: it "
                "needs them (not dynamics=False or --no-dynamics)"
            )
        limits = () if self.weighted is None else tuple(actuator_limits(arm, self.weighted))
        return BoundRequest(
            t, f, L, F, bool(dyn), self.rtol, self.tol, arm.n, self.weighted, limits
        )


@dataclass(frozen=True)
class BoundRequest:
    """An :class:`AnalysisRequest` checked against an arm of ``n`` joints: every setting
    resolved (the task, f, the scenario's joints as columns in the order named, dynamics).

    Attributes:
        task, failures, locked, free, dynamics, rtol, tol, weighted: As
            :class:`AnalysisRequest`.
        n: The arm's number of joints.
        limits: The weighting's limits, one per joint (effort [N m | N] or velocity
            [rad/s | m/s]); empty without a weighting.
    """

    task: Task
    failures: int
    locked: tuple[int, ...]
    free: tuple[int, ...]
    dynamics: bool
    rtol: float
    tol: float
    n: int
    weighted: str | None = None
    limits: tuple[float, ...] = ()

    @property
    def has_scenario(self) -> bool:
        """Whether a named scenario (some locked or free joint) is asked for."""
        return bool(self.locked or self.free)

    @property
    def scales(self) -> Scales:
        """The kernel's joint scales of the weighting (:func:`limit_scales`)."""
        return limit_scales(self.weighted, self.limits)

    @property
    def tolerances(self) -> dict[str, float]:
        """The tolerances as reported: ``{"singular_rtol": rtol, "intolerant_tol": tol}``."""
        return {"singular_rtol": self.rtol, "intolerant_tol": self.tol}

    @cached_property
    def kernel_failures(self) -> tuple[tuple[tuple[int, ...], tuple[int, ...]], ...]:
        """(locked, free) columns of every failure the kernel computes, in report order: per
        size k = 1..f the locked sets, then (with dynamics) the free ones; the scenario last."""
        out: list[tuple[tuple[int, ...], tuple[int, ...]]] = []
        for k in range(1, self.failures + 1):
            sets = [tuple(int(j) for j in s) for s in ix.failure_sets(self.n, k)]
            out += [(s, ()) for s in sets]
            if self.dynamics:
                out += [((), s) for s in sets]
        if self.has_scenario:
            out.append((tuple(sorted(self.locked)), tuple(sorted(self.free))))
        return tuple(out)

    def bytes_per_configuration(self) -> int:
        """Estimated memory a batch report keeps per configuration [bytes]: q, J, H, the
        summary indices, and four numbers per failure (eight bytes each)."""
        m, n = self.task.m, self.n
        return 8 * (n + m * n + (n * n if self.dynamics else 0) + 6 + 4 * len(self.kernel_failures))
