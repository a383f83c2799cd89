"""Bounded parsers: nesting depth, number length, line length and .npy headers are refused
with a LimitError before the parser that would fail (RecursionError, ValueError, _csv.Error)
runs; malformed input raises the caller's error naming the source."""

from __future__ import annotations

import io
import json
import time

import numpy as np
import pytest
import yaml

import ftpin.limits as limits
from ftpin.errors import DesignError
from ftpin.io.parsers import (
    check_lines,
    csv_rows,
    load_json,
    load_npy,
    load_yaml,
    number_cell,
    unwrap_member,
)
from ftpin.io.tables import read_table
from ftpin.limits import MAX_NESTING_DEPTH, MAX_NUMBER_CHARS, LimitError


def _npy(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, array, allow_pickle=False)
    return buf.getvalue()


# ------------------------------------------------------------------------------ JSON


@pytest.mark.parametrize(
    "text",
    [
        "[" * 100_000 + "]" * 100_000,  # RecursionError in json.loads without the bound
        '{"a":' * 50_000 + "1" + "}" * 50_000,
        "[" * (MAX_NESTING_DEPTH + 1) + "]" * (MAX_NESTING_DEPTH + 1),
    ],
)
def test_json_too_deep(text):
    with pytest.raises(LimitError) as e:
        load_json(text, "deep.json", DesignError)
    message = str(e.value)
    assert "nesting depth of deep.json" in message
    assert "ftpin.limits.MAX_NESTING_DEPTH" in message and "\n" not in message


def test_json_depth_ignores_brackets_in_strings():
    text = json.dumps({"name": "[" * 1000 + '\\"{', "rows": [[1, 2]]})
    assert load_json(text, "ok.json", DesignError) == json.loads(text)
    depth = MAX_NESTING_DEPTH
    assert load_json("[" * depth + "]" * depth, "edge.json", DesignError) is not None


@pytest.mark.parametrize(
    "number", ["1" * 4_300, "-" + "9" * 5_000, "1." + "0" * 200, "1" * 50 + "e" + "1" * 60]
)
def test_json_number_too_long(number):
    with pytest.raises(LimitError) as e:
        load_json(f'{{"rows": [{number}]}}', "num.json", DesignError)
    message = str(e.value)
    assert "a number in num.json" in message and f"{len(number)} characters" in message
    assert "ftpin.limits.MAX_NUMBER_CHARS" in message


def test_json_invalid_names_file_and_line():
    with pytest.raises(DesignError, match=r"bad\.json:2: not valid JSON"):
        load_json('{"a": 1,\n oops}', "bad.json", DesignError)
    assert load_json("[1e308, -0.5, 12]", "ok.json", DesignError) == [1e308, -0.5, 12]


# ------------------------------------------------------------------------------ YAML


@pytest.mark.parametrize(
    "text",
    [
        "[" * 100_000 + "]" * 100_000,  # flow style
        "".join(f"{'  ' * i}a{i}:\n" for i in range(MAX_NESTING_DEPTH + 2)) + "  " * 40 + "x",
        "- " * (MAX_NESTING_DEPTH + 5) + "1",  # block sequences
    ],
)
def test_yaml_too_deep(text):
    with pytest.raises(LimitError) as e:
        load_yaml(text, "deep.yaml", DesignError)
    assert "nesting depth of deep.yaml" in str(e.value)
    assert "ftpin.limits.MAX_NESTING_DEPTH" in str(e.value)


@pytest.mark.parametrize("number", ["1" * 4_300, "-" + "7" * 5_000, "0." + "3" * 300])
def test_yaml_number_too_long(number):
    with pytest.raises(LimitError) as e:
        load_yaml(f"rows:\n  - a: {number}\n", "num.yaml", DesignError)
    assert "a number in num.yaml:2" in str(e.value)
    assert "ftpin.limits.MAX_NUMBER_CHARS" in str(e.value)


def test_yaml_long_strings_are_not_numbers():
    name = "n" * (MAX_NUMBER_CHARS * 3)
    assert load_yaml(f"name: {name}\nq: '{'1' * 500}'\n", "s.yaml", DesignError) == {
        "name": name,
        "q": "1" * 500,
    }


def test_yaml_invalid_names_file_and_line():
    with pytest.raises(DesignError, match=r"bad\.yaml:2: not valid YAML") as e:
        load_yaml("a: [1, 2\nb: }\n", "bad.yaml", DesignError)
    assert "\n" not in str(e.value)
    text = "a: {b: [1, 2.5]}\n"
    assert load_yaml(text, "ok.yaml", DesignError) == yaml.safe_load(text)


# ------------------------------------------------------------------------------ CSV / text


@pytest.mark.parametrize(
    "text,line",
    [
        ("alpha,a\n" + "1" * 200_000 + ",2\n", 2),  # _csv.Error without the bound
        ('"' + "x" * 70_000 + '"\n', 1),
        ("# comment\n\n" + "0 " * 40_000 + "\n", 3),
    ],
)
def test_csv_line_too_long(text, line):
    with pytest.raises(LimitError) as e:
        list(csv_rows(text, "long.csv", DesignError))
    assert f"line {line} of long.csv" in str(e.value)
    assert "ftpin.limits.MAX_CSV_LINE_CHARS" in str(e.value)
    with pytest.raises(LimitError):
        check_lines(text, "long.csv")


def test_csv_rows_skip_comments_and_name_lines():
    rows = list(csv_rows("# c\n1,2\n\n 3 , 4\n", "t.csv", DesignError))
    assert rows == [(2, ["1", "2"]), (4, ["3 ", " 4"])]
    with pytest.raises(DesignError, match=r"q\.csv:1: not a CSV row"):
        list(csv_rows('a,"b\nc', "q.csv", DesignError))


@pytest.mark.parametrize("cell,value", [(" 1.5 ", 1.5), ("-2e-3", -2e-3), ("nan", float("nan"))])
def test_number_cell_values(cell, value):
    np.testing.assert_equal(number_cell(cell, "t.csv:1", DesignError), value)


@pytest.mark.parametrize("cell", ["abc", "1,2", "0x10", ""])
def test_number_cell_not_a_number(cell):
    with pytest.raises(DesignError, match=r"t\.csv:4: .* is not a number"):
        number_cell(cell, "t.csv:4", DesignError)


def test_number_cell_too_long():
    with pytest.raises(LimitError, match=r"a number in t\.csv:4 .*4300 characters"):
        number_cell("1" * 4_300, "t.csv:4", DesignError)


# ------------------------------------------------------------------------------ .npy


def test_npy_real_arrays_load_as_float():
    for array in (np.arange(6.0).reshape(2, 3), np.arange(4, dtype=np.int32), np.float32([1.5])):
        out = load_npy(_npy(array), "a.npy", DesignError)
        assert out.dtype == np.float64
        np.testing.assert_array_equal(out, array)


@pytest.mark.parametrize(
    "array,fragment",
    [
        (np.array([[1 + 2j, 3]]), "dtype complex128; a Jacobian is real (the imaginary part"),
        (np.array(["a", "b"]), "dtype <U1; a Jacobian is real"),
        (np.array([b"x"]), "dtype |S1; a Jacobian is real"),
        (np.array([True, False]), "dtype bool; a Jacobian is real"),
        (np.zeros(2, dtype=[("x", "f8")]), "a Jacobian is real"),
    ],
)
def test_npy_non_real_arrays_are_refused(array, fragment):
    with pytest.raises(DesignError) as e:
        load_npy(_npy(array), "j.npy", DesignError, "a Jacobian")
    assert str(e.value).startswith("j.npy: ") and fragment in str(e.value)


def test_npy_huge_header_is_refused_on_one_line():
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (2,), " + " " * 100_000 + "}"
    header += " " * (-(len(header) + 11) % 64) + "\n"
    data = (
        b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little")
        if len(header) < 65536
        else (b"\x93NUMPY\x02\x00" + len(header).to_bytes(4, "little"))
    )
    data += header.encode("latin-1") + np.zeros(2).tobytes()
    with pytest.raises(LimitError) as e:
        load_npy(data, "big.npy", DesignError)
    message = str(e.value)
    assert "the .npy header of big.npy" in message and "MAX_NPY_HEADER_BYTES" in message
    assert "\n" not in message and len(message) < 300


@pytest.mark.parametrize(
    "data", [b"not numpy at all", b"\x93NUMPY\x09\x00\x10\x00", b"\x93NUMPY\x01\x00\x05\x00{bad"]
)
def test_npy_malformed(data):
    with pytest.raises(DesignError) as e:
        load_npy(data, "bad.npy", DesignError)
    assert str(e.value).startswith("bad.npy: ") and "\n" not in str(e.value)


def test_npy_object_array_is_not_unpickled():
    buf = io.BytesIO()
    np.save(buf, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(DesignError, match=r"o\.npy: not a numeric \.npy array"):
        load_npy(buf.getvalue(), "o.npy", DesignError)


def _alias_bomb(levels: int, tail: str = "") -> str:
    text = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n"
    for i in range(1, levels + 1):
        text += f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]\n"
    return text + tail


@pytest.mark.parametrize("key", ["convention", "name", "rows"])
def test_yaml_alias_bomb_is_refused_quickly(tmp_path, key):
    """About 500 bytes standing for 10^9 values: read_table hung in str() or the row loop."""
    text = _alias_bomb(8, f"angle_unit: deg\n{key}: *a8\n")
    assert len(text) < 600
    start = time.process_time()
    with pytest.raises(LimitError) as e:
        load_yaml(text, "bomb.yaml", DesignError)
    assert time.process_time() - start < 20.0  # about 2 s of CPU
    assert "bomb.yaml holds more than" in str(e.value) and "MAX_DOCUMENT_VALUES" in str(e.value)
    path = tmp_path / "bomb.yaml"
    path.write_text(text)
    with pytest.raises(LimitError, match="YAML aliases"):
        read_table(path)


def test_yaml_small_aliases_are_fine(monkeypatch):
    data = load_yaml(_alias_bomb(2), "ok.yaml", DesignError)  # 9^3 = 729 values
    assert len(data["a2"]) == 9 and data["a2"][0] is data["a1"]
    monkeypatch.setattr(limits, "MAX_DOCUMENT_VALUES", 500)
    with pytest.raises(LimitError, match="more than 500 values"):
        load_yaml(_alias_bomb(2), "ok.yaml", DesignError)


def test_unwrap_member_takes_the_key_or_passes_a_list_through():
    rows = [[1.0, 2.0]]
    assert unwrap_member({"rows": rows}, "rows", "the rows", "f.json", DesignError) is rows
    assert unwrap_member(rows, "rows", "the rows", "f.json", DesignError) is rows


def test_unwrap_member_names_the_keys_found_on_one_line():
    with pytest.raises(DesignError) as e:
        unwrap_member({"a": 1, "b\nc": 2}, "rows", "the rows", "f.json", DesignError)
    assert str(e.value) == (
        "f.json: a JSON object must hold the rows under 'rows' (found keys: a, b c)"
    )
    with pytest.raises(DesignError, match=r"\(found keys: none\)"):
        unwrap_member({}, "rows", "the rows", "f.json", DesignError)
    many = {f"key{i:03d}": i for i in range(100)}
    with pytest.raises(DesignError) as e:
        unwrap_member(many, "rows", "the rows", "f.json", DesignError)
    listed = ", ".join(many)
    assert f"({len(listed)} characters))" in str(e.value)


@pytest.mark.parametrize(
    "text", ['{"a": 1, "a": 2}', '{"rows": [{"alpha": 0, "alpha": 90}]}', '[{"x": 1, "x": 1}]']
)
def test_json_key_twice_is_refused(text: str) -> None:
    # Python's json keeps the last value silently: {"alpha": 0, "alpha": 90} was alpha = 90
    assert json.loads(text)  # what the standard library accepts
    with pytest.raises(DesignError, match="appears twice in one JSON object"):
        load_json(text, "t.json", DesignError)
    assert load_json('{"a": 1, "b": {"a": 2}}', "t.json", DesignError) == {"a": 1, "b": {"a": 2}}


@pytest.mark.parametrize("text", ["a: 1\na: 2\n", "rows:\n- {alpha: 0, alpha: 90}\n"])
def test_yaml_key_twice_is_refused_and_merge_keys_still_override(text: str) -> None:
    assert yaml.safe_load(text)  # PyYAML keeps the last value silently
    with pytest.raises(DesignError, match=r"t.yaml:\d+: .*appears twice in one mapping"):
        load_yaml(text, "t.yaml", DesignError)
    merged = "t: &t {a: 1, b: 2}\nu: {<<: *t, a: 3}\n"  # a merge key's values may be overridden
    assert load_yaml(merged, "t.yaml", DesignError)["u"] == {"a": 3, "b": 2}
