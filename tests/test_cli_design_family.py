"""``ftpin design family`` (ftpin/cli/design/family.py): counts of permutations and flips."""

from __future__ import annotations

import json
from math import sqrt

import pytest
from cli_helpers import run_json

from ftpin.cli.main import main


def test_family_from_design_json(tmp_path, capsys):
    d = run_json(capsys, ["design", "equal-ft", "--m", "3", "--json"])
    path = tmp_path / "arm.json"
    path.write_text(json.dumps(d))
    fam = run_json(capsys, ["design", "family", str(path), "--json"])
    assert fam["variants"] == 46080 and fam["permutations"] == 720
    assert main(["design", "family", str(path)]) == 0
    assert "distinct structures" in capsys.readouterr().out


def test_family_from_urdf_and_isotropic_wrist(tmp_path, capsys):
    out = tmp_path / "w.urdf"
    d = run_json(capsys, ["design", "wrist", "--isotropic", "-o", str(out), "--json"])
    assert d["manipulability"] == pytest.approx(8 * sqrt(3) / 9, abs=1e-12)
    assert d["singular_values"] == pytest.approx([2 / sqrt(3)] * 3)
    fam = run_json(capsys, ["design", "family", str(out), "--json"])
    assert fam["n"] == 4 and fam["variants"] == 24 * 16
