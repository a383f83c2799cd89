"""Tests of ftpin.viz.framing: the camera distance, the floor height and grid, and MeshCat's
Y-up camera axes.

The distance is checked by projecting the box corners with an independent pinhole camera
(look-at matrix built from scratch), the camera axes by composing MeshCat's two node
rotations, the floor against the points' own lowest z.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ftpin.viz.framing import (
    FIELD_OF_VIEW,
    camera_commands,
    default_direction,
    floor_grid,
    frame_points,
)


def _project(points: np.ndarray, eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Normalised image coordinates (x / (z tan), y / (z tan)) of a look-at pinhole."""
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    rel = points - eye
    z = rel @ f
    t = math.tan(math.radians(FIELD_OF_VIEW) / 2)
    return np.stack([(rel @ r) / (z * t), (rel @ u) / (z * t)], axis=1)


def test_distance_is_the_smallest_that_fits_the_box() -> None:
    rng = np.random.default_rng(4)
    pts = rng.uniform([-0.3, -0.2, 0.0], [0.4, 0.3, 0.9], size=(200, 3))
    d = np.array([1.0, -0.8, 0.5])
    fr = frame_points(pts, d)
    np.testing.assert_allclose(fr.direction, d / np.linalg.norm(d), atol=1e-15)
    xy = _project(fr.corners(), fr.eye, fr.center)
    assert np.all(np.abs(xy[:, 0]) <= 1.5 * 0.84 + 1e-9)  # aspect 1.5, 84 % of the view
    assert np.all(np.abs(xy[:, 1]) <= 0.84 + 1e-9)
    # a little closer and some corner leaves the 84 % frame
    closer = fr.center + 0.98 * fr.distance * np.asarray(fr.direction)
    xy2 = _project(fr.corners(), closer, fr.center)
    assert np.any(np.abs(xy2[:, 1]) > 0.84) or np.any(np.abs(xy2[:, 0]) > 1.26)
    # the box is the points' own, down to the floor (z = 0: the lowest point is within 2 %)
    assert fr.floor == 0.0 and 0 < pts[:, 2].min() < 0.02 * 0.9
    np.testing.assert_allclose(fr.lo, [*pts.min(axis=0)[:2], 0.0])
    np.testing.assert_allclose(fr.hi, pts.max(axis=0))


def test_floor_at_zero_for_a_standing_arm_else_at_the_lowest_point() -> None:
    pts = np.array([[0.0, 0.0, -0.004], [0.5, 0.2, 0.8]])
    assert frame_points(pts, [1, 0, 0.3]).floor == 0.0  # within 2 % of the size
    low = np.array([[0.0, 0.0, -0.64], [0.5, 0.2, 0.43]])
    fr = frame_points(low, [1, 0, 0.3])
    assert fr.floor == -0.64
    high = np.array([[0.0, 0.0, 0.3], [0.5, 0.2, 1.0]])
    fr = frame_points(high, [1, 0, 0.3])
    assert fr.floor == 0.3 and fr.lo[2] == 0.3


def test_floor_grid_lies_flat_under_the_arm() -> None:
    pts = np.array([[-0.3, -0.1, -0.5], [0.5, 0.4, 0.6]])
    fr = frame_points(pts, [1, -1, 0.5])
    V, step = floor_grid(fr)
    assert V.shape[0] == 3 and V.shape[1] % 2 == 0
    np.testing.assert_allclose(V[2], fr.floor)  # horizontal, at the floor
    assert step in (0.1, 0.2, 0.5, 1.0, 2.0)
    lo, hi = V[:2].min(axis=1), V[:2].max(axis=1)
    centre = 0.5 * (np.asarray(fr.lo[:2]) + np.asarray(fr.hi[:2]))
    assert np.all(lo < centre) and np.all(hi > centre)  # under the arm
    assert np.all(hi - lo <= 2.0 * (np.max(np.asarray(fr.hi) - np.asarray(fr.lo)) + step))


def test_camera_position_in_meshcats_y_up_camera_node() -> None:
    fr = frame_points(np.array([[0.0, 0.0, 0.0], [0.3, 0.2, 0.7]]), [0.4, 0.3, 1.0])
    cmds = camera_commands(fr)
    pos = next(c["value"] for c in cmds if c["property"] == "position")

    # MeshCat: Scene turned -90 deg about x, Cameras/default/rotated +90 deg about x
    def rot_x(a: float) -> np.ndarray:
        c, s = math.cos(a), math.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    world_in_three = rot_x(-math.pi / 2)  # the Scene node: world -> three.js axes
    camera_parent = world_in_three @ rot_x(math.pi / 2)  # identity: three.js axes
    eye_three = camera_parent @ np.asarray(pos)
    np.testing.assert_allclose(eye_three, world_in_three @ fr.eye, atol=1e-12)
    hidden = {c["path"] for c in cmds if c["property"] == "visible" and c["value"] is False}
    assert hidden == {"/Axes", "/Grid"}  # MeshCat's own grid stands vertical: hidden


def test_default_direction_faces_the_plane_of_a_planar_arm() -> None:
    # joints in the x-z plane: the view looks along +-y, turned 30 deg and 25 deg down
    pts = np.array([[0, 0, 0], [0.3, 0, 0.4], [0.6, 0, 0.1], [0.9, 0, 0.5]], dtype=float)
    d = default_direction(pts)
    assert np.linalg.norm(d) == pytest.approx(1.0)
    assert math.degrees(math.asin(d[2])) == pytest.approx(25.0)
    horizontal = d[:2] / np.linalg.norm(d[:2])
    assert math.degrees(math.acos(abs(horizontal[1]))) == pytest.approx(30.0)
    line = np.array([[0, 0, 0], [0, 0, 1.0], [0, 0, 2.0]])
    np.testing.assert_allclose(
        default_direction(line),
        np.array([1, 0.75, 0.55]) / np.linalg.norm([1, 0.75, 0.55]),
        atol=1e-12,
    )
