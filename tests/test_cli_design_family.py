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


def test_family_of_the_10_joint_arm_is_sampled_reproducibly_and_bounded(tmp_path, capsys):
    """10! permutations: sampled with --seed, bounded by --limit; each group's link parameters
    are those ftpin.design.dh_from_jacobian gives for its representative permutation."""
    import numpy as np

    import ftpin

    urdf = tmp_path / "arm10.urdf"
    assert main(["design", "equal-ft", "--m", "5", "-o", str(urdf)]) == 0
    capsys.readouterr()
    argv = ["design", "family", str(urdf), "--limit", "3", "--samples", "2000", "--json"]
    a = run_json(capsys, [*argv, "--seed", "7"])
    b = run_json(capsys, [*argv, "--seed", "7"])
    c = run_json(capsys, [*argv, "--seed", "8"])
    assert a == b and a["groups"] != c["groups"]  # same seed, same sample
    assert a["method"] == "sampled" and a["examined"] == 2000 and a["seed"] == 7
    assert a["permutations"] == 3628800 and len(a["groups"]) == 3 and a["limit"] == 3
    arm = ftpin.Arm.from_urdf(urdf)
    J = arm.jacobian(arm.q_ref)
    for g in a["groups"]:
        table, _ = ftpin.design.dh_from_jacobian(J[:, g["representative"]])
        alpha = np.abs(np.degrees(table.alpha))[:-1]  # a sign flip turns alpha into 180 - alpha
        np.testing.assert_allclose(np.minimum(alpha, 180 - alpha), g["alpha_deg"][:-1], atol=2e-6)
        np.testing.assert_allclose(table.a, g["a"], atol=2e-6)
    for bad in ("-1", "0"):
        assert main(["design", "family", str(urdf), "--limit", bad]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--limit" in err and "Traceback" not in err
