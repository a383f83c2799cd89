"""ftpin workspace on the command line: JSON in rad and m^2, PNG and NPZ outputs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from ftpin.cli.main import main


def test_workspace_json_png_npz(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png, npz = tmp_path / "ftw.png", tmp_path / "ftw.npz"
    status = main(
        [
            "workspace", "planar3r", "--task", "vx,vy",
            "--limits", "joint1=-22:22,joint2=-103:77,joint3=-105:-66",
            "--resolution", "0.05", "--png", str(png), "--npz", str(npz), "--json",
            "--no-progress",
        ]
    )  # fmt: skip
    assert status == 0
    data = json.loads(capsys.readouterr().out)
    assert data["method"] == "exact" and data["measure"] == "area" and data["unit"] == "m^2"
    assert data["artificial_limits"]["joint1"] == pytest.approx(
        [-math.radians(22), math.radians(22)]
    )
    assert 0 < data["ftw"] < data["w"] and data["share_of_w"] == pytest.approx(
        data["ftw"] / data["w"]
    )
    assert data["resolution"] == 0.05 and data["seconds"] > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    grids = np.load(npz)
    assert grids["ftw"].sum() * 0.05**2 == pytest.approx(data["ftw"])
    assert grids["w"].sum() * 0.05**2 == pytest.approx(data["w"])


def test_workspace_completion_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "completion.png"
    status = main(
        [
            "workspace", "planar3r", "--limits", "joint1=-22:22,joint2=-103:77,joint3=-105:-66",
            "--resolution", "0.08", "--failure-probability", "0.1", "--png", str(png), "--json",
        ]
    )  # fmt: skip
    assert status == 0
    c = json.loads(capsys.readouterr().out)["completion"]
    assert c["no_failure"] == pytest.approx(0.9**3)
    assert 0.9**3 <= c["min_over_w"] <= c["mean_over_w"] <= 0.9**3 + 3 * 0.1 * 0.9**2 + 1e-12
    assert png.exists()


def test_workspace_optimize_writes_limits(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "limits.json"
    status = main(
        [
            "workspace", "optimize", "planar3r", "--resolution", "0.1", "--starts", "6",
            "--polish", "1", "--json", "-o", str(out),
        ]
    )  # fmt: skip
    assert status == 0
    data = json.loads(out.read_text())
    assert data == json.loads(capsys.readouterr().out)
    assert data["ftw"] >= data["random_starts_best"] - 0.1**2 * 4  # polish at a finer grid
    assert data["full_circle_ftw"] == 0.0
    assert set(data["artificial_limits"]) == {"joint1", "joint2", "joint3"}


def test_workspace_on_two_local_workers_gives_the_same_json(tmp_path, capsys):
    """--workers 2 runs the sampled method's chunks on a local Dask cluster: the same numbers
    as in this process (only the timings differ); --workers 0 is refused before any work."""
    argv = [
        "workspace",
        "planar3r",
        "--task",
        "vx,vy",
        "--limits",
        "joint1=-90:90,joint2=20:100,joint3=20:100",
        "--method",
        "sampled",
        "--resolution",
        "0.2",
        "--json",
    ]
    assert main(argv) == 0
    here = json.loads(capsys.readouterr().out)
    assert main([*argv, "--workers", "2"]) == 0
    there = json.loads(capsys.readouterr().out)
    for d in (here, there):
        d.pop("seconds"), d.pop("fk_seconds", None)
    assert here == there and here["method"] == "sampled" and here["ftw"] > 0
    assert main([*argv[:2], "--workers", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "workers" in err and "Traceback" not in err
