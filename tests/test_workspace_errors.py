"""Bad input to ftpin.workspace and ftpin workspace: clear errors, exit 2, nothing written."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import ftpin
from ftpin.cli.main import main
from ftpin.errors import FailureSetError, FtpinError, TaskError
from ftpin.limits import LimitError
from ftpin.workspace import (
    LimitsError,
    ResolutionError,
    artificial_limits,
    failure_tolerant_workspace,
    parse_limits,
)


@pytest.fixture(scope="module")
def arm() -> ftpin.Arm:
    return ftpin.Arm.from_example("planar3r")


@pytest.mark.parametrize(
    ("limits", "match"),
    [
        ({"joint1": (-4.0, 0.0)}, "outside its physical limits"),
        ({"joint2": (1.0, 0.5)}, "reversed"),
        ({"joint3": (0.2, 0.2)}, "empty"),
        ({"tool_joint": (0.0, 1.0)}, "not an actuated joint"),
        ({"nope": (0.0, 1.0)}, "the arm's joints are joint1, joint2, joint3"),
        ({"joint1": (0.0, math.inf)}, "finite"),
    ],
)
def test_bad_artificial_limits(arm: ftpin.Arm, limits: dict, match: str) -> None:
    with pytest.raises(LimitsError, match=match):
        artificial_limits(arm, limits)


def test_limits_text(arm: ftpin.Arm) -> None:
    got = parse_limits("joint1=-90:90, joint3=20:100", arm)
    assert got["joint1"] == pytest.approx((-math.pi / 2, math.pi / 2))
    assert got["joint3"] == pytest.approx((math.radians(20), math.radians(100)))
    for bad in ("joint1", "joint1=a:b", "joint1=1:2,joint1=3:4", ""):
        with pytest.raises(LimitsError):
            parse_limits(bad, arm)


def test_non_positional_task_names_the_allowed_rows(arm: ftpin.Arm) -> None:
    with pytest.raises(TaskError, match="vx, vy, vz"):
        failure_tolerant_workspace(arm, task="planar")
    with pytest.raises(TaskError, match="two"):
        failure_tolerant_workspace(arm, task="vx")


@pytest.mark.parametrize("h", [0.0, -0.1, math.nan])
def test_bad_resolution(arm: ftpin.Arm, h: float) -> None:
    with pytest.raises(ResolutionError, match="positive"):
        failure_tolerant_workspace(arm, resolution=h)


def test_resolution_over_the_memory_bound_says_what_it_costs() -> None:
    panda = ftpin.Arm.from_example("panda")
    with pytest.raises(LimitError, match="MAX_WORKSPACE_CELLS") as info:
        failure_tolerant_workspace(panda, resolution=0.005)
    assert "GiB" in str(info.value)


def test_bad_failures_and_method(arm: ftpin.Arm) -> None:
    with pytest.raises(FailureSetError):
        failure_tolerant_workspace(arm, failures=3)
    with pytest.raises(FtpinError, match="auto, exact, sampled"):
        failure_tolerant_workspace(arm, method="magic")


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--limits", "joint1=-200:0"], "outside its physical limits"),
        (["--limits", "joint2=50:10"], "reversed"),
        (["--limits", "elbow=0:10"], "the arm's joints"),
        (["--task", "planar"], "not positional"),
        (["--resolution", "0"], "positive"),
        (["--failure-probability", "1.5"], r"\[0, 1\]"),
    ],
)
def test_cli_bad_input_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], match: str
) -> None:
    png = tmp_path / "ftw.png"
    status = main(["workspace", "planar3r", "--png", str(png), "--no-progress", *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1 and err[0].startswith("ftpin: error:")
    assert __import__("re").search(match, err[0])
    assert not png.exists()


def test_cli_refuses_to_overwrite(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "ftw.npz"
    out.write_bytes(b"keep")
    status = main(["workspace", "planar3r", "--npz", str(out), "--resolution", "0.1"])
    assert status == 2 and "--force" in capsys.readouterr().err
    assert out.read_bytes() == b"keep"
