"""Helpers for the CLI tests (``tests/test_cli_*.py``): run ``ftpin`` in-process, write an arm."""

from __future__ import annotations

from pathlib import Path

import pytest

from ftpin.cli.main import main
from ftpin.robots import planar_3r_urdf

__all__ = ["DESIGN_KEYS", "PLANAR_AT_TOOL", "run", "run_json", "write_planar_3r"]

DESIGN_KEYS = {
    "exists",
    "reason",
    "m",
    "n",
    "f",
    "task",
    "jacobian",
    "value",
    "bound",
    "q_nominal",
    "urdf",
    "srdf",
}
"""The ``--json`` keys every design command prints."""

PLANAR_AT_TOOL = ("--tip", "tool", "--task", "vx,vy")
"""``--tip tool --task vx,vy``: the test arms' tool frame and the planar position task."""


def run(capsys: pytest.CaptureFixture[str], *argv: object) -> tuple[int, str, str]:
    """Run ``ftpin *argv`` in this process; (exit status, stdout, stderr)."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict:  # type: ignore[type-arg]
    """Run ``ftpin *argv``, assert exit 0 and return its JSON output."""
    import json

    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)  # type: ignore[no-any-return]


def write_planar_3r(tmp_path: Path, *, with_inertia: bool = True) -> Path:
    """The planar 3R arm (tool frame ``tool``) as ``tmp_path/r3.urdf``."""
    p = tmp_path / "r3.urdf"
    p.write_text(planar_3r_urdf(with_inertia=with_inertia))
    return p
