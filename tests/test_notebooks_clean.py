"""The tutorial notebooks are committed clean and in sync with their builder.

Structural checks only (the notebooks' own final cells assert the numbers they teach, and
``pytest --nbmake notebooks`` executes them): no outputs or execution counts in git, a final
cell that asserts, no reads of ``../shared`` or ``tests/data``, and each ``.ipynb`` equal to what
``notebooks/_build.py`` writes, so that an edit made in only one of the two places fails here.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest
from _references import PRIVATE_REFERENCE, private_references

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
PATHS = sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))


def _load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def test_there_are_notebooks() -> None:
    assert len(PATHS) >= 2, f"expected the tutorial notebooks in {NOTEBOOKS}"


@pytest.mark.parametrize("path", PATHS, ids=lambda p: p.name)
def test_outputs_stripped(path: Path) -> None:
    nb = _load(path)
    for k, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            assert cell.get("outputs") == [], f"{path.name} cell {k} has outputs"
            assert cell.get("execution_count") is None, f"{path.name} cell {k} has a count"


@pytest.mark.parametrize("path", PATHS, ids=lambda p: p.name)
def test_final_cell_asserts_and_no_shared_reads(path: Path) -> None:
    nb = _load(path)
    code = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    assert code, f"{path.name} has no code"
    assert code[-1].count("assert ") >= 3, f"{path.name}: the last code cell must assert"
    text = "\n".join(code)
    for forbidden in ("../shared", "/work/shared", "tests/data", "dissertation_figures.json"):
        assert forbidden not in text, f"{path.name} reads {forbidden!r}"


def test_notebooks_match_builder(tmp_path: Path) -> None:
    pytest.importorskip("nbformat")
    spec = importlib.util.spec_from_file_location("_nb_build", NOTEBOOKS / "_build.py")
    assert spec is not None and spec.loader is not None
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    written = builder.build(out_dir=tmp_path)
    assert sorted(p.name for p in written) == sorted(p.name for p in PATHS)
    for p in written:
        assert _load(p) == _load(NOTEBOOKS / p.name), f"{p.name} differs from _build.py"


def test_private_reference_pattern() -> None:
    for bad in ("SPEC §3", "the seed's (4.10)", "seed Table 5.1", "The seed says"):
        assert PRIVATE_REFERENCE.search(bad), bad
    for ok in ("seed=0", "the random seed", "--seed 3", "seeded starts", "docs/theory.md §3"):
        assert not PRIVATE_REFERENCE.search(ok), ok


@pytest.mark.parametrize(
    "path", [*PATHS, NOTEBOOKS / "README.md", NOTEBOOKS / "_build.py"], ids=lambda p: p.name
)
def test_no_private_references(path: Path) -> None:
    hits = private_references(path)
    assert hits == [], "cite docs/theory.md or the dissertation:\n" + "\n".join(hits)
