"""Argument helpers shared by the ftpin subcommands."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

import numpy as np

from ftpin.arm import Arm
from ftpin.errors import ConfigurationError

__all__ = ["add_robot_args", "configuration_from_args", "load_arm", "print_json"]


def add_robot_args(p: argparse.ArgumentParser) -> None:
    """ROBOT positional plus --tip, --srdf, --reference, --q / --q-deg, --task."""
    p.add_argument(
        "robot",
        metavar="ROBOT",
        help="a URDF file, or an example-robot-data arm (see `ftpin robots`)",
    )
    p.add_argument(
        "--tip",
        help="tool frame (default: the SRDF end effector, else the last "
        "frame of the longest chain)",
    )
    p.add_argument("--srdf", help="SRDF with reference postures (default: next to the URDF)")
    p.add_argument(
        "--reference",
        metavar="STATE",
        help="SRDF group_state to use as the reference configuration",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--q",
        nargs="+",
        metavar="Q",
        help="configuration, one value per arm joint "
        "[rad | m] (default: the reference configuration)",
    )
    g.add_argument(
        "--q-deg",
        nargs="+",
        metavar="Q",
        help="configuration in degrees (prismatic joints in metres)",
    )
    p.add_argument(
        "--task",
        default=None,
        help="spatial, position, orientation, planar, or "
        "a comma list of vx,vy,vz,wx,wy,wz (default: the design's task, else spatial)",
    )


def load_arm(args: argparse.Namespace) -> Arm:
    """The arm named by ``args.robot`` with the --tip/--srdf/--reference options."""
    kwargs: dict[str, Any] = {}
    if getattr(args, "srdf", None):
        kwargs["srdf"] = args.srdf
    if getattr(args, "reference", None):
        kwargs["reference"] = args.reference
    return Arm.load(args.robot, args.tip, **kwargs)


def _floats(values: list[str], flag: str) -> np.ndarray:
    out = []
    for v in values:
        try:
            out.append(float(v))
        except ValueError:
            raise ConfigurationError(f"{flag}: {v!r} is not a number") from None
    return np.array(out)


def configuration_from_args(arm: Arm, args: argparse.Namespace) -> np.ndarray | None:
    """The configuration from --q or --q-deg (degrees apply to angular joints only)."""
    if getattr(args, "q", None):
        return _floats(args.q, "--q")
    if getattr(args, "q_deg", None):
        q = _floats(args.q_deg, "--q-deg")
        if q.shape[0] != arm.n:
            return q  # the arm reports the length mismatch with its joint names
        angular = np.array([t != "prismatic" for t in arm.joint_types])
        return np.where(angular, np.radians(q), q)
    return None


def print_json(obj: Any) -> None:
    """Print ``obj`` as indented JSON (strict: no NaN)."""
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
