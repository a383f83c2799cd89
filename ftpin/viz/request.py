"""What a failure view is asked for: its drawing options, checked before any work, and the
one analysis of its scenario."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.analysis import Report, analyze
from ftpin.errors import ConfigurationError, DynamicsUnavailableError, FtpinError
from ftpin.physics import check_gravity
from ftpin.tasks import Task
from ftpin.viz.motion import check_frames

if TYPE_CHECKING:  # pragma: no cover
    from ftpin.arm import Arm

__all__ = [
    "SCENE_OPTIONS",
    "analyse_scenario",
    "camera_direction_option",
    "check_scene_options",
    "joint_list",
]

FloatArray = NDArray[np.float64]


def analyse_scenario(
    arm: Arm,
    q: ArrayLike | None,
    locked: Iterable[str | int],
    free: Iterable[str | int],
    task: str | Sequence[str] | Task | None,
    dynamic: bool,
) -> Report:
    """One :func:`ftpin.analyze` of the scenario (it checks joints, overlap and dynamics).

    Free-swinging joints have only dynamic indices; on an arm without physical inertia they
    are analysed as lost joints (locked), and the view draws them without the fall.
    """
    if q is not None and np.ndim(q) != 1:
        raise ConfigurationError("FailureScene takes one configuration of shape (n,)")
    locked, free = joint_list(locked), joint_list(free)
    try:
        return analyze(
            arm, q, task=task, failures=1, locked=locked, free=free, dynamics=dynamic or None
        )
    except DynamicsUnavailableError:
        if not free or dynamic:
            raise
    # the analysis has checked the joints; without inertia a free joint is a lost column
    return analyze(arm, q, task=task, failures=1, locked=[*locked, *free], dynamics=False)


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


SCENE_OPTIONS: tuple[str, ...] = tuple(
    (
        "rotational dynamic animate self_motion_length swing_duration fps palette title "
        "recolour autoplay arm_opacity marker_scale camera_direction gravity"
    ).split()
)
"""The drawing options of :meth:`ftpin.viz.FailureScene.from_report`."""


def check_scene_options(**options: Any) -> None:
    """Check the drawing options before any work (names, ranges, animation limits)."""
    unknown = sorted(set(options) - set(SCENE_OPTIONS))
    if unknown:
        raise FtpinError(
            f"unknown FailureScene option(s) {', '.join(unknown)}; valid: "
            + ", ".join(SCENE_OPTIONS)
        )
    opacity = options.get("arm_opacity", 1.0)
    if not (0.0 < float(opacity) <= 1.0):
        raise FtpinError(f"arm_opacity must be in (0, 1]; got {opacity!r}")
    scale = options.get("marker_scale", 1.0)
    if not (np.isfinite(scale) and scale > 0):
        raise FtpinError(f"marker_scale must be positive; got {scale!r}")
    fps = options.get("fps", 30.0)
    duration = options.get("swing_duration", 2.0)
    for name, val in (("fps", fps), ("swing_duration", duration)):
        if not (np.isfinite(val) and val > 0):
            raise ConfigurationError(f"{name} must be positive; got {val}")
    check_frames(float(duration), float(fps), what="swing time")
    camera_direction_option(options.get("camera_direction"))
    if options.get("gravity") is not None:
        check_gravity(options["gravity"])
