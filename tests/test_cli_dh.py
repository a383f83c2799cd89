"""``ftpin dh`` (ftpin/cli/dh.py): a DH table file to URDF + SRDF, checked in Pinocchio.

The printed Jacobian and the emitted URDF's own Jacobian (loaded back with ftpin.Arm, i.e.
Pinocchio) at the nominal configuration must agree, and both must match the closed form of a
planar 2R arm: J = [[-a1 s1 - a2 s12, -a2 s12], [a1 c1 + a2 c12, a2 c12]] for (vx, vy).
"""

from __future__ import annotations

import json
import math

import numpy as np
from cli_helpers import run

from ftpin import Arm


def test_dh_table_to_urdf_matches_the_closed_form(capsys, tmp_path):
    csv = tmp_path / "r2.csv"
    csv.write_text("alpha,a,theta,d\n0,0.7,30,0\n0,0.4,45,0\n")
    out = tmp_path / "r2.urdf"
    code, text, err = run(capsys, "dh", csv, "-o", out, "--json")
    assert code == 0, err
    d = json.loads(text)
    assert d["urdf_path"] == str(out) and d["angle_unit"] == "rad"
    q = np.array(d["q_nominal"])
    t1, t12 = math.radians(30), math.radians(75)
    closed = np.array(
        [
            [-0.7 * math.sin(t1) - 0.4 * math.sin(t12), -0.4 * math.sin(t12)],
            [0.7 * math.cos(t1) + 0.4 * math.cos(t12), 0.4 * math.cos(t12)],
        ]
    )
    J = np.array(d["jacobian"])
    # the table's Jacobian in its base frame: (vx, vy) rows about the tool point
    np.testing.assert_allclose(J[:2], closed, atol=1e-12)
    arm = Arm.from_urdf(out)
    np.testing.assert_allclose(arm.q_ref, q, atol=1e-12)
    np.testing.assert_allclose(arm.jacobian(arm.q_ref)[:2], closed, atol=1e-9)


def test_dh_text_says_nothing_was_written(capsys, tmp_path):
    csv = tmp_path / "r2.csv"
    csv.write_text("alpha,a,theta,d\n0,0.7,30,0\n0,0.4,45,0\n")
    code, text, _ = run(capsys, "dh", csv)
    assert code == 0 and "nothing written" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r2.csv"]


def test_dh_does_not_overwrite_its_table(capsys, tmp_path):
    # -o TABLE --force wrote the URDF over the table it had just read
    table = tmp_path / "arm.csv"
    table.write_text("alpha,a,theta,d\n0,1,0,0\n0,1,0,0\n")
    code, _, err = run(capsys, "dh", table, "-o", table, "--force")
    assert code == 2 and "is the input file" in err
    assert table.read_text().startswith("alpha,a,theta,d")
    assert not (tmp_path / "arm.srdf").exists()
