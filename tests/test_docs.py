"""The documentation site builds offline with warnings as errors, and shows what it must.

One build, with the command of ``docs/index.md`` into a temporary folder, executes every
tutorial (a failing cell fails the build). The checks then read the built pages: every
tutorial page shows each figure its source draws and collapses its solutions, every public
name has an entry in the API reference, the display equations of ``docs/theory.md`` are
typeset, no page loads anything from the network, and the build wrote nothing into the
source tree. Everything happens in one test so that ``pytest -n 2`` builds the site once.
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import posixpath
import re
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import jupytext
from _references import private_references
from sphinx.util.inventory import InventoryFile

import ftpin

ROOT = Path(__file__).resolve().parent.parent
TUTORIALS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.py"))


def public_namespaces() -> set[str]:
    """ftpin, the modules ftpin.__all__ names (ftpin.indices, ftpin.urdf = ftpin.io.urdf, ...)
    and every subpackage but the command line's."""
    found = {"ftpin"}
    for name in ftpin.__all__:
        obj = getattr(ftpin, name)
        if isinstance(obj, ModuleType):
            found.add(obj.__name__)
    for info in pkgutil.walk_packages(ftpin.__path__, prefix="ftpin."):
        if info.ispkg and not info.name.startswith("ftpin.cli"):
            found.add(info.name)
    found.add("ftpin.pink")  # the optional IK task: a module of its own, not in ftpin.__all__
    return found


BUILD_TIMEOUT = 3000  # [s]: the tutorials take a few minutes on two busy cores

FIGURE_CALL = re.compile(r"\bplt\.show\(\)|\bdisplay\(Image\(")
PNG_IMAGE = re.compile(r"<img\b[^>]*\bsrc=\"[^\"]+\.png\"")
EXTERNAL = re.compile(r"<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)=\"(?:https?:)?//")


def figure_calls(source: str) -> int:
    """Figures a tutorial source draws: ``plt.show()`` and ``display(Image(...))`` calls in
    its code cells (each call shows one PNG)."""
    nb = jupytext.reads(source, fmt="py:percent")
    return sum(len(FIGURE_CALL.findall(c.source)) for c in nb.cells if c.cell_type == "code")


def png_images(page: str) -> int:
    """PNG ``<img>`` elements of a built HTML page."""
    return len(PNG_IMAGE.findall(page))


def _snapshot(*folders: str) -> dict[str, tuple[int, int]]:
    """(mtime, size) of every file under the folders of the repository, by path."""
    return {
        str(p.relative_to(ROOT)): (p.stat().st_mtime_ns, p.stat().st_size)
        for folder in folders
        for p in (ROOT / folder).rglob("*")
        if p.is_file() and "__pycache__" not in p.parts
    }


def test_figure_calls_of_a_known_source() -> None:
    source = (
        "# %% [markdown]\n# plt.show() in prose is no figure\n\n"
        "# %%\nplt.plot([1, 2])\nplt.show()\n\n"
        "# %%\nfor k in range(3):\n    pass\nplt.show()\ndisplay(Image(filename=p))\n"
    )
    assert figure_calls(source) == 3


def test_png_images_of_a_known_page() -> None:
    page = '<p><img alt="a" src="../_images/x.png" /><img src="y.svg"/><img src="z.png"></p>'
    assert png_images(page) == 2
    assert EXTERNAL.search('<script src="https://cdn.example/m.js">')
    assert EXTERNAL.search('<link rel="stylesheet" href="//cdn.example/a.css">')
    assert not EXTERNAL.search('<script src="../_static/mathjax/tex-chtml.js">')
    assert not EXTERNAL.search('<a href="https://example.org">a link</a>')


def test_docs_sources_cite_no_private_notes() -> None:
    paths = [ROOT / "docs" / "index.md", ROOT / "docs" / "conf.py"]
    paths += sorted((ROOT / "docs" / "api").glob("*.md"))
    hits = [hit for p in paths for hit in private_references(p)]
    assert hits == [], "cite docs/theory.md or the dissertation:\n" + "\n".join(hits)


def test_site_builds_and_shows_every_tutorial_and_public_name(tmp_path: Path) -> None:
    out = tmp_path / "site"
    before = _snapshot("notebooks", "docs")
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}  # the kernels draw inline
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    temp = tmp_path / "temp"  # the kernels' temporary folders: the tutorials must delete theirs
    temp.mkdir()
    env["TMPDIR"] = str(temp)
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html"]
    r = subprocess.run(
        [*cmd, "-c", "docs", ".", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=BUILD_TIMEOUT,
        check=False,
    )
    warnings = [  # the kernels' own notice about their TCP transport is not the build's
        line
        for line in r.stderr.splitlines()
        if ("WARNING" in line or "ERROR" in line) and "[IPKernelApp]" not in line
    ]
    assert r.returncode == 0, "the docs build failed:\n" + "\n".join(warnings or [r.stderr[-4000:]])

    # every tutorial: executed, each figure shown, solutions collapsed, no error output
    for src in TUTORIALS:
        page = (out / "notebooks" / f"{src.stem}.html").read_text(encoding="utf-8")
        want = figure_calls(src.read_text(encoding="utf-8"))
        assert want >= 2 and png_images(page) == want, (src.name, png_images(page), want)
        assert "all checks passed" in page, f"{src.name}: the checks cell's output is missing"
        assert "Traceback" not in page and 'class="output error' not in page, src.name
        if "## Exercises" in src.read_text(encoding="utf-8"):
            assert re.search(r"<details[^>]*hide", page), f"{src.name}: solutions not collapsed"
    left = sorted(p.name for p in temp.iterdir() if p.name.startswith("ftpin_nb"))
    assert left == [], f"the tutorials left their temporary folders {left}"

    # every public name has an entry in the API reference
    with (out / "objects.inv").open("rb") as f:
        inventory = InventoryFile.load(f, "", posixpath.join)
    documented = {
        name for kind, entries in inventory.items() if kind.startswith("py:") for name in entries
    }
    namespaces = public_namespaces()
    assert {"ftpin.analysis", "ftpin.io.urdf", "ftpin.indices", "ftpin.pink"} <= namespaces
    for namespace in sorted(namespaces):
        assert (out / "docs" / "api" / f"{namespace}.html").is_file(), namespace
        names = importlib.import_module(namespace).__all__
        missing = [n for n in names if f"{namespace}.{n}" not in documented]
        assert missing == [], f"{namespace}: no API entry for {missing}"

    # the README, the architecture and the theory with its display equations typeset
    assert (out / "README.html").is_file() and (out / "docs" / "architecture.html").is_file()
    theory = (out / "docs" / "theory.html").read_text(encoding="utf-8")
    fences = (ROOT / "docs" / "theory.md").read_text(encoding="utf-8").count("```math")
    assert fences >= 10 and theory.count('<div class="math') == fences
    assert (out / "_static" / "mathjax" / "tex-chtml.js").is_file()  # MathJax served locally

    # offline: no page loads a script, style sheet, image or frame from the network
    for page in out.rglob("*.html"):
        hit = EXTERNAL.search(page.read_text(encoding="utf-8"))
        assert hit is None, f"{page.relative_to(out)} loads {hit.group(0) if hit else ''}"

    # and the build (with the tutorials it ran) wrote nothing into the source tree
    after = _snapshot("notebooks", "docs")
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert changed == [], f"the build wrote or changed {changed} in notebooks/ or docs/"
