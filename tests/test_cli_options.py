"""Bounds on every option (ftpin/cli/options.py and the subcommands that use them).

Each bad command line must exit 2 with exactly one line on stderr, no traceback, nothing on
stdout and no file written. The bounds are the constants of :mod:`ftpin.limits`; each case
is checked against the constant itself, not a copy of its value.
"""

from __future__ import annotations

import itertools
import math
import subprocess
import sys
from pathlib import Path

import pytest
from _robots import random_arm_urdf
from cli_helpers import run, write_planar_3r

from ftpin import limits
from ftpin.cli.options import CommandLineError, Parser, count, positive_float, seed


@pytest.fixture()
def arm30(tmp_path: Path) -> Path:
    p = tmp_path / "arm30.urdf"
    p.write_text(random_arm_urdf(30, seed=3))
    return p


def assert_refused(capsys, tmp_path: Path, argv: list[object], needle: str = "") -> str:
    before = sorted(tmp_path.rglob("*"))
    code, out, err = run(capsys, *argv)
    assert code == 2, (argv, out, err)
    assert out == "", argv
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("ftpin: error: "), (argv, err)
    assert "Traceback" not in err
    assert needle in err, (argv, err)
    assert sorted(tmp_path.rglob("*")) == before, argv
    return lines[0]


def test_samples_over_the_limit_names_it(capsys, tmp_path):
    r3 = write_planar_3r(tmp_path)
    line = assert_refused(capsys, tmp_path, ["analyze", r3, "--samples", "1e12"])
    assert "ftpin.limits.MAX_CONFIGURATIONS" in line and "1000000000000" in line
    assert f"{limits.MAX_CONFIGURATIONS}" in line
    over = limits.MAX_CONFIGURATIONS + 1
    assert_refused(capsys, tmp_path, ["analyze", r3, "--samples", over], "MAX_CONFIGURATIONS")


def test_failure_sets_over_the_limit(capsys, tmp_path, arm30):
    # f = 15 on 30 joints: sum_k C(30, k) = 1.55e8 sets
    sets = sum(math.comb(30, k) for k in range(1, 16))
    assert sets > 1.5e8
    line = assert_refused(capsys, tmp_path, ["analyze", arm30, "--failures", "15"])
    assert "MAX_FAILURE_SETS" in line and f"{sets:,}" in line
    # the largest f the limit allows runs (kinematics only, to keep it short)
    f_ok = max(
        f
        for f in range(1, 31)
        if sum(math.comb(30, k) for k in range(1, f + 1)) <= limits.MAX_FAILURE_SETS
    )
    assert f_ok >= 2
    code, _, err = run(
        capsys, "analyze", arm30, "--failures", f_ok, "--no-dynamics", "--task", "vx,vy,vz"
    )
    assert code == 0, err
    assert_refused(
        capsys, tmp_path, ["view", arm30, "--worst", f_ok + 1, "--html", tmp_path / "v.html"]
    )


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["view", "planar3r", "--swing-time", "1e6"], "MAX_SWING_TIME"),
        (["view", "planar3r", "--swing-time", "1e308"], "MAX_SWING_TIME"),
        (["view", "planar3r", "--swing-time", "1e999"], "finite"),
        (["view", "planar3r", "--swing-time", "0"], "> 0"),
        (["view", "planar3r", "--swing-time", "nan"], "finite"),
        (["design", "optimize", "--m", "3", "--n", "5", "--restarts", "1e9"], "MAX_RESTARTS"),
        (["design", "equal-ft", "--m", "3", "--restarts", "1e9"], "MAX_RESTARTS"),
        (["design", "optimize", "--m", "3", "--n", "100000"], "MAX_DESIGN_JOINTS"),
        (["design", "optimize", "--m", "3", "--n", "5", "--seed", "-1"], "0.."),
        (["analyze", "planar3r", "--samples", "5", "--seed", "-1"], "0.."),
        (["analyze", "planar3r", "--samples", "5", "--seed", str(2**64)], "MAX_SEED"),
        (["analyze", "planar3r", "--task", ""], "--task"),
        (["analyze", "planar3r", "--task", "  "], "--task"),
        (["design", "equal-ft", "--m", "3", "--task", ""], "--task"),
        (["analyze", "planar3r", "--reference", "nope"], "--reference"),
        (["analyze", "planar3r", "--srdf", "x.srdf"], "--srdf"),
        (["analyze", "panda", "--srdf", "x.srdf"], "--srdf"),
        (["design", "family", "x.json", "--limit", "-1"], "--limit"),
        (["design", "family", "x.json", "--limit", "1e12"], "MAX_FAMILY_GROUPS"),
        (["design", "wrist", "--alpha", "inf"], "finite"),
        (["analyze", "planar3r", "--samples", "1.5"], "not an integer"),
        (["analyze", "planar3r", "--samples", "9" * 5000], "not an integer"),
        (["analyze", "planar3r", "--failures", "9" * 5000], "not an integer"),
        (["analyze", "planar3r", "--bogus"], "unrecognized"),
        (["analyze"], "ROBOT"),
        (["design"], "DESIGN_COMMAND"),
        (["nosuchcommand"], "invalid choice"),
        ([""], "invalid choice"),
        (["analyze", ""], "ROBOT"),
        (["view", "planar3r", "--worst=--", "--html", "v.html"], "--worst"),
        (["analyze", "planar3r", "--samples=--"], "--samples"),
        (["view", "planar3r", "--lock=--", "--html", "v.html"], "--lock"),
        (["analyze", "planar3r", "--tip", ""], "--tip"),
        (["analyze", "planar3r", "--srdf", ""], "--srdf"),
        (["analyze", "planar3r", "--reference", ""], "--reference"),
        (["analyze", "planar3r", "--lock", ""], "--lock"),
        (["analyze", "planar3r", "--samples", "3", "--hist-index", ""], "--hist-index"),
        (["analyze", "planar3r", "--q-file", ""], "--q-file"),
        (["view", "planar3r", "--html", ""], "--html"),
        (
            ["map", "planar3r", "--joints", "joint1", "", "--index", "w", "--png", "x.png"],
            "--joints",
        ),
        (["map", "planar3r", "--joints", "joint1", "joint2", "--index", ""], "--index"),
        (["dh", ""], "table"),
        (["dh", "t.csv", "-o", ""], "--output"),
        (["dh", "t.csv", "--name", ""], "--name"),
        (["design", "from-jacobian", "J.json", "--complement", ""], "--complement"),
        (["design", "from-jacobian", "J.json", "--save-table", ""], "--save-table"),
        (["design", "equal-ft", "--m", "3", "--joint-types", ""], "--joint-types"),
        (["design", "family", ""], "jacobian"),
    ],
)
def test_bad_option_exits_2_with_one_line(capsys, tmp_path, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    assert_refused(capsys, tmp_path, argv, needle)


def test_many_bad_combinations(capsys, tmp_path, monkeypatch):
    # every command with one bad value for each bounded option it has, plus an output path
    # that must stay unwritten
    monkeypatch.chdir(tmp_path)
    (tmp_path / "in").mkdir()
    r3 = write_planar_3r(tmp_path / "in")
    bad = {
        "--samples": ["0", "-3", "1e12", "x", "1e999", ""],
        "--seed": ["-1", str(2**64), "x", "0.5"],
        "--failures": ["x", "1.5", "9" * 200],
        "--swing-time": ["-1", "0", "1e6", "inf", "nan", "x"],
        "--worst": ["x", "1.5"],
        "--task": ["", " "],
        "--grid": ["x", "1.5"],
        "--restarts": ["0", "1e9", "x"],
        "--n": ["1e6", "0", "x"],
        "--limit": ["-1", "1e12", "x"],
        "--density": ["0", "-1", "inf", "x"],
        "--link-radius": ["0", "nan"],
        "--tol": ["0", "-1e-3", "inf"],
        "--alpha": ["inf", "nan", "x"],
    }
    commands = {
        "analyze": ([r3], ["--samples", "--seed", "--failures", "--task"]),
        "view": ([r3, "--html", "out.html"], ["--swing-time", "--worst", "--task"]),
        "map": (
            [r3, "--joints", "joint2", "joint3", "--index", "manipulability", "--png", "m.png"],
            ["--grid", "--task"],
        ),
        "design optimize": (["--m", "3", "--n", "5", "-o", "a.urdf"], ["--restarts", "--n"]),
        "design equal-ft": (["--m", "3", "-o", "b.urdf"], ["--restarts", "--seed", "--n"]),
        "design wrist": (["-o", "w.urdf"], ["--alpha"]),
        "design family": (["x.json"], ["--limit"]),
        "dh": (["t.csv", "-o", "t.urdf"], ["--density", "--link-radius"]),
        "design from-jacobian": (["J.json", "-o", "j.urdf"], ["--tol", "--density"]),
    }
    cases = 0
    for command, (base, flags) in commands.items():
        for flag, value in itertools.chain.from_iterable(((f, v) for v in bad[f]) for f in flags):
            assert_refused(capsys, tmp_path, [*command.split(), *base, f"{flag}={value}"])
            cases += 1
    assert cases > 60


def test_types_agree_with_limits():
    assert count("MAX_RESTARTS")(str(limits.MAX_RESTARTS)) == limits.MAX_RESTARTS
    assert count("MAX_RESTARTS")("1e3") == 1000
    assert seed()("0") == 0 and seed()(str(limits.MAX_SEED)) == limits.MAX_SEED
    assert positive_float("MAX_SWING_TIME")(str(limits.MAX_SWING_TIME)) == limits.MAX_SWING_TIME
    p = Parser(prog="ftpin x")
    p.add_argument("--n", type=count("MAX_RESTARTS"))
    with pytest.raises(CommandLineError, match=r"--n: .*MAX_RESTARTS") as info:
        p.parse_args(["--n", str(limits.MAX_RESTARTS + 1)])
    assert info.value.prog == "ftpin x"


def test_console_script_one_line_for_a_bound():
    proc = subprocess.run(
        [sys.executable, "-m", "ftpin", "view", "planar3r", "--swing-time", "1e308"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1 and "MAX_SWING_TIME" in proc.stderr


def test_seeded_random_bad_command_lines(capsys, tmp_path, monkeypatch):
    # 300 command lines from a fixed seed: a command, its good arguments, then one to three
    # bad values drawn from a pool that no option accepts, in random order
    import numpy as np

    monkeypatch.chdir(tmp_path)
    rng = np.random.default_rng(20261217)
    commands = [
        ["analyze", "planar3r"],
        ["analyze", "planar3r", "--samples", "5"],
        ["view", "planar3r", "--html", "v.html"],
        ["map", "planar3r", "--joints", "joint1", "joint2", "--index", "w", "--npz", "m.npz"],
        ["design", "optimize", "--m", "3", "--n", "5", "-o", "o.urdf"],
        ["design", "equal-ft", "--m", "3", "-o", "e.urdf"],
        ["design", "wrist", "-o", "w.urdf"],
        ["design", "family", "f.json"],
        ["dh", "t.csv", "-o", "t.urdf"],
        ["design", "from-jacobian", "J.json", "-o", "j.urdf"],
    ]
    bad_values = ["", " ", "nan", "inf", "-inf", "1e999", "-1", "1e12", "0x", "9" * 4400, "--"]
    flags = {
        "analyze": ["--samples", "--seed", "--failures", "--task", "--tip", "--q-file"],
        "view": ["--swing-time", "--worst", "--task", "--lock"],
        "map": ["--grid", "--x-range", "--task", "--index"],
        "design": ["--restarts", "--n", "--limit", "--alpha", "--task", "--tol"],
        "dh": ["--density", "--link-radius", "--name"],
    }
    refused = 0
    for _ in range(300):
        base = list(commands[rng.integers(len(commands))])
        pool = flags[base[0]]
        extra = []
        for _k in range(int(rng.integers(1, 4))):
            flag = str(pool[rng.integers(len(pool))])
            value = str(bad_values[rng.integers(len(bad_values))])
            if flag == "--x-range":
                extra.append(f"{flag}={value}")  # takes two values: one bad one is enough
                continue
            extra.append(f"{flag}={value}")
        argv = [*base, *extra]
        before = sorted(tmp_path.rglob("*"))
        code, out, err = run(capsys, *argv)
        if code == 2 and not out:
            lines = err.splitlines()
            assert len(lines) == 1 and lines[0].startswith("ftpin: error: "), (argv, err)
            assert sorted(tmp_path.rglob("*")) == before, argv  # nothing written
            refused += 1
        else:  # a value that some option accepts (e.g. -1 for --alpha): it must still work
            assert code == 0 and "Traceback" not in err, (argv, err)
    assert refused >= 250
