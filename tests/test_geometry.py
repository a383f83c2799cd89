"""Tests of ftpin.viz.geometry: the overlay meshes and the ellipsoid axes (SVD identity)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from ftpin.errors import FtpinError
from ftpin.viz import geometry as geo


def test_geometry_helpers() -> None:
    rng = np.random.default_rng(7)
    M = rng.normal(size=(3, 5))
    radii, R = geo.ellipsoid_axes(M)
    np.testing.assert_allclose(R @ np.diag(radii**2) @ R.T, M @ M.T, atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    flat, _ = geo.ellipsoid_axes(M[:, :2], floor=0.01)  # rank 2: third axis raised to floor
    assert flat[2] == 0.01 and np.all(flat[:2] > 0.01)
    axis = np.array([0.3, -0.2, 0.9])
    T = geo.frame_from_z(axis, [1, 2, 3])
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], axis / np.linalg.norm(axis), atol=1e-12)
    with pytest.raises(FtpinError, match="direction"):
        geo.frame_from_z([0, 0, 0])
    with pytest.raises(FtpinError, match="3 x k"):
        geo.ellipsoid_axes(np.ones((2, 2)))
    ring = geo.torus(1.0, 0.1)
    dist = np.hypot(np.hypot(ring.vertices[:, 0], ring.vertices[:, 1]) - 1.0, ring.vertices[:, 2])
    np.testing.assert_allclose(dist, 0.1, atol=1e-12)  # every vertex on the tube surface
    assert ring.faces.max() < len(ring.vertices)
    a = geo.arrow(1.0, 0.02)
    assert a.vertices[:, 2].min() == pytest.approx(0.0) and a.vertices[:, 2].max() == 1.0
