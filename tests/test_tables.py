"""DH table files (csv/json/yaml) and Jacobian files (json/npy/csv): formats, round trips and
clear errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from dh_tables import random_table

import ftpin.limits as limits
from ftpin.dh import DHTable
from ftpin.errors import DesignError, FtpinError, OutputExistsError
from ftpin.io.tables import read_jacobian, read_table, table_from_dict, write_table
from ftpin.limits import LimitError


def _w(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_csv_degrees_by_default_and_rad_headers(tmp_path: Path) -> None:
    deg = _w(tmp_path / "deg.csv", "alpha,a,theta,d\n90,0.5,30,0.1\n0,1,-45,0\n")
    rad = _w(
        tmp_path / "rad.csv",
        f"alpha_rad,a,theta_rad,d\n{math.pi / 2},0.5,{math.pi / 6},0.1\n0,1,{-math.pi / 4},0\n",
    )
    t1, t2 = read_table(deg), read_table(rad)
    np.testing.assert_allclose(t1.alpha, [math.pi / 2, 0], atol=1e-15)
    np.testing.assert_allclose(t1.theta, [math.pi / 6, -math.pi / 4], atol=1e-15)
    np.testing.assert_allclose(t1.jacobian(), t2.jacobian(), atol=1e-15)
    assert t1.convention == "standard" and t1.joint_types == "RR"


def test_csv_optional_columns_and_comments(tmp_path: Path) -> None:
    f = _w(
        tmp_path / "t.csv",
        "# convention: modified\n# name: my_arm\n"
        "alpha,a,theta,d,type,offset,mass,lower,upper\n"
        "0,0,10,0.3,R,5,2.0,-90,90\n"
        "-90,0.2,0,0.4,P,0.1,1.5,,\n",
    )
    t = read_table(f)
    assert t.convention == "modified" and t.name == "my_arm" and t.joint_types == "RP"
    assert t.mass == (2.0, 1.5)
    np.testing.assert_allclose(t.offset, [math.radians(5), 0.1])  # prismatic offset in metres
    np.testing.assert_allclose(t.lower, [-math.pi / 2, -1.0])  # empty cells: defaults
    np.testing.assert_allclose(t.q_nominal, [math.radians(5), 0.3])


@pytest.mark.parametrize("suffix", [".csv", ".json", ".yaml"])
def test_round_trip(tmp_path: Path, suffix: str) -> None:
    rng = np.random.default_rng(3)
    for conv in ("standard", "modified"):
        t = random_table(rng, 5, conv).replace(mass=(1.0, 2.0, 3.0, 4.0, 5.0), name="rt")
        p = write_table(t, tmp_path / f"t_{conv}{suffix}")
        back = read_table(p)
        assert back.convention == t.convention and back.joint_types == t.joint_types
        for col in ("alpha", "a", "theta", "d", "offset", "lower", "upper", "mass"):
            np.testing.assert_allclose(getattr(back, col), getattr(t, col), atol=1e-12)
        np.testing.assert_allclose(back.base_matrix, t.base_matrix, atol=1e-15)
        q = rng.uniform(-1, 1, 5)
        np.testing.assert_allclose(back.jacobian(q), t.jacobian(q), atol=1e-12)
        with pytest.raises(OutputExistsError):
            write_table(t, p)


def test_json_yaml_need_angle_unit(tmp_path: Path) -> None:
    rows = [{"alpha": 90, "a": 0, "theta": 0, "d": 0.3}, {"alpha": 0, "a": 1, "theta": 45, "d": 0}]
    j = _w(tmp_path / "t.json", json.dumps({"rows": rows}))
    with pytest.raises(DesignError, match='missing \'angle_unit\'; say "deg" or "rad"'):
        read_table(j)
    y = _w(
        tmp_path / "t.yaml",
        "angle_unit: deg\nrows:\n"
        + "".join(
            f"  - {{alpha: {r['alpha']}, a: {r['a']}, theta: {r['theta']}, d: {r['d']}}}\n"
            for r in rows
        ),
    )
    t = read_table(y)
    np.testing.assert_allclose(t.theta, [0, math.pi / 4])
    r = _w(tmp_path / "r.json", json.dumps({"angle_unit": "rad", "rows": rows}))
    np.testing.assert_allclose(read_table(r).alpha, [90.0, 0.0])
    with pytest.raises(DesignError, match="angle_unit 'grad'"):
        table_from_dict({"angle_unit": "grad", "rows": rows})


def test_cli_json_output_reads_back(tmp_path: Path) -> None:
    # the --json document of `ftpin dh` is a table file (angle_unit rad)
    t = DHTable.standard(alpha=[90, 0], a=[0, 1], theta=[10, 20], d=[0.2, 0], degrees=True)
    doc = {"convention": "standard", "angle_unit": "rad", "rows": t.rows()}
    back = table_from_dict(doc)
    np.testing.assert_allclose(back.jacobian(), t.jacobian(), atol=1e-15)


@pytest.mark.parametrize(
    ("name", "text", "match"),
    [
        (
            "mixed.csv",
            "alpha,a,theta,d,convention\n0,1,0,0,standard\n0,1,0,0,modified\n",
            "mixed DH conventions",
        ),
        (
            "mixed2.csv",
            "# convention: modified\nalpha,a,theta,d,convention\n0,1,0,0,standard\n",
            "mixed DH conventions",
        ),
        (
            "type.csv",
            "alpha,a,theta,d,type\n0,1,0,0,R\n0,1,0,0,S\n",
            "row 2: unknown joint type 'S'; valid: R",
        ),
        ("neg.csv", "alpha,a,theta,d\n0,-0.5,0,0\n", "link length a = -0.5 < 0"),
        ("col.csv", "alpha,a,theta,d,twist\n0,1,0,0,1\n", "unknown column 'twist'"),
        ("miss.csv", "alpha,a,theta\n0,1,0\n", "row 1 has no 'd'"),
        ("num.csv", "alpha,a,theta,d\n0,one,0,0\n", "row 1 a: 'one' is not a number"),
        ("nan.csv", "alpha,a,theta,d\n0,1,nan,0\n", "row 1 theta: 'nan' is not finite"),
        ("cells.csv", "alpha,a,theta,d\n0,1,0\n", "data row 1 has 3 cells, the header 4"),
        ("empty.csv", "# nothing\n", "no header row"),
        ("unit.csv", "alpha,a_rad,theta,d\n0,1,0,0\n", "only angle columns"),
        ("mass.csv", "alpha,a,theta,d,mass\n0,1,0,0,1\n0,1,0,0,\n", "row 2 has no mass"),
        ("zero.csv", "alpha,a,theta,d,mass\n0,1,0,0,0\n", "link1: mass 0.0 kg is not positive"),
        (
            "limits.csv",
            "alpha,a,theta,d,lower,upper\n0,1,0,0,10,-10\n",
            "lower limit .* >= upper limit",
        ),
        ("bad.json", '{"angle_unit": "deg", "rows": [', "not valid JSON"),
        ("rows.json", '{"angle_unit": "deg", "rows": 3}', "'rows' must be a list of mappings"),
        (
            "mixed.json",
            json.dumps(
                {
                    "angle_unit": "deg",
                    "convention": "standard",
                    "rows": [{"alpha": 0, "a": 1, "theta": 0, "d": 0, "convention": "modified"}],
                }
            ),
            "mixed DH conventions",
        ),
        (
            "conv.json",
            json.dumps(
                {
                    "angle_unit": "deg",
                    "convention": "craig",
                    "rows": [{"alpha": 0, "a": 1, "theta": 0, "d": 0}],
                }
            ),
            "unknown DH convention 'craig'",
        ),
        ("bad.yaml", "angle_unit: deg\nrows: [1, 2\n", "not valid YAML"),
        ("list.yaml", "- 1\n- 2\n", "holds a mapping with 'angle_unit' and 'rows'"),
    ],
)
def test_bad_table_files(tmp_path: Path, name: str, text: str, match: str) -> None:
    path = _w(tmp_path / name, text)
    with pytest.raises(DesignError, match=match) as info:
        read_table(path)
    assert name in str(info.value)  # the message names the file


def test_table_file_errors(tmp_path: Path) -> None:
    with pytest.raises(FtpinError, match="does not exist"):
        read_table(tmp_path / "nope.csv")
    with pytest.raises(FtpinError, match=r"unknown DH table format '.txt'; use .csv, .json"):
        read_table(_w(tmp_path / "t.txt", "x"))
    (tmp_path / "dir.csv").mkdir()
    with pytest.raises(FtpinError, match="is not a file"):
        read_table(tmp_path / "dir.csv")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(FtpinError, match="not UTF-8"):
        read_table(tmp_path / "bin.csv")
    t = read_table(
        _w(tmp_path / "neg.csv", "alpha,a,theta,d\n0,-0.5,0,0\n"), normalize_lengths=True
    )
    np.testing.assert_allclose(t.forward_kinematics()[:3, 3], [-0.5, 0, 0], atol=1e-15)


def test_read_jacobian_json_object_without_the_key(tmp_path: Path) -> None:
    p = _w(tmp_path / "j.json", json.dumps({"J": [[1.0, 0.0]]}))
    with pytest.raises(DesignError) as e:
        read_jacobian(p)
    assert (
        str(e.value) == f"{p}: a JSON object must hold the matrix under 'jacobian' (found keys: J)"
    )


def test_read_jacobian_formats(tmp_path: Path) -> None:
    J = np.arange(12.0).reshape(2, 6) / 7
    a = read_jacobian(_w(tmp_path / "a.json", json.dumps(J.tolist())))
    b = read_jacobian(_w(tmp_path / "b.json", json.dumps({"jacobian": J.tolist()})))
    np.save(tmp_path / "c.npy", J)
    c = read_jacobian(tmp_path / "c.npy")
    d = read_jacobian(
        _w(
            tmp_path / "d.csv",
            "# a comment\n" + "\n".join(",".join(repr(float(x)) for x in row) for row in J) + "\n",
        )
    )
    for X in (a, b, c, d):
        np.testing.assert_array_equal(X, J)


@pytest.mark.parametrize(
    ("name", "content", "match"),
    [
        ("ragged.json", "[[1, 2], [3]]", "rows have different lengths"),
        ("text.json", '[[1, "x"]]', r"entry \(1, 2\) = 'x' is not a number"),
        ("bool.json", "[[1, true]]", "is not a number"),
        ("key.json", '{"J": [[1]]}', "under 'jacobian' .*found keys: J"),
        ("flat.json", "[1, 2, 3]", "a list of rows"),
        ("broken.json", "[[1, 2]", "not valid JSON"),
        ("text.csv", "1,2\n3,x\n", "d?text.csv:2: '3,x' is not a row of numbers"),
        ("ragged.csv", "1,2\n3\n", "rows have different lengths"),
        ("empty.csv", "# only a comment\n", "a list of rows"),
        ("nan.json", "[[1, NaN], [0, 1]]", r"nan\.json: entry \(1, 2\) is nan; .* must be finite"),
        ("inf.csv", "1,0\n0,-inf\n", r"inf\.csv: entry \(2, 2\) is -inf"),
    ],
)
def test_bad_jacobian_files(tmp_path: Path, name: str, content: str, match: str) -> None:
    with pytest.raises(DesignError, match=match):
        read_jacobian(_w(tmp_path / name, content))


def test_bad_jacobian_npy_and_paths(tmp_path: Path) -> None:
    np.save(tmp_path / "obj.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(DesignError, match=r"not a numeric \.npy array"):
        read_jacobian(tmp_path / "obj.npy")
    np.save(tmp_path / "s.npy", np.array(["a", "b"]))
    with pytest.raises(DesignError, match="dtype <U1; a Jacobian is real"):
        read_jacobian(tmp_path / "s.npy")
    np.save(tmp_path / "nan.npy", np.array([[1.0, np.nan]]))
    with pytest.raises(DesignError, match=r"nan\.npy: entry \(1, 2\) is nan"):
        read_jacobian(tmp_path / "nan.npy")
    np.save(tmp_path / "three.npy", np.zeros((2, 2, 2)))
    with pytest.raises(DesignError, match=r"2-D matrix, got shape \(2, 2, 2\)"):
        read_jacobian(tmp_path / "three.npy")
    _w(tmp_path / "fake.npy", "not numpy")
    with pytest.raises(DesignError, match=r"fake\.npy"):
        read_jacobian(tmp_path / "fake.npy")
    with pytest.raises(FtpinError, match="does not exist"):
        read_jacobian(tmp_path / "missing.json")
    with pytest.raises(FtpinError, match=r"unknown Jacobian format '.mat'; use .json, .npy, .csv"):
        read_jacobian(_w(tmp_path / "j.mat", "x"))


def test_table_file_round_trip(tmp_path: Path) -> None:
    # DHTable sits below io, so its files are read and written by ftpin.io (no DHTable methods)
    t = DHTable.modified(alpha=[0, 90], a=[0, 0.3], theta=[15, -40], d=[0.2, 0], degrees=True)
    p = write_table(t, tmp_path / "t.yaml")
    back = read_table(p)
    assert back.convention == "modified"
    np.testing.assert_allclose(back.jacobian(), t.jacobian(), atol=1e-12)
    with pytest.raises(OutputExistsError):
        write_table(t, p)


# ------------------------------------------------------------------------------ limits


@pytest.mark.parametrize(
    "name,text,limit",
    [
        ("deep.json", "[" * 100_000 + "]" * 100_000, "MAX_NESTING_DEPTH"),
        ("deep.yaml", "[" * 100_000 + "]" * 100_000, "MAX_NESTING_DEPTH"),
        (
            "int.json",
            '{"angle_unit": "deg", "rows": [{"alpha": ' + "1" * 5_000 + "}]}",
            "MAX_NUMBER_CHARS",
        ),
        (
            "int.yaml",
            "angle_unit: deg\nrows:\n- {alpha: " + "9" * 5_000 + "}\n",
            "MAX_NUMBER_CHARS",
        ),
        ("field.csv", "alpha,a,theta,d\n" + "1" * 200_000 + ",0,0,0\n", "MAX_CSV_LINE_CHARS"),
        (
            "name.csv",
            "# name: " + "n" * 200_000 + "\nalpha,a,theta,d\n0,0,0,0\n",
            "MAX_CSV_LINE_CHARS",
        ),
        ("cell.csv", "alpha,a,theta,d\n" + "1" * 4_400 + ",0,0,0\n", "MAX_NUMBER_CHARS"),
    ],
)
def test_table_limits(tmp_path: Path, name: str, text: str, limit: str) -> None:
    path = _w(tmp_path / name, text)
    with pytest.raises(LimitError) as info:
        read_table(path)
    assert f"ftpin.limits.{limit}" in str(info.value) and "\n" not in str(info.value)
    assert isinstance(info.value, FtpinError)


@pytest.mark.parametrize(
    "name,text,limit",
    [
        ("deep.json", '{"jacobian": ' + "[" * 50_000 + "]" * 50_000 + "}", "MAX_NESTING_DEPTH"),
        ("big.json", "[[1, " + "2" * 4_300 + "]]", "MAX_NUMBER_CHARS"),
        ("field.csv", "1," + "2" * 200_000 + "\n", "MAX_CSV_LINE_CHARS"),
        ("cell.csv", "1," + "2" * 4_300 + "\n", "MAX_NUMBER_CHARS"),
    ],
)
def test_jacobian_limits(tmp_path: Path, name: str, text: str, limit: str) -> None:
    path = _w(tmp_path / name, text)
    with pytest.raises(LimitError) as info:
        read_jacobian(path)
    assert f"ftpin.limits.{limit}" in str(info.value) and name in str(info.value)


def test_jacobian_npy_complex_and_header(tmp_path: Path) -> None:
    np.save(tmp_path / "c.npy", np.array([[1.0, 2.0 + 1e-3j]]))
    with pytest.raises(DesignError, match="dtype complex128; a Jacobian is real") as info:
        read_jacobian(tmp_path / "c.npy")
    assert "imaginary part" in str(info.value)
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1), }" + " " * 100_000
    header += " " * (-(len(header) + 13) % 64) + "\n"
    data = b"\x93NUMPY\x02\x00" + len(header).to_bytes(4, "little") + header.encode()
    (tmp_path / "h.npy").write_bytes(data + np.zeros(1).tobytes())
    with pytest.raises(LimitError, match=r"the \.npy header of .*h\.npy is \d+ bytes"):
        read_jacobian(tmp_path / "h.npy")


def test_table_and_jacobian_file_size(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = _w(tmp_path / "t.csv", "alpha,a,theta,d\n0,0.5,0,0\n")
    monkeypatch.setattr(limits, "MAX_TABLE_FILE_BYTES", 8)
    with pytest.raises(
        LimitError, match=r"DH table file .*t\.csv is \d+ bytes, over the limit of 8"
    ):
        read_table(path)
    np.save(tmp_path / "j.npy", np.eye(6))
    monkeypatch.setattr(limits, "MAX_JACOBIAN_FILE_BYTES", 100)
    with pytest.raises(LimitError, match="MAX_JACOBIAN_FILE_BYTES"):
        read_jacobian(tmp_path / "j.npy")


def test_table_with_more_rows_than_joints_allowed(tmp_path: Path) -> None:
    """A 5 000-row table made `ftpin dh` write a URDF that crashed Pinocchio: refused on reading."""
    rows = "\n".join("0,0.1,0,0" for _ in range(limits.MAX_URDF_JOINTS + 1))
    path = _w(tmp_path / "long.csv", "alpha,a,theta,d\n" + rows + "\n")
    with pytest.raises(LimitError) as info:
        read_table(path)
    message = str(info.value)
    assert f"DH table {path} is {limits.MAX_URDF_JOINTS + 1}" in message
    assert "ftpin.limits.MAX_URDF_JOINTS" in message
    data = {"angle_unit": "deg", "rows": [{"alpha": 0, "a": 1, "theta": 0, "d": 0}] * 5_000}
    with pytest.raises(LimitError, match="is 5000, over the limit"):
        table_from_dict(data)
    ok = _w(tmp_path / "ok.csv", "alpha,a,theta,d\n" + "\n".join(rows.split("\n")[:-1]) + "\n")
    assert read_table(ok).n == limits.MAX_URDF_JOINTS


def test_jacobian_with_more_columns_than_joints_allowed(tmp_path: Path) -> None:
    n = limits.MAX_URDF_JOINTS + 1
    np.save(tmp_path / "wide.npy", np.ones((3, n)))
    _w(tmp_path / "wide.csv", ",".join(["1"] * n) + "\n")
    for name in ("wide.npy", "wide.csv"):
        with pytest.raises(LimitError) as info:
            read_jacobian(tmp_path / name)
        assert f"columns (joints) of the Jacobian {tmp_path / name} is {n}" in str(info.value)
    np.save(tmp_path / "ok.npy", np.ones((3, n - 1)))
    assert read_jacobian(tmp_path / "ok.npy").shape == (3, n - 1)


@pytest.mark.parametrize("bad", [5, None, {"rows": []}, "alpha,a,theta,d"])
def test_writers_refuse_what_is_not_a_table(tmp_path: Path, bad: object) -> None:
    from ftpin.io.tables import table_to_csv, table_to_dict

    kind = type(bad).__name__
    for call in (
        lambda: write_table(bad, tmp_path / "t.csv"),  # type: ignore[arg-type]
        lambda: table_to_csv(bad),  # type: ignore[arg-type]
        lambda: table_to_dict(bad),  # type: ignore[arg-type]
    ):
        with pytest.raises(DesignError, match=f"expected a DHTable, got {kind}"):
            call()
    assert not (tmp_path / "t.csv").exists()
