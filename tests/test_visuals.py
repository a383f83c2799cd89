"""Tests of ftpin.viz.visuals: the URDF's link geometry as records and MeshCat objects.

The records are checked against the URDF text they come from (sizes, colours, joints), the
bounding boxes against the primitives' own dimensions.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from viz_helpers import chain_urdf

from ftpin.arm import Arm
from ftpin.viz.visuals import load_visuals, rgb_int, visual_object


def test_primitive_records_match_the_urdf() -> None:
    arm = Arm.from_urdf(chain_urdf(length=0.3), tip="tool")
    loaded = load_visuals(arm)
    assert loaded.problems == ()
    kinds = [v.kind for v in loaded.visuals]
    assert kinds == ["box"] + ["cylinder"] * 8
    box = loaded.visuals[0]
    assert box.params == pytest.approx((0.2, 0.2, 0.05))
    np.testing.assert_allclose(box.aabb, [(-0.1, -0.1, -0.025), (0.1, 0.1, 0.025)], atol=1e-9)
    for k, cyl in enumerate(loaded.visuals[1:], start=1):
        assert cyl.params == pytest.approx((0.04, 0.3))
        assert arm.model.names[cyl.joint] == f"joint{k}"
        np.testing.assert_allclose(cyl.placement[:3, 3], [0, 0, 0.15], atol=1e-12)
        lo, hi = np.array(cyl.aabb)
        np.testing.assert_allclose(hi - lo, [0.08, 0.08, 0.3], atol=1e-6)
        assert cyl.rgba == pytest.approx((0.9, 0.5, 0.1, 1.0))
        assert cyl.recolourable
    assert loaded.visuals[1].corners().shape == (8, 3)


def test_colour_and_objects() -> None:
    assert rgb_int((0.9, 0.5, 0.1, 1.0)) == (230 << 16) | (128 << 8) | 26
    assert rgb_int((2.0, -1.0, 0.0)) == 0xFF0000  # clipped to 0..1
    arm = Arm.from_urdf(chain_urdf(), tip="tool")
    box, cyl = load_visuals(arm).visuals[:2]
    lowered = visual_object(box).lower(None)
    assert lowered["type"] == "BoxGeometry" and lowered["width"] == pytest.approx(0.2)
    mesh = visual_object(cyl).lower(None)
    assert mesh["type"] == "BufferGeometry"
