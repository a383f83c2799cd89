"""Every arm example-robot-data ships loads with sensible defaults, and `analyze`, `map`,
`workspace` (coarse) and `view --html` run on it.

The walk covers every URDF of the installed example-robot-data. A file is skipped only when
it cannot be a manipulator (legged robots, multirotors, hands, a human body model), with the
reason; the two files that are malformed are checked to be refused in one line. "Sensible"
is checked on the robot's own structure: no arm joint is a finger or gripper joint, the tool
frame rides rigidly on the last arm joint, and no moving joint of the chain to it is left out.
The views are drawn without meshes (an empty package dir): embedding hundreds of MB of
meshes is the viewer's own concern and would make this walk take minutes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ftpin
from ftpin.robots import example_robots_dir
from ftpin.serial_chain import is_gripper_joint
from tests.cli_helpers import run

NOT_MANIPULATORS = {
    "a legged robot: its chains are legs": (
        "a1",
        "anymal.urdf",
        "b1.urdf",
        "bolt",
        "go1",
        "go2",
        "hyq",
        "laikago",
        "quadruped",
        "solo",
        "alexander_v1.lowerBodyOnly",
    ),
    "a multirotor without an arm": ("quadrotor_base", "iris"),
    "a hand: its chains are fingers": ("allegro",),
    "a model of the human body": ("human.urdf",),
    "a pendulum whose URDF limits hold both joints at 0 (lower == upper)": (
        "double_pendulum.urdf",
        "double_pendulum_simple.urdf",
    ),
}
REFUSED = {
    "ur3.urdf": "<robot> has no name",  # an empty document (a xacro run gone wrong)
    "alex_psyonic_hands.urdf": "<mimic> names joint",  # a mimic of a joint that is not there
}
FINGER_ROBOTS = ("finger_edu",)  # a robot that is one finger: its finger joints are the arm


def _files() -> list[Path]:
    return sorted(example_robots_dir().rglob("*.urdf"))


def _reason(path: Path) -> str | None:
    for reason, names in NOT_MANIPULATORS.items():
        if any(n in path.name for n in names):
            return reason
    return None


def test_every_file_is_walked_or_skipped_with_a_reason() -> None:
    files = _files()
    assert len(files) >= 60  # example-robot-data 6 ships 69
    arms = [f for f in files if _reason(f) is None and f.name not in REFUSED]
    assert len(arms) >= 35


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_malformed_files_are_refused_in_one_line(capsys, name: str) -> None:
    (path,) = [f for f in _files() if f.name == name]
    code, _, err = run(capsys, "analyze", path)
    assert code == 2 and err.count("\n") == 1 and REFUSED[name] in err


@pytest.mark.parametrize(
    "path", [f for f in _files() if f.name not in REFUSED], ids=lambda p: p.name
)
def test_arm_loads_and_every_command_runs(capsys, tmp_path: Path, path: Path) -> None:
    reason = _reason(path)
    if reason is not None:
        pytest.skip(f"{path.name}: {reason}")
    arm = ftpin.Arm.from_urdf(path)
    assert arm.n >= 2
    if not any(f in path.name for f in FINGER_ROBOTS):
        assert not any(is_gripper_joint(j) for j in arm.joint_names), arm.joint_names
    last = arm.model.getJointId(arm.joint_names[-1])
    assert arm.model.frames[arm.tip_id].parentJoint == last  # rigid on the last arm joint
    chain = [j for j in arm.info.chain(arm.tip) if arm.info.joints[j].is_actuated]
    assert list(arm.joint_names) == chain  # nothing on its chain left out (no held joint)

    code, _, err = run(capsys, "analyze", path, "--failures", "1")
    assert code == 0, err
    assert f"tool frame {arm.tip}" in err  # the note says what ftpin chose
    j1, j2 = arm.joint_names[:2]
    npz = tmp_path / "map.npz"
    code, _, err = run(
        capsys, "map", path, "--joints", j1, j2, "--index", "manipulability", "--grid", "3",
        "--npz", npz, "--no-progress",
    )  # fmt: skip
    assert code == 0 and npz.is_file(), err
    model = arm.model  # a bound of the reach: joint offsets and the tool's, added up
    reach = sum(
        np.linalg.norm(model.jointPlacements[j].translation) for j in range(2, model.njoints)
    )
    reach += np.linalg.norm(model.frames[arm.tip_id].placement.translation)
    cell = f"{max(reach / 3, 0.01):.3f}"  # about 6 x 6 x 6 cells over the reach
    code, _, err = run(capsys, "workspace", path, "--resolution", cell, "--no-progress")
    assert code == 0, err
    # without meshes (an empty package dir): embedding them takes seconds and is the
    # viewer's to test; the scene of the arm and its failure is built all the same
    html = tmp_path / "arm.html"
    empty = tmp_path / "no_packages"
    empty.mkdir()
    code, _, err = run(
        capsys, "view", path, "--html", html, "--no-animation", "--package-dir", empty
    )
    assert code == 0 and html.stat().st_size > 10_000, err
