"""Tests of ftpin.viz.summary: the panel's lines (units of the configuration)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from viz_helpers import chain_urdf, generic_q

from ftpin.arm import Arm
from ftpin.viz import FailureScene


def test_prismatic_joint_is_shown_in_metres(tmp_path: Path) -> None:
    xml = chain_urdf(axes=("z", "y", "y", "z")).replace(
        '<joint name="joint3" type="revolute">', '<joint name="joint3" type="prismatic">'
    )
    arm = Arm.from_urdf(xml, tip="tool")
    q = np.array([0.5, -0.3, 0.2, 1.0])
    line = FailureScene(arm, q, animate=False).summary.lines()[2]
    assert line == "q [deg; prismatic joints in m] = 28.6, -17.2, 0.200 m, 57.3"
    plain = FailureScene(Arm.from_urdf(chain_urdf(), tip="tool"), generic_q(8), animate=False)
    assert plain.summary.lines()[2].startswith("q [deg] = ")
