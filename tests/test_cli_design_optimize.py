"""``ftpin design optimize`` (ftpin/cli/design.py): the value within its bound."""

from __future__ import annotations

from math import sqrt

import numpy as np
import pytest
from cli_helpers import DESIGN_KEYS, run_json

from ftpin.cli.main import main
from ftpin.design import measure_urdf


def test_optimize(tmp_path, capsys):
    out = tmp_path / "arm8.urdf"
    d = run_json(
        capsys,
        [
            "design",
            "optimize",
            "--m",
            "6",
            "--n",
            "8",
            "--failures",
            "2",
            "--restarts",
            "1",
            "-o",
            str(out),
            "--json",
        ],
    )
    assert DESIGN_KEYS <= d.keys()
    assert d["value"] <= d["bound"] == pytest.approx(sqrt(1 / 28))
    assert float(np.min(measure_urdf(out, "spatial", 2))) == pytest.approx(d["value"], abs=1e-6)
    assert main(["design", "optimize", "--m", "3", "--n", "5", "--failures", "3"]) == 2
    assert "fewer joints than task dimensions" in capsys.readouterr().err
