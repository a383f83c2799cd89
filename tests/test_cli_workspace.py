"""ftpin workspace on the command line: JSON in rad and m^2, PNG and NPZ outputs."""

from __future__ import annotations

import contextlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from ftpin.cli.main import main
from ftpin.progress import Progress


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


class _Progress:
    """Stands in for the search's bar (``progress_meter`` of ftpin.workspace.optimum): records
    what the meter reports (and can raise Ctrl-C once some evaluations are done), and whether
    the block was left."""

    def __init__(self, interrupt_after: int | None = None) -> None:
        self.seen: list[Progress] = []
        self.labels: list[tuple[str, dict]] = []
        self.left = False
        self.interrupt_after = interrupt_after

    def __call__(self, p: Progress) -> None:
        self.seen.append(p)
        if self.interrupt_after is not None and p.done >= self.interrupt_after:
            raise KeyboardInterrupt

    def install(self, monkeypatch: pytest.MonkeyPatch) -> None:
        import ftpin.workspace.optimum as optimum

        real = optimum.progress_meter

        @contextlib.contextmanager
        def meter(show, label, **kw):  # type: ignore[no-untyped-def]
            self.labels.append((label, kw))
            try:
                with real(self, label, **kw) as m:
                    yield m
            finally:
                self.left = True

        monkeypatch.setattr(optimum, "progress_meter", meter)


def test_workspace_optimize_writes_limits(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Also: one progress over every evaluation of the search, never backwards, with the
    best FTW so far and the time left, at 100 % when it ends."""
    bar = _Progress()
    bar.install(monkeypatch)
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
    assert data["full_circle_ftw"] == 0.0 and 0 < data["ftw_error"] < 0.05 * data["ftw"]
    assert set(data["artificial_limits"]) == {"joint1", "joint2", "joint3"}
    assert bar.labels == [("workspace optimum", {"unit": "evaluation"})] and bar.left
    assert sorted({p.done for p in bar.seen if p.done > 0})[:6] == [1, 2, 3, 4, 5, 6]  # starts
    fractions = [p.fraction for p in bar.seen if p.fraction is not None]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert bar.seen[-1].done == bar.seen[-1].total >= data["evaluations"]
    assert any(p.eta is not None for p in bar.seen) and "best FTW" in bar.seen[-1].note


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


def test_optimize_ctrl_c_closes_the_bar_and_writes_nothing(tmp_path, capsys, monkeypatch):
    """Ctrl-C during the random starts closes the bar, exits 130 and writes nothing."""
    bar = _Progress(interrupt_after=3)
    bar.install(monkeypatch)
    out = tmp_path / "limits.json"
    argv = ["workspace", "optimize", "planar3r", "--resolution", "0.1", "--starts", "50"]
    assert main([*argv, "-o", str(out)]) == 130
    assert bar.labels == [("workspace optimum", {"unit": "evaluation"})]
    assert bar.seen[-1].done == 3 and bar.seen[-1].total > 50 and bar.left
    assert not out.exists()
    assert "interrupted" in capsys.readouterr().err


# bad input (moved from tests/test_workspace_errors.py)
@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--limits", "joint1=10:-10"], "reversed"),  # -200:0 is valid on a full circle
        (["--limits", "joint2=50:10"], "reversed"),
        (["--limits", "elbow=0:10"], "the arm's joints"),
        (["--task", "planar"], "not positional"),
        (["--resolution", "0"], "positive"),
        (["--failure-probability", "1.5"], r"\[0, 1\]"),
        # these escaped as tracebacks: numpy's SeedSequence refused -1, and a cell edge of
        # 1e308 m overflowed the cell count (1e9 m gave an area of 1e18 m^2 for a 3 m arm)
        (["--method", "sampled", "--seed", "-1"], r"--seed: must be an integer in 0\.\."),
        (["--seed", str(2**64)], "MAX_SEED"),
        (["--resolution", "1e308"], "coarser than the diameter of the arm's reach"),
        (["--resolution", "1e9"], "coarser than the diameter of the arm's reach"),
        # the second value silently replaced the first
        (["--failure-probability", "joint1=0.5,joint1=0.2"], "names joint 'joint1' twice"),
        # ignored without a word: the search options without 'optimize', an empty --limits
        (["--starts", "5"], "'ftpin workspace optimize ROBOT'"),
        (["--polish", "1"], "'ftpin workspace optimize ROBOT'"),
        (["--limits", ""], "--limits: empty"),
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


def test_optimize_on_two_local_workers_gives_the_same_json(tmp_path, capsys):
    """ftpin workspace optimize --workers 2: the starts and polishes run on a local Dask
    cluster (127.0.0.1) and give the JSON of the in-process search (only the time differs)."""
    pytest.importorskip("distributed")
    argv = [
        "workspace", "optimize", "planar3r", "--resolution", "0.15", "--starts", "4",
        "--polish", "1", "--seed", "0", "--json",
    ]  # fmt: skip
    assert main(argv) == 0
    here = json.loads(capsys.readouterr().out)
    assert main([*argv, "--workers", "2"]) == 0
    there = json.loads(capsys.readouterr().out)
    for d in (here, there):
        d.pop("seconds")
    assert there == here and here["ftw"] > 0


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--workers", "0"], "at least 1"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "not both"),
        (["--scheduler", "CLOSED"], "cannot reach the Dask scheduler"),
        (["--scheduler", "nowhere"], "tcp://HOST:PORT"),
    ],
)
def test_optimize_bad_execution_exits_2_before_any_work(tmp_path, capsys, extra, match):
    """Bad --workers/--scheduler: one line, exit 2, no output file, and a closed port on
    127.0.0.1 is reported within a few seconds."""
    import socket
    import time

    from ftpin.execution import CONNECT_TIMEOUT

    if "CLOSED" in extra:
        pytest.importorskip("distributed")
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.bind(("127.0.0.1", 0))
            extra = ["--scheduler", f"tcp://127.0.0.1:{s.getsockname()[1]}"]
    out = tmp_path / "limits.json"
    t0 = time.monotonic()
    argv = ["workspace", "optimize", "planar3r", "--starts", "500", "-o", str(out), *extra]
    assert main(argv) == 2
    assert time.monotonic() - t0 < CONNECT_TIMEOUT + 5  # 500 starts would take minutes
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err and "Traceback" not in err
    assert not out.exists()
