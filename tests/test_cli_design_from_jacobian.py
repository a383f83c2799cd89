"""``ftpin design from-jacobian`` (ftpin/cli/design.py): file in, arm out.

The dissertation's optimal 4-joint wrist Jacobian (7.16) goes in as a JSON file; the emitted
URDF, loaded back in Pinocchio, must have that Jacobian at its nominal configuration and every
single-failure relative manipulability 1/2 (docs/theory.md §6).
"""

from __future__ import annotations

import json

import numpy as np
from cli_helpers import run

from ftpin.design import measure_urdf

J_WRIST = [
    [0, 0, 0.75, -0.75],
    [0, -np.sqrt(3) / 2, 0.649519052838329, 0.21650635094610965],
    [1, -0.5, 0.125, -0.625],
]


def test_wrist_jacobian_file_to_urdf(capsys, tmp_path):
    jf = tmp_path / "J.json"
    jf.write_text(json.dumps({"jacobian": J_WRIST}))
    out, table = tmp_path / "w.urdf", tmp_path / "w.csv"
    code, text, err = run(
        capsys,
        "design",
        "from-jacobian",
        jf,
        "--kind",
        "orientation",
        "-o",
        out,
        "--save-table",
        table,
        "--json",
    )
    assert code == 0, err
    d = json.loads(text)
    assert d["urdf_path"] == str(out) and d["task"] == "orientation" and d["rank"] == 3
    assert out.is_file() and table.is_file()
    np.testing.assert_allclose(measure_urdf(out, "orientation", 1), 0.5, atol=1e-9)
    # an existing output is refused before any work: the table is not rewritten either
    before = table.read_text()
    code, _, err = run(capsys, "design", "from-jacobian", jf, "--kind", "orientation", "-o", out)
    assert code == 2 and "exists" in err and table.read_text() == before


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


def test_outputs_are_checked_before_anything_is_written(capsys, tmp_path):
    # each of these wrote the URDF and SRDF (or the table), then failed on the next output
    jf = tmp_path / "J.json"
    jf.write_text(json.dumps({"jacobian": J_WRIST}))
    cases = [
        (["-o", tmp_path / "a.csv", "--save-table", tmp_path / "a.csv"], "a.csv is named twice"),
        (["-o", tmp_path / "b.urdf", "--save-table", tmp_path / "b.urdf"], "unknown DH table"),
        (["-o", tmp_path / "c.urdf", "--save-table", tmp_path / "c.srdf"], "unknown DH table"),
        (["-o", tmp_path / "e.srdf"], "must not end in .srdf"),
    ]
    for extra, match in cases:
        code, _, err = run(capsys, "design", "from-jacobian", jf, "--kind", "orientation", *extra)
        assert code == 2 and match in err and len(err.strip().splitlines()) == 1, (extra, err)
        assert _files(tmp_path) == ["J.json"], extra


def test_the_input_file_is_never_the_output(capsys, tmp_path):
    # with --force, -o J.json replaced the design Jacobian by the URDF it was read into
    jf = tmp_path / "J.json"
    text = json.dumps({"jacobian": J_WRIST})
    jf.write_text(text)
    (tmp_path / "link.json").symlink_to(jf)
    for target in (jf, tmp_path / "link.json"):
        for opt in ("-o", "--save-table"):
            argv = ["design", "from-jacobian", jf, "--kind", "orientation", opt, target]
            code, _, err = run(capsys, *argv, "--force")
            assert code == 2 and "is the input file" in err, (target, opt, err)
    assert jf.read_text() == text
