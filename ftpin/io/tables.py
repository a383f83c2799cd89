"""Reading and writing DH tables (csv, json, yaml) and design Jacobians (json, npy, csv).

DH table files
--------------
Columns ``alpha``, ``a``, ``theta``, ``d`` and optional ``type`` (``R``/``P``, default R),
``offset``, ``mass`` [kg], ``lower``, ``upper`` (joint limits in q), ``convention``.

* **csv**: one header row, one row per joint. Angles (``alpha``, ``theta`` and, for revolute
  joints, ``offset``, ``lower``, ``upper``) are in **degrees** unless the header says
  ``alpha_rad``/``theta_rad``/``offset_rad``/``lower_rad``/``upper_rad`` (``_deg`` suffixes
  are accepted too). Lengths in metres. Comment lines start with ``#``; the comments
  ``# convention: standard|modified``, ``# name: ...``, ``# base: <16 numbers>`` and
  ``# tool: <16 numbers>`` (row-major 4x4) are read. Empty ``lower``/``upper``/``offset``
  cells take the defaults.
* **json** / **yaml**: a mapping with ``angle_unit`` (``"deg"`` or ``"rad"``, required),
  ``rows`` (a list of mappings with the columns above), and optional ``convention``
  (default ``standard``), ``name``, ``base``, ``tool`` (4x4 nested lists). The ``--json``
  output of ``ftpin dh`` / ``ftpin design from-jacobian`` is such a file.

The convention defaults to ``standard`` (the dissertation's). A file whose rows or header name
different conventions is refused.

Jacobian files
--------------
``.json`` (a nested list, or ``{"jacobian": [[...]]}``), ``.npy`` (a 2-D float array,
no pickles), ``.csv`` (numbers, one matrix row per line, ``#`` comments).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

import ftpin.limits as limits
from ftpin.dh import CONVENTIONS, DHTable
from ftpin.errors import DesignError, FtpinError
from ftpin.io.files import as_path, read_bytes, read_text, write_text_atomic
from ftpin.io.parsers import (
    check_lines,
    csv_rows,
    load_json,
    load_npy,
    load_yaml,
    number_cell,
    unwrap_member,
)
from ftpin.limits import limit_error

__all__ = [
    "JACOBIAN_SUFFIXES",
    "TABLE_SUFFIXES",
    "read_jacobian",
    "read_table",
    "table_from_dict",
    "table_to_csv",
    "table_to_dict",
    "write_table",
]

FloatArray = NDArray[np.float64]

TABLE_SUFFIXES: tuple[str, ...] = (".csv", ".json", ".yaml", ".yml")
"""File suffixes :func:`read_table` understands."""

JACOBIAN_SUFFIXES: tuple[str, ...] = (".json", ".npy", ".csv")
"""File suffixes :func:`read_jacobian` understands."""

_COLUMNS = ("alpha", "a", "theta", "d", "type", "offset", "mass", "lower", "upper", "convention")
_ANGLE_COLUMNS = ("alpha", "theta", "offset", "lower", "upper")


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool):
        raise DesignError(f"{where}: {value!r} is not a number")
    if isinstance(value, str) and len(value) > limits.MAX_NUMBER_CHARS:
        raise limit_error(f"a number in {where}", len(value), "MAX_NUMBER_CHARS", unit="characters")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise DesignError(f"{where}: {value!r} is not a number") from None
    if not math.isfinite(x):
        raise DesignError(f"{where}: {value!r} is not finite; give a finite number")
    return x


def _matrix44(value: Any, where: str) -> FloatArray:
    if isinstance(value, str):  # a csv comment: 16 numbers
        value = value.replace(",", " ").split()
    try:
        M = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise DesignError(f"{where}: must be a 4x4 matrix of numbers") from None
    if M.size == 16:
        M = M.reshape(4, 4)
    if M.shape != (4, 4):
        raise DesignError(f"{where}: must be a 4x4 matrix (16 numbers), got shape {M.shape}")
    return M


def _convention(values: Sequence[str], source: str, default: str = "standard") -> str:
    found = []
    for v in values:
        c = str(v).strip().lower()
        if not c:
            continue
        if c not in CONVENTIONS:
            raise DesignError(
                f"{source}: unknown DH convention {v!r}; valid: {', '.join(CONVENTIONS)}"
            )
        found.append(c)
    kinds = sorted(set(found))
    if len(kinds) > 1:
        raise DesignError(
            f"{source}: mixed DH conventions ({', '.join(kinds)}); a table is "
            f"written in one convention, convert the rows first"
        )
    return kinds[0] if kinds else default


def _build(
    rows: list[dict[str, Any]],
    meta: Mapping[str, Any],
    *,
    degrees_for: dict[str, bool],
    source: str,
    normalize_lengths: bool,
    where: str = "",
) -> DHTable:
    """The table of ``rows`` (column -> cell) and ``meta`` (``convention``, ``name``, ``base``,
    ``tool``; ``where`` prefixes their names in messages)."""
    cells = [meta.get("convention")] + [r.get("convention") for r in rows]
    convention = _convention([str(c or "") for c in cells], source)
    base, tool = (
        _matrix44(meta[k], f"{source}: {where}{k}") if meta.get(k) is not None else None
        for k in ("base", "tool")
    )
    name = meta.get("name")
    if not rows:
        raise DesignError(f"{source}: the DH table has no rows")
    n = _joint_count(len(rows), f"rows (joints) of the DH table {source}")
    for needed in ("alpha", "a", "theta", "d"):
        missing = [i + 1 for i, r in enumerate(rows) if r.get(needed) in (None, "")]
        if missing:
            raise DesignError(
                f"{source}: row {missing[0]} has no {needed!r}; every row needs alpha, a, theta, d"
            )
    types = ""
    for i, r in enumerate(rows):
        t = str(r.get("type") or "R").strip().upper()
        t = {"REVOLUTE": "R", "PRISMATIC": "P"}.get(t, t)
        if t not in ("R", "P"):
            raise DesignError(
                f"{source}: row {i + 1}: unknown joint type {r.get('type')!r}; "
                f"valid: R (revolute), P (prismatic)"
            )
        types += t
    k = math.pi / 180.0

    def col(name_: str, i: int, default: float | None = None) -> float | None:
        v = rows[i].get(name_)
        if v is None or (isinstance(v, str) and not v.strip()):
            return default
        x = _number(v, f"{source}: row {i + 1} {name_}")
        if degrees_for.get(name_, False) and (name_ in ("alpha", "theta") or types[i] == "R"):
            x *= k
        return x

    zero = ("alpha", "a", "theta", "d", "offset")  # -0.0 read as 0.0; row by row
    by_row = [{c: col(c, i, 0.0) or 0.0 for c in zero} for i in range(n)]
    vals: dict[str, Any] = {c: [row[c] for row in by_row] for c in zero}
    vals |= {c: [col(c, i, math.nan) for i in range(n)] for c in ("lower", "upper")}
    masses = [col("mass", i) for i in range(n)]
    if any(m is not None for m in masses) and any(m is None for m in masses):
        row = next(i + 1 for i, m in enumerate(masses) if m is None)
        raise DesignError(
            f"{source}: row {row} has no mass; give a mass for every link or "
            f"for none (then masses come from the geometry)"
        )
    vals |= {"mass": None if masses[0] is None else masses, "base": base, "tool": tool}
    if name:
        vals["name"] = name
    try:
        return DHTable(convention, **vals, joint_types=types, normalize_lengths=normalize_lengths)
    except DesignError as exc:
        raise DesignError(f"{source}: {exc}") from None


# ---------------------------------------------------------------------- dict form
def table_from_dict(
    data: Mapping[str, Any], *, source: str = "<dict>", normalize_lengths: bool = False
) -> DHTable:
    """Build a table from the json/yaml mapping (see the module docstring).

    Raises:
        DesignError: Missing ``angle_unit`` or ``rows``, bad values, mixed conventions.
    """
    if not isinstance(data, Mapping):
        raise DesignError(
            f"{source}: a DH table file holds a mapping with 'angle_unit' and "
            f"'rows', got {type(data).__name__}"
        )
    unit = data.get("angle_unit")
    if unit is None:
        raise DesignError(f'{source}: missing \'angle_unit\'; say "deg" or "rad" explicitly')
    unit_s = str(unit).strip().lower()
    if unit_s not in ("deg", "rad", "degree", "degrees", "radian", "radians"):
        raise DesignError(f'{source}: angle_unit {unit!r} is neither "deg" nor "rad"')
    degrees = unit_s.startswith("deg")
    rows = data.get("rows")
    if not isinstance(rows, list) or not all(isinstance(r, Mapping) for r in rows):
        raise DesignError(f"{source}: 'rows' must be a list of mappings with alpha, a, theta, d")
    for i, r in enumerate(rows):
        unknown = sorted(set(r) - set(_COLUMNS))
        if unknown:
            raise DesignError(
                f"{source}: row {i + 1}: unknown column {unknown[0]!r}; valid: "
                f"{', '.join(_COLUMNS)}"
            )
    return _build(
        [dict(r) for r in rows],
        data,
        degrees_for={c: degrees for c in _ANGLE_COLUMNS},
        source=source,
        normalize_lengths=normalize_lengths,
    )


def _check_table(table: object) -> None:
    if not isinstance(table, DHTable):
        raise DesignError(f"expected a DHTable, got {type(table).__name__}")


def table_to_dict(table: DHTable, *, angle_unit: str = "rad") -> dict[str, Any]:
    """The json/yaml mapping of a table (``angle_unit`` ``"rad"`` or ``"deg"``)."""
    _check_table(table)
    if angle_unit not in ("rad", "deg"):
        raise DesignError(f"angle_unit {angle_unit!r} is neither 'rad' nor 'deg'")
    return {
        "convention": table.convention,
        "angle_unit": angle_unit,
        "name": table.name,
        "rows": table.rows(degrees=angle_unit == "deg"),
        "base": [list(r) for r in table.base],
        "tool": [list(r) for r in table.tool],
    }


# ---------------------------------------------------------------------- csv
def _parse_csv(text: str, source: str, normalize_lengths: bool) -> DHTable:
    meta: dict[str, str] = {}
    body = []
    for line in check_lines(text, source):
        s = line.strip()
        if s.startswith("#"):
            key, sep, value = s[1:].partition(":")
            if sep and key.strip().lower() in ("convention", "name", "base", "tool"):
                meta[key.strip().lower()] = value.strip()
            continue
        if s:
            body.append(line)
    if not body:
        raise DesignError(
            f"{source}: no header row; a DH csv starts with the header "
            f"alpha,a,theta,d[,type,offset,mass,lower,upper]"
        )
    try:
        table_rows = list(csv.reader(io.StringIO("\n".join(body))))
    except csv.Error as exc:
        raise DesignError(f"{source}: not a valid CSV table ({exc})") from None
    header = [h.strip().lower() for h in table_rows[0]]
    columns: list[str] = []
    degrees_for: dict[str, bool] = {}
    for h in header:
        base_name, unit = (h[:-4], h[-3:]) if h.endswith(("_rad", "_deg")) else (h, None)
        if base_name not in _COLUMNS:
            raise DesignError(
                f"{source}: unknown column {h!r}; valid: {', '.join(_COLUMNS)} "
                f"(angles in degrees, or with a _rad suffix in radians)"
            )
        if unit is not None and base_name not in _ANGLE_COLUMNS:
            raise DesignError(
                f"{source}: column {h!r}: only angle columns "
                f"({', '.join(_ANGLE_COLUMNS)}) take a _rad/_deg suffix"
            )
        if base_name in columns:
            raise DesignError(f"{source}: column {base_name!r} appears twice")
        columns.append(base_name)
        if base_name in _ANGLE_COLUMNS:
            degrees_for[base_name] = unit != "rad"
    rows = []
    for k, values in enumerate(table_rows[1:]):
        if not any(v.strip() for v in values):
            continue
        if len(values) != len(columns):
            raise DesignError(
                f"{source}: data row {k + 1} has {len(values)} cells, the header {len(columns)}"
            )
        rows.append({c: v.strip() for c, v in zip(columns, values, strict=True)})
    return _build(
        rows,
        meta,
        degrees_for=degrees_for,
        source=source,
        normalize_lengths=normalize_lengths,
        where="# ",
    )


def table_to_csv(table: DHTable) -> str:
    """CSV text of a table (angles in degrees; convention, name, base and tool as comments)."""
    _check_table(table)
    out = io.StringIO()
    out.write(f"# convention: {table.convention}\n# name: {table.name}\n")
    for what, M in (("base", table.base_matrix), ("tool", table.tool_matrix)):
        if not np.array_equal(M, np.eye(4)):
            out.write(f"# {what}: " + " ".join(repr(float(x)) for x in M.ravel()) + "\n")
    cols = ["alpha", "a", "theta", "d", "type", "offset", "lower", "upper"]
    if table.mass is not None:
        cols.append("mass")
    w = csv.writer(out, lineterminator="\n")
    w.writerow(cols)
    for r in table.rows(degrees=True):
        w.writerow([r[c] if c == "type" else repr(float(r[c])) for c in cols])
    return out.getvalue()


# ---------------------------------------------------------------------- entry points
def read_table(path: str | os.PathLike[str], *, normalize_lengths: bool = False) -> DHTable:
    """Read a DH table file (``.csv``, ``.json``, ``.yaml``/``.yml``).

    Args:
        path: The file.
        normalize_lengths: Rewrite rows with a < 0 into the equivalent a >= 0 form.

    Raises:
        FtpinError: Missing/unreadable file or unknown suffix.
        DesignError: Malformed content (names the row and column at fault).
    """
    p, suffix = _path_and_suffix(path, "DH table", TABLE_SUFFIXES)
    text = read_text(p, "DH table", "MAX_TABLE_FILE_BYTES")
    if suffix == ".csv":
        return _parse_csv(text, str(p), normalize_lengths)
    if suffix == ".json":
        data = load_json(text, str(p), DesignError)
    else:
        data = load_yaml(text, str(p), DesignError)
    return table_from_dict(data, source=str(p), normalize_lengths=normalize_lengths)


def write_table(
    table: DHTable, path: str | os.PathLike[str], *, force: bool = False, angle_unit: str = "deg"
) -> Path:
    """Write a table as csv (degrees), json or yaml (``angle_unit``), atomically.

    Raises:
        OutputExistsError: ``path`` exists and ``force`` is false.
        FtpinError: Unknown suffix, or the folder is missing / not writable.
        DesignError: ``table`` is not a :class:`DHTable`.
    """
    p, suffix = _path_and_suffix(path, "DH table", TABLE_SUFFIXES)
    if suffix == ".csv":
        text = table_to_csv(table)
    elif suffix == ".json":
        text = json.dumps(table_to_dict(table, angle_unit=angle_unit), indent=1) + "\n"
    else:
        text = yaml.safe_dump(table_to_dict(table, angle_unit=angle_unit), sort_keys=False)
    return write_text_atomic(p, text, force=force)


def read_jacobian(path: str | os.PathLike[str]) -> FloatArray:
    """Read a design Jacobian: ``.json`` (nested list or ``{"jacobian": ...}``), ``.npy``,
    ``.csv``.

    Returns:
        (m, n) finite float array (its shape vs. the task is checked by the designer).

    Raises:
        FtpinError: Missing/unreadable file or unknown suffix.
        DesignError: Not a 2-D numeric matrix (ragged rows, text cells, ...) or an entry
            that is NaN or infinite (JSON ``NaN``/``Infinity``, csv ``nan``/``inf``).
    """
    p, suffix = _path_and_suffix(path, "Jacobian", JACOBIAN_SUFFIXES)
    source = str(p)
    if suffix == ".npy":
        J = load_npy(
            read_bytes(p, "Jacobian", "MAX_JACOBIAN_FILE_BYTES"), source, DesignError, "a Jacobian"
        )
    elif suffix == ".json":
        data = load_json(read_text(p, "Jacobian", "MAX_JACOBIAN_FILE_BYTES"), source, DesignError)
        J = _matrix(unwrap_member(data, "jacobian", "the matrix", source, DesignError), source)
    else:
        text = read_text(p, "Jacobian", "MAX_JACOBIAN_FILE_BYTES")
        rows = [
            [number_cell(c, f"{p}:{k}", _row_error(p, k, cells)) for c in cells]
            for k, cells in csv_rows(text, source, DesignError)
        ]
        J = _matrix(rows, source)
    if J.ndim != 2 or J.size == 0:
        raise DesignError(f"{p}: a Jacobian is a non-empty 2-D matrix, got shape {J.shape}")
    _joint_count(J.shape[1], f"columns (joints) of the Jacobian {p}")
    bad = np.argwhere(~np.isfinite(J))
    if bad.size:
        i, j = bad[0]
        raise DesignError(
            f"{p}: entry ({i + 1}, {j + 1}) is {J[i, j]}; a Jacobian's entries must be finite"
        )
    return J


def _joint_count(n: int, what: str) -> int:
    """``n``, refused over :data:`ftpin.limits.MAX_URDF_JOINTS` (``what``: the number of ...)."""
    if n > limits.MAX_URDF_JOINTS:
        raise limit_error(
            f"the number of {what}",
            n,
            "MAX_URDF_JOINTS",
            hint="an arm of more joints cannot be built (its URDF would be refused)",
        )
    return n


def _path_and_suffix(
    path: str | os.PathLike[str], what: str, suffixes: Sequence[str]
) -> tuple[Path, str]:
    """``path`` and its lower-case suffix, refusing a suffix not in ``suffixes``."""
    p = as_path(path, what)
    suffix = p.suffix.lower()
    if suffix not in suffixes:
        raise FtpinError(
            f"{p}: unknown {what} format {suffix or '(no suffix)'!r}; use {', '.join(suffixes)}"
        )
    return p, suffix


def _row_error(p: Path, k: int, cells: list[str]) -> Callable[[str], DesignError]:
    """The error for a csv row with a cell that is not a number (names the whole row)."""
    row = ",".join(cells)
    return lambda _message: DesignError(f"{p}:{k}: {row[:80]!r} is not a row of numbers")


def _matrix(data: Any, source: str) -> FloatArray:
    if not isinstance(data, list) or not data or not all(isinstance(r, list) for r in data):
        raise DesignError(f"{source}: a Jacobian is a list of rows (lists of numbers)")
    lengths = {len(r) for r in data}
    if len(lengths) != 1:
        raise DesignError(
            f"{source}: rows have different lengths ({sorted(lengths)}); a "
            f"Jacobian has one column per joint in every row"
        )
    for i, r in enumerate(data):
        for j, v in enumerate(r):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise DesignError(f"{source}: entry ({i + 1}, {j + 1}) = {v!r} is not a number")
    return np.array(data, dtype=float)
