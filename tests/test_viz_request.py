"""Tests of ftpin.viz.request: drawing options refused before any work, one analysis."""

from __future__ import annotations

import numpy as np
import pytest

from ftpin.errors import ConfigurationError, FtpinError
from ftpin.limits import LimitError
from ftpin.viz.request import (
    SCENE_OPTIONS,
    camera_direction_option,
    check_scene_options,
    joint_list,
)


def test_options_are_checked_by_name_and_range() -> None:
    check_scene_options(**{"fps": 24.0, "swing_duration": 1.5, "arm_opacity": 0.5})
    with pytest.raises(FtpinError, match=r"unknown FailureScene option\(s\) spin"):
        check_scene_options(spin=True)
    with pytest.raises(FtpinError, match=r"arm_opacity must be in \(0, 1\]"):
        check_scene_options(arm_opacity=0.0)
    with pytest.raises(FtpinError, match="marker_scale must be positive"):
        check_scene_options(marker_scale=float("nan"))
    with pytest.raises(ConfigurationError, match="fps must be positive"):
        check_scene_options(fps=-1.0)
    with pytest.raises(LimitError, match="MAX_SWING_TIME"):
        check_scene_options(swing_duration=1e308)
    assert "camera_direction" in SCENE_OPTIONS and len(set(SCENE_OPTIONS)) == len(SCENE_OPTIONS)


def test_camera_direction_is_normalised_or_refused() -> None:
    assert camera_direction_option(None) is None
    d = camera_direction_option([3.0, 0.0, 4.0])
    assert d is not None
    np.testing.assert_allclose(d, [0.6, 0.0, 0.8], atol=1e-15)
    for bad in ([0, 0, 0], [1, 2], [np.inf, 0, 1]):
        with pytest.raises(FtpinError, match="non-zero 3-vector"):
            camera_direction_option(bad)


def test_one_name_is_one_joint() -> None:
    assert joint_list("joint2") == ["joint2"]
    assert joint_list(3) == [3]
    assert joint_list(("a", 1)) == ["a", 1]
    assert joint_list(x for x in ["a"]) == ["a"]
