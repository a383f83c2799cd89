"""Helpers shared by the subcommands (ftpin/cli/common.py): configurations, named arms, outputs.

The degree conversion is checked against radians typed by hand and the arm's own joint types;
the output shapes against the files actually written.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from _robots import random_arm_urdf
from cli_helpers import PLANAR_AT_TOOL, run

from ftpin import Arm
from ftpin.cli.common import add_design_args, add_restarts_arg, add_seed_arg
from ftpin.cli.options import CommandLineError, Parser
from ftpin.io import configuration_from_degrees
from ftpin.limits import MAX_DESIGN_JOINTS, MAX_RESTARTS


@pytest.fixture()
def rpr(tmp_path: Path) -> Path:
    p = tmp_path / "rpr.urdf"
    p.write_text(random_arm_urdf(3, seed=5, prismatic=(1,)))
    return p


def test_q_deg_converts_revolute_joints_only(capsys, rpr):
    arm = Arm.from_urdf(rpr, tip="tool")
    assert tuple(arm.joint_types) == ("revolute", "prismatic", "revolute")
    code, out, err = run(
        capsys,
        "analyze",
        rpr,
        *PLANAR_AT_TOOL,
        "--q-deg",
        "30",
        "0.2",
        "-45",
        "--json",
    )
    assert code == 0, err
    q = json.loads(out)["q"]
    np.testing.assert_allclose(q, [math.pi / 6, 0.2, -math.pi / 4], rtol=0, atol=1e-15)
    # the same configuration typed in radians and metres gives the same Jacobian
    code, out2, _ = run(
        capsys,
        "analyze",
        rpr,
        *PLANAR_AT_TOOL,
        "--q",
        str(math.pi / 6),
        "0.2",
        str(-math.pi / 4),
        "--json",
    )
    np.testing.assert_allclose(json.loads(out2)["jacobian"], json.loads(out)["jacobian"])
    np.testing.assert_allclose(
        configuration_from_degrees([180, 0.5, 90], arm.joint_types), [math.pi, 0.5, math.pi / 2]
    )


def test_q_deg_length_mismatch_names_the_joints(capsys, rpr):
    code, _, err = run(capsys, "analyze", rpr, "--tip", "tool", "--q-deg", "1", "2")
    assert code == 2 and "3 joints" in err
    with pytest.raises(ValueError, match="3 joints"):
        configuration_from_degrees([1.0, 2.0], ["revolute"] * 3)


def test_every_arm_writer_reports_its_paths_the_same_way(capsys, tmp_path):
    csv = tmp_path / "t.csv"
    csv.write_text("alpha,a,theta,d\n90,0,0,0\n0,1,30,0\n")
    written = {}
    for name, argv in {
        "dh": ["dh", csv],
        "wrist": ["design", "wrist"],
    }.items():
        out = tmp_path / f"{name}.urdf"
        code, text, err = run(capsys, *argv, "-o", out, "--json")
        assert code == 0, err
        d = json.loads(text)
        assert d["urdf_path"] == str(out) and d["srdf_path"] == str(out.with_suffix(".srdf"))
        assert out.is_file() and out.with_suffix(".srdf").is_file()
        written[name] = d
    # the design commands' urdf/srdf are the paths; dh's are the documents' text
    assert written["wrist"]["urdf"] == written["wrist"]["urdf_path"]
    assert written["dh"]["urdf"] == (tmp_path / "dh.urdf").read_text()
    code, text, _ = run(capsys, "design", "wrist", "--json")
    assert code == 0 and json.loads(text)["urdf_path"] is None


def test_existing_output_is_refused_before_any_work(capsys, tmp_path):
    csv = tmp_path / "t.csv"
    csv.write_text("alpha,a,theta,d\n90,0,0,0\n0,1,30,0\n")
    out = tmp_path / "a.urdf"
    (tmp_path / "a.srdf").write_text("keep")
    for argv in (["dh", csv], ["design", "wrist"], ["dh", tmp_path / "missing.csv"]):
        code, stdout, err = run(capsys, *argv, "-o", out)
        assert code == 2 and "a.srdf exists" in err and stdout == "", argv
        assert not out.exists() and (tmp_path / "a.srdf").read_text() == "keep"


@pytest.mark.parametrize("n_required", [True, False])
def test_design_args_are_one_set_of_options(n_required):
    p = Parser(prog="ftpin design x")
    add_design_args(p, n_required=n_required, n_help="N", kind_help="K", task_help="T")
    a = p.parse_args(["--m", "3", "--n", "6", "--task", "vx,vy,vz"])
    assert (a.m, a.n, a.failures, a.kind, a.task) == (3, 6, 2, None, "vx,vy,vz")
    assert p.parse_args(["--m", "2", "--n", "4", "-f", "1"]).failures == 1
    if n_required:
        with pytest.raises(CommandLineError, match="required: --n"):
            p.parse_args(["--m", "3"])
    else:
        assert p.parse_args(["--m", "3"]).n is None
    with pytest.raises(CommandLineError, match="MAX_DESIGN_JOINTS"):
        p.parse_args(["--m", "3", "--n", str(MAX_DESIGN_JOINTS + 1)])
    with pytest.raises(CommandLineError, match="--kind"):
        p.parse_args(["--m", "3", "--n", "6", "--kind", " "])


def test_seed_and_restarts_options():
    p = Parser(prog="ftpin design x")
    add_seed_arg(p, help="S")
    add_restarts_arg(p, default=7, help="R")
    a = p.parse_args([])
    assert (a.seed, a.restarts) == (0, 7)
    assert p.parse_args(["--seed", "12", "--restarts", "1"]).seed == 12
    with pytest.raises(CommandLineError, match="--seed"):
        p.parse_args(["--seed", "x"])
    with pytest.raises(CommandLineError, match="MAX_RESTARTS"):
        p.parse_args(["--restarts", str(MAX_RESTARTS + 1)])
