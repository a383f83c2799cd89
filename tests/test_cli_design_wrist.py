"""``ftpin design wrist`` (ftpin/cli/design/wrist.py): the wrist (7.11) measured in Pinocchio."""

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
