"""``ftpin design wrist`` (ftpin/cli/design.py): the wrist (7.11) measured in Pinocchio."""

from __future__ import annotations

from math import sqrt

import numpy as np
import pytest
from cli_helpers import DESIGN_KEYS, run_json

from ftpin.cli.main import main
from ftpin.design import measure_urdf


def test_wrist(tmp_path, capsys):
    out = tmp_path / "wrist.urdf"
    d = run_json(
        capsys, ["design", "wrist", "--alpha", "120", "--beta", "120", "-o", str(out), "--json"]
    )
    assert DESIGN_KEYS <= d.keys()
    assert d["singular_values"] == pytest.approx([1.5, 1.0, sqrt(3) / 2])
    assert d["value"] == pytest.approx(0.5)
    assert np.allclose(measure_urdf(out, "orientation", 1), 0.5, atol=1e-9)
    assert main(["design", "wrist", "--alpha", "180"]) == 2
    assert "singular" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--isotropic", "--alpha", "30"], "--alpha cannot be combined with --isotropic"),
        (["--joints", "6", "--beta", "30"], "--beta cannot be combined with --joints 6"),
        (["--joints", "6", "--alpha", "1", "--beta", "2"], "--alpha and --beta cannot"),
        (["--joints", "6", "--isotropic"], "not with --joints 6"),
    ],
)
def test_angles_that_would_be_ignored_are_refused(capsys, argv, message) -> None:
    # the isotropic and the 6-joint wrists fix their angles: --alpha/--beta were ignored
    assert main(["design", "wrist", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def test_the_default_angles_are_still_120_deg(capsys) -> None:
    d = run_json(capsys, ["design", "wrist", "--json"])
    assert d["alpha_deg"] == pytest.approx(120) and d["beta_deg"] == pytest.approx(120)
