"""The tutorials' sources are clean, lintable text with the structure the site relies on.

Structural checks only (the tutorials' own cells assert the numbers they teach, and
``tests/test_docs.py`` executes every one while building the site): one jupytext
percent-format ``.py`` source per tutorial and no ``.ipynb`` in git (so no outputs can be
committed), a checks cell and an exercises section whose hidden solutions assert,
the shared helpers imported from ``notebooks/planar.py`` rather than copied, no reads of
``../shared`` or ``tests/data``, no overwriting of files and only temporary folders that
are deleted.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import jupytext
import pytest
from _references import PRIVATE_REFERENCE, private_references

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = ROOT / "notebooks"
PATHS = sorted(NOTEBOOKS.glob("[0-9][0-9]_*.py"))
WITH_EXERCISES = PATHS  # every tutorial ends with exercises
HELPERS = ("planar_urdf", "joint_points", "ellipse", "draw_arm")


def _cells(path: Path) -> list[tuple[str, str, dict]]:
    """(cell type, source, metadata) of each cell of a percent-format source."""
    nb = jupytext.read(path, fmt="py:percent")
    return [(c.cell_type, c.source, dict(c.metadata)) for c in nb.cells]


def _asserts(source: str) -> int:
    return len(re.findall(r"^\s*assert\b", source, re.M))


def test_there_are_tutorials() -> None:
    """Numbered 01, 02, ... without repeats (a number may be missing while its tutorial is
    being written), each listed in the tutorials' README; the site's toctree takes every
    ``NN_*.py`` by a glob."""
    assert len(PATHS) >= 9, f"expected the tutorial sources in {NOTEBOOKS}"
    numbers = [int(p.name[:2]) for p in PATHS]
    assert numbers[0] == 1 and len(set(numbers)) == len(numbers), numbers
    readme = (NOTEBOOKS / "README.md").read_text(encoding="utf-8")
    unlisted = [p.name for p in PATHS if f"`{p.name}`" not in readme]
    assert unlisted == [], f"notebooks/README.md does not list {unlisted}"
    index = (ROOT / "docs" / "index.md").read_text(encoding="utf-8")
    assert "/notebooks/[0-9][0-9]_*" in index


def test_no_notebook_files_in_git() -> None:
    listed = subprocess.run(
        ["git", "ls-files", "notebooks"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    assert listed, "git lists no file under notebooks/"
    binary = [f for f in listed if f.endswith((".ipynb", ".png"))]
    assert binary == [], "commit tutorial sources (.py), never notebooks or their outputs"


@pytest.mark.parametrize("path", PATHS, ids=lambda p: p.name)
def test_source_is_a_percent_notebook_with_a_checks_cell(path: Path) -> None:
    cells = _cells(path)
    kinds = [kind for kind, _, _ in cells]
    assert kinds[0] == "markdown" and cells[0][1].startswith("# "), "a title cell first"
    assert kinds.count("code") >= 4 and kinds.count("markdown") >= 4
    code = [src for kind, src, _ in cells if kind == "code"]
    checks = [src for src in code if "all checks passed" in src]
    assert len(checks) == 1 and _asserts(checks[0]) >= 3, "one checks cell that asserts"
    assert _asserts(code[-1]) >= 3, f"{path.name}: the last code cell must assert"


@pytest.mark.parametrize("path", WITH_EXERCISES, ids=lambda p: p.name)
def test_exercises_end_the_tutorial_with_hidden_asserted_solutions(path: Path) -> None:
    cells = _cells(path)
    heads = [i for i, (kind, src, _) in enumerate(cells) if src.startswith("## Exercises")]
    assert len(heads) == 1, f"{path.name}: one '## Exercises' section"
    k = heads[0]
    questions = re.findall(r"^\d+\. \*\*", cells[k][1], re.M)
    assert len(questions) >= 2, f"{path.name}: at least two exercises"
    assert cells[k + 1][1].startswith("### Solutions")
    rest = cells[k + 2 :]
    assert rest and all(kind == "code" for kind, _, _ in rest), "solutions end the tutorial"
    for _, _, meta in rest:
        assert "hide-cell" in meta.get("tags", []), "solutions are collapsed on the site"
        assert meta.get("jupyter", {}).get("source_hidden") is True, "... and in Jupyter"
    assert sum(_asserts(src) for _, src, _ in rest) >= len(questions), "every answer asserted"


@pytest.mark.parametrize("path", PATHS, ids=lambda p: p.name)
def test_helpers_are_imported_and_nothing_is_overwritten(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    copies = [h for h in HELPERS if re.search(rf"^def {h}\(", text, re.M)]
    assert copies == [], f"{path.name} defines {copies}: import them from notebooks/planar.py"
    assert "force=True" not in text, f"{path.name} overwrites files"
    assert "mkdtemp" not in text, f"{path.name}: use tempfile.TemporaryDirectory (cleaned)"
    for forbidden in ("../shared", "/work/shared", "tests/data", "dissertation_figures.json"):
        assert forbidden not in text, f"{path.name} reads {forbidden!r}"


def test_helpers_module_defines_the_helpers() -> None:
    text = (NOTEBOOKS / "planar.py").read_text(encoding="utf-8")
    for h in HELPERS:
        assert re.search(rf"^def {h}\(", text, re.M), h
    users = [p.name for p in PATHS if re.search(r"^from planar import", p.read_text(), re.M)]
    assert {"01_measures.py", "02_locked_vs_free.py"} <= set(users)


def test_private_reference_pattern() -> None:
    for bad in ("SPEC §3", "the seed's (4.10)", "seed Table 5.1", "The seed says"):
        assert PRIVATE_REFERENCE.search(bad), bad
    for ok in ("seed=0", "the random seed", "--seed 3", "seeded starts", "docs/theory.md §3"):
        assert not PRIVATE_REFERENCE.search(ok), ok


@pytest.mark.parametrize(
    "path", [*PATHS, NOTEBOOKS / "README.md", NOTEBOOKS / "planar.py"], ids=lambda p: p.name
)
def test_no_private_references(path: Path) -> None:
    hits = private_references(path)
    assert hits == [], "cite docs/theory.md or the dissertation:\n" + "\n".join(hits)
