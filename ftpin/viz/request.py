"""What a failure view is asked for: its drawing options, checked before any work, and the
one analysis of its scenario."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.analysis import Report, analyze
from ftpin.errors import ConfigurationError, DynamicsUnavailableError, FtpinError
from ftpin.physics import check_gravity
from ftpin.tasks import Task
from ftpin.viz.geometry import Palette
from ftpin.viz.motion import check_frames

if TYPE_CHECKING:  # pragma: no cover
    from ftpin.arm import Arm

__all__ = [
    "SCENE_OPTIONS",
    "SceneOptions",
    "analyse_scenario",
    "camera_direction_option",
    "check_scene_options",
    "joint_list",
    "one_analysis",
]

FloatArray = NDArray[np.float64]


def analyse_scenario(
    arm: Arm,
    q: ArrayLike | None,
    locked: Sequence[str | int],
    free: Sequence[str | int],
    task: str | Sequence[str] | Task | None,
    dynamic: bool,
) -> Report:
    """One :func:`ftpin.analyze` of the scenario (it checks joints, overlap and dynamics).

    Free-swinging joints have only dynamic indices; on an arm without physical inertia they
    are analysed as lost joints (locked), and the view draws them without the fall.
    """
    try:
        return one_analysis(
            arm, q, task=task, failures=1, locked=locked, free=free, dynamics=dynamic or None
        )
    except DynamicsUnavailableError:
        if not free or dynamic:
            raise
    # the analysis has checked the joints; without inertia a free joint is a lost column
    return analyze(arm, q, task=task, failures=1, locked=[*locked, *free], dynamics=False)


def one_analysis(arm: Arm, q: ArrayLike | None, **request: Any) -> Report:
    """:func:`ftpin.analyze` of one configuration ``q`` (``None``: the arm's reference)."""
    if q is not None and np.ndim(q) != 1:
        raise ConfigurationError("FailureScene takes one configuration of shape (n,)")
    return analyze(arm, q, **request)


def joint_list(joints: Iterable[str | int] | str | int) -> list[str | int]:
    """Joint names or indices as a list; one name or index counts as one joint."""
    if isinstance(joints, (str, int, np.integer)):
        return [joints]
    return list(joints)


def camera_direction_option(value: ArrayLike | None) -> FloatArray | None:
    """The ``camera_direction`` option as a unit 3-vector, or ``None``.

    Raises:
        FtpinError: Not a finite, non-zero 3-vector.
    """
    if value is None:
        return None
    cd = np.asarray(value, dtype=float)
    if cd.shape != (3,) or not np.all(np.isfinite(cd)) or np.linalg.norm(cd) < 1e-9:
        raise FtpinError(f"camera_direction must be a non-zero 3-vector; got {cd}")
    return np.asarray(cd / np.linalg.norm(cd), dtype=float)


@dataclass(frozen=True)
class SceneOptions:
    """The drawing options of a :class:`ftpin.viz.FailureScene`, checked once
    (:func:`check_scene_options`; :meth:`ftpin.viz.FailureScene.from_report` says what each
    does): ``camera_direction`` a unit vector, ``gravity`` the checked vector [m/s^2]."""

    rotational: bool = False
    dynamic: bool = False
    animate: bool = True
    self_motion_length: float = 0.8
    swing_duration: float = 2.0
    fps: float = 30.0
    palette: Palette | None = None
    title: str | None = None
    recolour: bool = True
    autoplay: bool = True
    arm_opacity: float = 1.0
    marker_scale: float = 1.0
    camera_direction: FloatArray | None = None
    gravity: FloatArray | None = None


SCENE_OPTIONS: tuple[str, ...] = tuple(f.name for f in fields(SceneOptions))
"""The drawing options of :meth:`ftpin.viz.FailureScene.from_report`."""


def check_scene_options(**options: Any) -> SceneOptions:
    """The drawing options, checked before any work (names, ranges, animation limits)."""
    unknown = sorted(set(options) - set(SCENE_OPTIONS))
    if unknown:
        raise FtpinError(
            f"unknown FailureScene option(s) {', '.join(unknown)}; valid: "
            + ", ".join(SCENE_OPTIONS)
        )
    o = SceneOptions(**options)
    if not (0.0 < float(o.arm_opacity) <= 1.0):
        raise FtpinError(f"arm_opacity must be in (0, 1]; got {o.arm_opacity!r}")
    if not (np.isfinite(o.marker_scale) and o.marker_scale > 0):
        raise FtpinError(f"marker_scale must be positive; got {o.marker_scale!r}")
    for name, val in (("fps", o.fps), ("swing_duration", o.swing_duration)):
        if not (np.isfinite(val) and val > 0):
            raise ConfigurationError(f"{name} must be positive; got {val}")
    check_frames(float(o.swing_duration), float(o.fps), what="swing time")
    direction = camera_direction_option(o.camera_direction)
    gravity = None if o.gravity is None else check_gravity(o.gravity)
    return replace(o, camera_direction=direction, gravity=gravity)
