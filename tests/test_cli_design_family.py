"""``ftpin design family`` (ftpin/cli/design.py): counts of permutations and flips."""

from __future__ import annotations

import json
import math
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


def _planar_design_file(tmp_path):
    """A planar 3R design (joint lines about z through three points, tool at the origin)."""
    import numpy as np

    feet = np.array([[-1.0, 0.15, 0.0], [-0.6, -0.2, 0.0], [-0.25, 0.1, 0.0]])
    J = np.zeros((6, 3))
    for i, p in enumerate(feet):
        J[:3, i] = np.cross(p, [0.0, 0.0, 1.0])
        J[3:, i] = [0.0, 0.0, 1.0]
    path = tmp_path / "planar.json"
    path.write_text(json.dumps(J.tolist()))
    return path, J


def test_family_rank_workspace_lists_structures_largest_ftw_first(tmp_path, capsys):
    """--rank workspace: one arm per structure (its representative's DH table), ranked by
    FTW; each entry's numbers are those of ftpin.workspace on that structure's own URDF."""
    import numpy as np

    import ftpin
    from ftpin.workspace import failure_tolerant_workspace

    path, J = _planar_design_file(tmp_path)
    argv = ["design", "family", str(path), "--rank", "workspace", "--task", "vx,vy"]
    argv += ["--resolution", "0.1", "--limits", "joint1=-60:60,joint2=-60:60,joint3=-60:60"]
    d = run_json(capsys, [*argv, "--json"])
    ranking = d["ranking"]
    assert [r["rank"] for r in ranking] == list(range(1, 7)) and d["structures"] == 6
    ftws = [r["ftw"] for r in ranking]
    assert ftws == sorted(ftws, reverse=True) and ftws[0] > 0
    lim = math.radians(60)
    for r in ranking[:2]:
        assert r["artificial_limits"]["joint2"] == pytest.approx([-lim, lim])
        rows = r["dh"]
        table = ftpin.DHTable.standard(
            a=[x["a"] for x in rows],
            alpha=[x["alpha"] for x in rows],
            d=[x["d"] for x in rows],
            theta=[x["theta"] for x in rows],
            offset=[x["offset"] for x in rows],
            base=r["base"],
            tool=r["tool"],
        )
        assert np.abs(table.a) == pytest.approx(r["a"], abs=1e-6)
        np.testing.assert_allclose(  # the table realises the representative permutation
            table.jacobian(table.theta), J[:, r["representative"]], atol=1e-6
        )
        arm = ftpin.Arm.from_urdf(ftpin.urdf.from_dh(table))
        limits = {f"joint{k}": (-lim, lim) for k in (1, 2, 3)}
        own = failure_tolerant_workspace(arm, limits, task="vx,vy", resolution=0.1)
        assert r["ftw"] == pytest.approx(own.ftw_measure, abs=1e-12)
        assert r["share_of_w"] == pytest.approx(own.share, abs=1e-12)
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "ranked 6 of the 6 structures" in out and "m^2" in out


def test_family_rank_bad_options_exit_2(tmp_path, capsys):
    path, _ = _planar_design_file(tmp_path)
    base = ["design", "family", str(path)]
    for argv, word in (
        ([*base, "--resolution", "0.1"], "--rank workspace"),
        ([*base, "--rank", "workspace", "--task", "vx,wz"], "not positional"),
        ([*base, "--rank", "workspace", "--limits", "joint9=0:1"], "joint9"),
        ([*base, "--rank", "workspace", "--workers", "0"], "workers"),
        ([*base, "--rank", "workspace", "--resolution", "0"], "--resolution"),
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and word in err and "Traceback" not in err, err


def test_family_rank_on_two_local_workers_gives_the_same_json(tmp_path, capsys):
    """--workers 2: the structures' FTWs run on a local Dask cluster, with the same ranking
    as in this process; a closed scheduler port is refused (exit 2) before any work."""
    import socket

    pytest.importorskip("distributed")
    path, _ = _planar_design_file(tmp_path)
    argv = ["design", "family", str(path), "--rank", "workspace", "--task", "vx,vy"]
    argv += ["--resolution", "0.1", "--limits", "joint1=-60:60,joint2=-60:60,joint3=-60:60"]
    argv += ["--limit", "3", "--json", "--no-progress"]
    here = run_json(capsys, argv)
    there = run_json(capsys, [*argv, "--workers", "2"])
    assert there == here and len(here["ranking"]) == 3
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    assert main([*argv, "--scheduler", f"tcp://127.0.0.1:{port}"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "127.0.0.1" in err and "Traceback" not in err
