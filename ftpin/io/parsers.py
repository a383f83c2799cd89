"""Bounded parsing of the data formats ftpin reads: JSON, YAML, CSV/text rows and ``.npy``.

Every parser refuses an input over a limit of :mod:`ftpin.limits` before the work that the
limit guards starts, with a :class:`ftpin.limits.LimitError`:

* JSON and YAML nested deeper than :data:`~ftpin.limits.MAX_NESTING_DEPTH` (Python's parsers
  would raise ``RecursionError``), found by a linear scan before parsing;
* a number of more than :data:`~ftpin.limits.MAX_NUMBER_CHARS` characters (Python refuses
  integers of over 4 300 digits with a ``ValueError``);
* a CSV or text line of more than :data:`~ftpin.limits.MAX_CSV_LINE_CHARS` characters (the csv
  module raises ``_csv.Error`` on a field of over 131 072);
* a ``.npy`` header of more than :data:`~ftpin.limits.MAX_NPY_HEADER_BYTES`;
* a YAML document standing for more than :data:`~ftpin.limits.MAX_DOCUMENT_VALUES` values once
  its aliases are expanded ("billion laughs").

Other malformed input raises the caller's error class (``error``), with the source and, where
known, the line, on one line.
"""

from __future__ import annotations

import csv
import io
import json
import re
from collections.abc import Callable, Iterator, Mapping
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

import ftpin.limits as limits
from ftpin.errors import FtpinError
from ftpin.io.files import one_line
from ftpin.limits import LimitError, limit_error

__all__ = [
    "check_lines",
    "csv_rows",
    "load_json",
    "load_npy",
    "load_yaml",
    "number_cell",
    "unwrap_member",
]

ErrorFactory = Callable[[str], FtpinError]

_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)
_NPY_MAGIC = b"\x93NUMPY"
_YAML_NUMBER_TAGS = frozenset({"tag:yaml.org,2002:int", "tag:yaml.org,2002:float"})


def _depth_error(source: str, depth: int) -> FtpinError:
    return limit_error(
        f"the nesting depth of {source}",
        depth,
        "MAX_NESTING_DEPTH",
        hint="ftpin's files nest 3 deep; flatten the document",
    )


def _number_error(source: str, text: str, line: int | None = None) -> FtpinError:
    where = f"{source}:{line}" if line is not None else source
    return limit_error(
        f"a number in {where} ({one_line(text, 40)})",
        len(text),
        "MAX_NUMBER_CHARS",
        unit="characters",
        hint="a float64 needs at most 24 characters",
    )


def _json_depth(text: str) -> int:
    """Deepest nesting of ``[``/``{`` in JSON text, outside strings (linear time)."""
    stripped = _JSON_STRING.sub('""', text).encode("utf-8", "replace")
    if not stripped:
        return 0
    b = np.frombuffer(stripped, dtype=np.uint8)
    step = np.isin(b, (ord("["), ord("{"))).astype(np.int64) - np.isin(
        b, (ord("]"), ord("}"))
    ).astype(np.int64)
    return int(np.max(np.cumsum(step), initial=0))


def load_json(text: str, source: str, error: ErrorFactory) -> Any:
    """Parse JSON text, bounded in nesting depth and number length.

    ``NaN``/``Infinity`` are parsed (as Python's ``json`` does) and left to the caller's
    finiteness checks, which name the entry.

    Raises:
        LimitError: Nested deeper than ``MAX_NESTING_DEPTH`` or a number longer than
            ``MAX_NUMBER_CHARS``.
        FtpinError: (from ``error``) Not valid JSON, naming the line, or an object with a
            key twice (Python's ``json`` keeps the last silently).
    """
    depth = _json_depth(text)
    if depth > limits.MAX_NESTING_DEPTH:
        raise _depth_error(source, depth)

    def bounded(convert: Callable[[str], Any]) -> Callable[[str], Any]:
        def parse(s: str) -> Any:
            if len(s) > limits.MAX_NUMBER_CHARS:
                raise _number_error(source, s)
            return convert(s)

        return parse

    def unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        seen: dict[str, Any] = {}
        for key, value in pairs:
            if key in seen:
                raise error(
                    f"{source}: key {key!r} appears twice in one JSON object; give each key once"
                )
            seen[key] = value
        return seen

    try:
        return json.loads(
            text, parse_int=bounded(int), parse_float=bounded(float), object_pairs_hook=unique_keys
        )
    except json.JSONDecodeError as exc:
        raise error(f"{source}:{exc.lineno}: not valid JSON ({exc.msg})") from None
    except RecursionError:  # the depth scan makes this unreachable; kept as a guard
        raise _depth_error(source, depth) from None


def unwrap_member(data: Any, key: str, what: str, source: str, error: ErrorFactory) -> Any:
    """``data[key]`` when parsed JSON ``data`` is an object, else ``data`` itself: the files
    that hold a bare list may also wrap it as ``{key: ...}``.

    Raises:
        FtpinError: (from ``error``) An object without ``key``, naming the keys it has.
    """
    if not isinstance(data, Mapping):
        return data
    if key not in data:
        raise error(
            f"{source}: a JSON object must hold {what} under {key!r} "
            f"(found keys: {one_line(', '.join(map(str, data)), 80) or 'none'})"
        )
    return data[key]


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a mapping that holds a scalar key twice."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag.endswith(":merge"):
                continue
            key = self.construct_object(key_node, deep=deep)  # type: ignore[no-untyped-call]
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} appears twice in one mapping", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep)  # type: ignore[no-any-return]


def load_yaml(
    text: str,
    source: str,
    error: ErrorFactory,
    tags: Mapping[str, Callable[[str], Any]] | None = None,
) -> Any:
    """Parse YAML text (safe loader), bounded in nesting depth and number length.

    The event stream is scanned first (PyYAML's parser is iterative, its composer recursive),
    so a deep document is refused before it is composed. ``tags`` maps local tags (e.g.
    ``"!degrees"``) to a function of the scalar's text.

    Raises:
        LimitError: Nested deeper than ``MAX_NESTING_DEPTH`` or a number longer than
            ``MAX_NUMBER_CHARS``.
        FtpinError: (from ``error``) Not valid YAML, naming the line, or a mapping with a
            key twice (PyYAML keeps the last silently).
    """
    resolver = yaml.resolver.Resolver()
    try:
        depth = 0
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                if depth > limits.MAX_NESTING_DEPTH:
                    raise _depth_error(source, depth)
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
            elif (
                isinstance(event, yaml.ScalarEvent)
                and len(event.value) > limits.MAX_NUMBER_CHARS
                and event.style is None
                and resolver.resolve(yaml.ScalarNode, event.value, (True, False))
                in _YAML_NUMBER_TAGS
            ):
                mark = event.start_mark
                raise _number_error(source, event.value, mark.line + 1 if mark else None)
        loader: Any = _UniqueKeyLoader
        if tags:
            loader = type("_TaggedLoader", (_UniqueKeyLoader,), {})
            for tag, make in tags.items():
                loader.add_constructor(tag, lambda ld, node, f=make: f(ld.construct_scalar(node)))
        data = yaml.load(text, Loader=loader)  # a SafeLoader: no Python tags
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        problem = one_line(str(getattr(exc, "problem", None) or exc))
        raise error(f"{source}{where}: not valid YAML ({problem})") from None
    except RecursionError:  # the event scan makes this unreachable; kept as a guard
        raise _depth_error(source, limits.MAX_NESTING_DEPTH + 1) from None
    _check_expanded_size(data, source)
    return data


def _check_expanded_size(data: Any, source: str) -> None:
    """Refuse a document whose values, aliases expanded, exceed ``MAX_DOCUMENT_VALUES``.

    PyYAML shares an aliased node instead of copying it, so a small document can stand for
    10^9 values that any later walk (``str()``, a row loop) would visit; the walk here stops
    at the limit, so it is bounded too.
    """
    budget = limits.MAX_DOCUMENT_VALUES
    stack = [data]
    count = 0
    while stack:
        value = stack.pop()
        count += 1
        if count > budget:
            raise LimitError(
                f"{source} holds more than {budget} values once its YAML aliases are expanded, "
                "over the limit of ftpin.limits.MAX_DOCUMENT_VALUES; remove the nested YAML "
                "anchors and aliases (&name / *name)",
                limit="MAX_DOCUMENT_VALUES",
                value=count,
                bound=budget,
            )
        if isinstance(value, dict):
            stack.extend(value.keys())
            stack.extend(value.values())
        elif isinstance(value, (list, tuple)):
            stack.extend(value)


def check_lines(text: str, source: str) -> list[str]:
    """The lines of a CSV or text document, each at most ``MAX_CSV_LINE_CHARS`` long.

    Raises:
        LimitError: A longer line (named by its number).
    """
    lines = text.splitlines()
    for lineno, line in enumerate(lines, start=1):
        if len(line) > limits.MAX_CSV_LINE_CHARS:
            raise limit_error(
                f"line {lineno} of {source}",
                len(line),
                "MAX_CSV_LINE_CHARS",
                unit="characters",
                hint="a row of numbers is a few hundred characters",
            )
    return lines


def csv_rows(text: str, source: str, error: ErrorFactory) -> Iterator[tuple[int, list[str]]]:
    """``(line number, cells)`` of each CSV line that is not blank and not a ``#`` comment.

    Raises:
        LimitError: A line longer than ``MAX_CSV_LINE_CHARS``.
        FtpinError: (from ``error``) A line the csv module cannot split (e.g. an open quote).
    """
    for lineno, line in enumerate(check_lines(text, source), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        try:
            cells = next(csv.reader([s], strict=True))
        except csv.Error as exc:
            raise error(f"{source}:{lineno}: not a CSV row ({one_line(str(exc))})") from None
        yield lineno, cells


def number_cell(text: str, where: str, error: ErrorFactory) -> float:
    """A float from one CSV/text cell (``nan``/``inf`` are returned, for the caller to name).

    Raises:
        LimitError: The cell is longer than ``MAX_NUMBER_CHARS``.
        FtpinError: (from ``error``) The cell is not a number.
    """
    cell = text.strip()
    if len(cell) > limits.MAX_NUMBER_CHARS:
        raise _number_error(where, cell)
    try:
        return float(cell)
    except ValueError:
        raise error(f"{where}: {one_line(cell, 60)!r} is not a number") from None


def load_npy(
    data: bytes, source: str, error: ErrorFactory, what: str = "the array"
) -> NDArray[np.float64]:
    """A real float array from the bytes of a ``.npy`` file (no pickles).

    Args:
        data: The file's bytes.
        source: The file, for messages.
        error: Builds the error for a malformed file from its message.
        what: What the array is, for messages (``"a Jacobian"``).

    Raises:
        LimitError: The header is longer than ``MAX_NPY_HEADER_BYTES``.
        FtpinError: (from ``error``) Not a ``.npy`` file, or an array of strings, booleans,
            objects, records or complex numbers (whose imaginary part would be dropped).
    """
    if len(data) < 10 or not data.startswith(_NPY_MAGIC):
        raise error(f"{source}: not a .npy file (no \\x93NUMPY magic string at the start)")
    width = {1: 2, 2: 4, 3: 4}.get(data[6], 0)  # bytes of the header length, by version
    if not width or len(data) < 8 + width:
        raise error(f"{source}: unsupported .npy format version {data[6]}")
    header_len = int.from_bytes(data[8 : 8 + width], "little")
    if header_len > limits.MAX_NPY_HEADER_BYTES:
        raise limit_error(
            f"the .npy header of {source}",
            header_len,
            "MAX_NPY_HEADER_BYTES",
            unit="bytes",
            hint="a header written by numpy.save is about 128 bytes",
        )
    try:
        raw = np.load(
            io.BytesIO(data),
            allow_pickle=False,
            max_header_size=max(limits.MAX_NPY_HEADER_BYTES, 10_000),
        )
    except (ValueError, OSError, EOFError, SyntaxError) as exc:
        raise error(f"{source}: not a numeric .npy array ({one_line(str(exc), 200)})") from None
    if not isinstance(raw, np.ndarray):
        raise error(f"{source}: not a single .npy array")
    kind = raw.dtype.kind
    if kind == "c":
        raise error(
            f"{source}: the array has dtype {raw.dtype}; {what} is real (the imaginary part "
            "would be dropped): give an array of real numbers"
        )
    if kind not in "iuf":
        raise error(
            f"{source}: the array has dtype {raw.dtype}; {what} is real (give an array of "
            "float or int numbers)"
        )
    return np.asarray(raw, dtype=np.float64)
