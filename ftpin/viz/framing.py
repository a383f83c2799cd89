"""Where the camera and the floor go: the arm's bounding box over the whole animation.

MeshCat's scene is Z-up, its three.js world Y-up (the ``Scene`` node is turned -90 deg about
x); the default camera sits below ``/Cameras/default/rotated``, which turns back +90 deg, so a
camera position is written in three.js axes: world (x, y, z) -> (x, z, -y). MeshCat's own
``/Grid`` is built in the x-y plane by a rotation that its ``set_object`` overwrites: it ends
up in the *vertical* x-z plane through the origin, a thin band across the arm from the side
and invisible from above. ftpin therefore hides it and draws its own floor
(:func:`floor_grid`): a square grid in the horizontal plane at the arm's floor height,
centred under the arm.

The floor is at z = 0 for an arm that stands there (its lowest point within 2 % of its
size of z = 0), else at its lowest point over the animation: a designed arm, placed so that
its tool Jacobian is the design's, is shown standing on the floor without being moved.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.viz.geometry import box_corners

__all__ = [
    "FIELD_OF_VIEW",
    "FRAME_PROPERTY",
    "Framing",
    "camera_commands",
    "default_direction",
    "floor_grid",
    "frame_points",
]

FloatArray = NDArray[np.float64]

FIELD_OF_VIEW = 75.0
"""Vertical field of view of MeshCat's default camera [deg]."""

FRAME_PROPERTY = "ftpin_frame"
"""Camera property carrying the framing data (``{"box": corners, "dir": direction}``) to a page:
the live page frames the arm with it (:data:`ftpin.viz.html.LIVE_FRAMING_JS`)."""

_ASPECT = 1.5  # width / height assumed for the camera distance before the page measures itself


@dataclass(frozen=True)
class Framing:
    """The camera and floor of a view.

    Attributes:
        lo, hi: Corners of the arm's axis-aligned bounding box over the animation [m].
        direction: Unit vector from the box centre towards the camera (world axes).
        distance: Camera distance from the box centre [m], fitting the box in the view.
        floor: Height of the floor [m] (world z).
    """

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    direction: tuple[float, float, float]
    distance: float
    floor: float

    @property
    def center(self) -> FloatArray:
        """Centre of the bounding box [m]: the point the camera looks at and orbits."""
        return 0.5 * (np.asarray(self.lo) + np.asarray(self.hi))

    @property
    def eye(self) -> FloatArray:
        """Camera position [m] (world axes)."""
        return self.center + self.distance * np.asarray(self.direction)

    def corners(self) -> FloatArray:
        """The 8 corners of the bounding box, ``(8, 3)`` [m]."""
        return box_corners(self.lo, self.hi)


def default_direction(points: ArrayLike) -> FloatArray:
    """A camera direction normal to the plane the arm's joints lie in, turned for depth.

    The view faces the plane of the joint origins ``points`` ``(k, 3)`` from its side that
    looks towards +x, -y, turned 30 deg about z and looking down 25 deg; a straight or flat
    arm (no such plane, or one lying flat) is seen from the front-right, above.
    """
    default = np.array([1.0, 0.75, 0.55]) / np.linalg.norm([1.0, 0.75, 0.55])
    pts = np.asarray(points, dtype=float)
    centred = pts - pts.mean(axis=0)
    _, sv, Vt = np.linalg.svd(centred)
    if len(sv) < 2 or sv[0] < 1e-6 or sv[1] < 0.05 * sv[0]:
        return default  # joints (nearly) on a line or a point: no plane to face
    normal = Vt[-1]
    horizontal = normal - normal[2] * np.array([0.0, 0.0, 1.0])
    if np.linalg.norm(horizontal) < 0.3:
        return default  # the arm lies flat: look from the front-right, above
    horizontal /= np.linalg.norm(horizontal)
    if horizontal @ np.array([1.0, -0.5, 0.0]) < 0:
        horizontal = -horizontal
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    h = np.array([c * horizontal[0] - s * horizontal[1], s * horizontal[0] + c * horizontal[1], 0])
    d = math.cos(math.radians(25)) * h + np.array([0.0, 0.0, math.sin(math.radians(25))])
    return np.asarray(d / np.linalg.norm(d), dtype=float)


def _fit_distance(corners: FloatArray, center: FloatArray, direction: FloatArray) -> float:
    """Smallest camera distance at which every corner lies inside 84 % of the picture
    (pinhole of :data:`FIELD_OF_VIEW`, aspect 1.5), by bisection [m]."""
    forward = -direction
    right = np.cross(forward, [0.0, 0.0, 1.0])
    if np.linalg.norm(right) < 1e-9:  # looking straight down
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    t = math.tan(math.radians(FIELD_OF_VIEW) / 2) * 0.84
    radius = float(np.max(np.linalg.norm(corners - center, axis=1))) or 0.1

    def fits(dist: float) -> bool:
        rel = corners - (center + dist * direction)
        z = rel @ forward
        if np.any(z <= 0.05 * radius):
            return False
        return bool(
            np.all(np.abs(rel @ up) <= t * z) and np.all(np.abs(rel @ right) <= _ASPECT * t * z)
        )

    lo, hi = 0.0, 20.0 * radius
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    return hi


def frame_points(
    points: ArrayLike, direction: ArrayLike, *, floor_tolerance: float = 0.02
) -> Framing:
    """The framing of every point the arm reaches over its animation.

    Args:
        points: World points ``(k, 3)`` [m]: joint origins, tool and the corners of every
            link's bounding box, in every animation frame.
        direction: From the arm towards the camera (normalised here).
        floor_tolerance: The floor stays at z = 0 when the lowest point is within this
            fraction of the box's size of it.

    Returns:
        The :class:`Framing`.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    size = max(float(np.max(hi - lo)), 0.05)
    floor = 0.0 if abs(lo[2]) <= floor_tolerance * size else float(lo[2])
    lo = lo.copy()
    lo[2] = min(lo[2], floor)
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    box = Framing(tuple(lo), tuple(hi), tuple(d), 0.0, floor)  # type: ignore[arg-type]
    dist = _fit_distance(box.corners(), box.center, d)
    return Framing(box.lo, box.hi, box.direction, dist, floor)


def _nice_step(length: float) -> float:
    """1, 2 or 5 times a power of ten, about ``length`` / 6 [m]."""
    raw = max(length / 6.0, 1e-3)
    power = 10.0 ** math.floor(math.log10(raw))
    return float(min((1.0, 2.0, 5.0, 10.0), key=lambda m: abs(m * power - raw)) * power)


def floor_grid(framing: Framing) -> tuple[FloatArray, float]:
    """Line segments of the floor grid: ``(vertices (3, 2k), cell size [m])``.

    A square of about 1.2 times the arm's horizontal extent (at least its height),
    centred under the box, in the plane z = ``framing.floor``, with lines every 1, 2 or 5
    times a power of ten metres (about six cells across).
    """
    lo, hi = np.asarray(framing.lo), np.asarray(framing.hi)
    extent = max(float(np.max(hi[:2] - lo[:2])), float(hi[2] - lo[2]), 0.1)
    step = _nice_step(1.2 * extent)
    half = step * math.ceil(0.6 * extent / step)
    cx, cy = (round(float(v) / step) * step for v in 0.5 * (lo[:2] + hi[:2]))
    ticks = np.arange(-half, half + 0.5 * step, step)
    z = framing.floor
    segs: list[Sequence[float]] = []
    for t in ticks:
        segs += [(cx + t, cy - half, z), (cx + t, cy + half, z)]
        segs += [(cx - half, cy + t, z), (cx + half, cy + t, z)]
    return np.asarray(segs, dtype=float).T, step


def camera_commands(framing: Framing) -> list[dict[str, Any]]:
    """MeshCat commands: the camera at :attr:`Framing.eye`, MeshCat's own grid and axes off.

    The camera also gets the box corners and direction as property :data:`FRAME_PROPERTY`;
    the live page (which keeps no other copy of the framing) re-frames the arm in the part
    of the window its panel leaves free when that property arrives.
    """
    eye = framing.eye
    return [
        {
            "type": "set_property",
            "path": "/Cameras/default/rotated/<object>",
            "property": "position",
            "value": [float(eye[0]), float(eye[2]), float(-eye[1])],
        },
        {
            "type": "set_property",
            "path": "/Cameras/default/rotated/<object>",
            "property": FRAME_PROPERTY,
            "value": {
                "box": [[float(v) for v in c] for c in framing.corners()],
                "dir": [float(v) for v in framing.direction],
            },
        },
        {"type": "set_property", "path": "/Axes", "property": "visible", "value": False},
        {"type": "set_property", "path": "/Grid", "property": "visible", "value": False},
    ]
