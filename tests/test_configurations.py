"""Configurations files (.npy, .json, text/.csv): every format gives the same (N, n) array;
every bad file is named with its row or line; limits hold."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import ftpin.limits as limits
from ftpin.errors import ConfigurationError, FtpinError
from ftpin.io.configurations import read_configurations
from ftpin.limits import LimitError

ROWS = [[0.0, -1.5, 2.25], [1e-3, 0.5, -3.0]]
Q = np.array(ROWS)


def _write_all(tmp_path):
    np.save(tmp_path / "q.npy", Q)
    (tmp_path / "q.json").write_text(json.dumps(Q.tolist()))
    (tmp_path / "o.json").write_text(json.dumps({"configurations": Q.tolist()}))
    (tmp_path / "q.csv").write_text(
        "# q1,q2,q3\n" + "\n".join(",".join(map(repr, r)) for r in ROWS)
    )
    (tmp_path / "q.txt").write_text(
        "\n".join(" ".join(map(repr, r)) + "  # a comment" for r in ROWS) + "\n\n"
    )
    (tmp_path / "q.dat").write_text("\n".join(";".join(map(repr, r)) for r in ROWS))
    return ["q.npy", "q.json", "o.json", "q.csv", "q.txt", "q.dat"]


def test_every_format_reads_the_same_array(tmp_path):
    for name in _write_all(tmp_path):
        out = read_configurations(tmp_path / name, 3)
        assert out.dtype == np.float64 and out.shape == (2, 3), name
        np.testing.assert_array_equal(out, Q, err_msg=name)
    assert read_configurations(str(tmp_path / "q.csv"), np.int64(3)).shape == (2, 3)


@pytest.mark.parametrize(
    "name,content,fragment",
    [
        ("q.txt", "0 0 0\n0 nan 1\n", "row 1 (0-based), line 2"),
        ("q.txt", "0 0\n", "line 1: 2 values, but the arm has 3 joints"),
        ("q.txt", "# nothing\n", "no configurations"),
        ("q.txt", "0 a 1\n", "line 1: not a list of numbers: '0 a 1'"),
        ("q.csv", "1,2,3\n4,5,inf\n", "row 1 (0-based), line 2 contains NaN or infinite"),
        ("q.json", "[[1, 2, 3], [4, 5]]", "row 1 (0-based) has 2 values"),
        ("q.json", '[[1, 2, "x"]]', "row 0 (0-based), value 2: 'x' is not a number"),
        ("q.json", "[[1, 2, true]]", "value 2: True is not a number"),
        ("q.json", '{"q": [[1, 2, 3]]}', "must hold the rows under 'configurations'"),
        ("q.json", "[1, 2, 3]", "a list of rows, each a list of 3 numbers"),
        ("q.json", "[[1, 2, NaN]]", "row 0 (0-based) contains NaN"),
        ("q.json", "[]", "no configurations"),
        ("q.json", "[[1, 2, 3]", "not valid JSON"),
    ],
)
def test_bad_text_and_json_files(tmp_path, name, content, fragment):
    p = tmp_path / name
    p.write_text(content)
    with pytest.raises(ConfigurationError) as e:
        read_configurations(p, 3)
    assert fragment in str(e.value) and str(p) in str(e.value)


@pytest.mark.parametrize(
    "array,fragment",
    [
        (np.zeros((2, 3), dtype=complex), "dtype complex128; a configuration array is real"),
        (np.array([["a", "b", "c"]]), "dtype <U1"),
        (np.zeros((2, 4)), "array of shape (2, 4); need (N, 3)"),
        (np.zeros(3), "array of shape (3,); need (N, 3)"),
        (np.zeros((0, 3)), "no configurations"),
        (np.array([[0.0, np.inf, 0.0]]), "row 0 (0-based) contains NaN or infinite"),
    ],
)
def test_bad_npy_files(tmp_path, array, fragment):
    p = tmp_path / "q.npy"
    np.save(p, array)
    with pytest.raises(ConfigurationError) as e:
        read_configurations(p, 3)
    assert fragment in str(e.value) and str(p) in str(e.value)


def test_missing_fifo_and_directory(tmp_path):
    with pytest.raises(ConfigurationError, match="no such file"):
        read_configurations(tmp_path / "missing.txt", 3)
    os.mkfifo(tmp_path / "pipe.csv")
    with pytest.raises(ConfigurationError, match="it is a FIFO"):
        read_configurations(tmp_path / "pipe.csv", 3)
    with pytest.raises(ConfigurationError, match="it is a directory"):
        read_configurations(tmp_path, 3)


@pytest.mark.parametrize("n", [0, -1, 2.0, True, "3"])
def test_bad_joint_count(tmp_path, n):
    _write_all(tmp_path)
    with pytest.raises(ConfigurationError, match="joint count n must be an integer >= 1"):
        read_configurations(tmp_path / "q.txt", n)


def test_limits(tmp_path, monkeypatch):
    p = tmp_path / "long.txt"
    p.write_text("1 " * 40_000 + "\n")
    with pytest.raises(LimitError, match=r"line 1 of .*MAX_CSV_LINE_CHARS"):
        read_configurations(p, 40_000)
    p.write_text("1 2 " + "3" * 5_000 + "\n")
    with pytest.raises(LimitError, match=r"5000 characters.*MAX_NUMBER_CHARS"):
        read_configurations(p, 3)
    p = tmp_path / "deep.json"
    p.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(LimitError, match="MAX_NESTING_DEPTH"):
        read_configurations(p, 3)
    np.save(tmp_path / "q.npy", np.zeros((100, 3)))
    monkeypatch.setattr(limits, "MAX_CONFIGURATIONS_FILE_BYTES", 1000)
    with pytest.raises(LimitError) as e:
        read_configurations(tmp_path / "q.npy", 3)
    assert isinstance(e.value, FtpinError)
    assert "configurations file" in str(e.value) and "MAX_CONFIGURATIONS_FILE_BYTES" in str(e.value)
