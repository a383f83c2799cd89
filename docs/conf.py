"""Sphinx configuration of the ftpin documentation site.

Build it from the repository root (``pip install -e ".[docs]"`` first)::

    python -m sphinx -W --keep-going -b html -c docs . build/docs

The source folder is the repository root, so that the README, ``docs/*.md`` and the
tutorials in ``notebooks/`` keep the relative links they have on a code host; only the files
in ``include_patterns`` are read. Every tutorial (a jupytext percent-format ``.py`` file) is
executed at build time by myst-nb, and a failing cell fails the build. The build needs no
network: MathJax is served from the site itself (``sphinx-mathjax-offline``) and nothing is
fetched (no intersphinx). Why Sphinx and myst-nb: ``docs/index.md``.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from pathlib import Path
from types import ModuleType

from docutils import nodes
from docutils.statemachine import StringList
from sphinx import addnodes
from sphinx.application import Sphinx
from sphinx.pycode import ModuleAnalyzer
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util.docutils import SphinxDirective

import ftpin

project = "ftpin"
author = "ftpin developers"
copyright = "ftpin developers, BSD 3-Clause"
release = version = ftpin.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx-mathjax-offline",
]

root_doc = "docs/index"
include_patterns = [
    "README.md",
    "docs/*.md",
    "docs/api/*.md",
    "notebooks/README.md",
    "notebooks/[0-9][0-9]_*.py",
]
exclude_patterns = ["build", "dist", ".git", ".venv", "**/.ipynb_checkpoints"]
html_extra_path = ["_extra"]  # index.html at the site's root: a link to docs/index.html

# -- MyST: the markdown of README.md, docs/*.md and the tutorials' markdown cells
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_fence_as_directive = ["math"]  # ```math blocks (GitHub's display maths) are equations
myst_heading_anchors = 3  # "#section" links inside and between pages

# -- myst-nb: tutorials are executed on every build, in their own folder, with a long cell
# timeout (notebook 07's Panda workspace takes over a minute on two cores)
nb_custom_formats = {".py": ["jupytext.reads", {"fmt": "py:percent"}]}
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_execution_timeout = 900
nb_merge_streams = True

# -- autodoc: one page per public namespace (docs/api/, the ``public-names`` directive below)
autodoc_default_options = {"members": True, "undoc-members": True, "member-order": "bysource"}
autodoc_typehints = "signature"
autodoc_inherit_docstrings = False
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
napoleon_use_ivar = True  # "Attributes:" as fields: a dataclass field is documented once
# Names some modules import only for type checking (``if TYPE_CHECKING:``), so that their
# annotations evaluate and every type links to one documented object.
autodoc_type_aliases = {"Arm": "ftpin.Arm"}

html_theme = "alabaster"
html_title = f"ftpin {release}"
html_theme_options = {
    "description": "Fault tolerance of robot arms, on Pinocchio",
    "page_width": "1240px",  # the tutorials' code cells are 100 characters wide
    "body_max_width": "none",
}
html_show_sourcelink = False


# -- The API reference: every name of every public namespace's __all__, each object once
NAMESPACES = (
    "ftpin",
    "ftpin.indices",
    "ftpin.analysis",
    "ftpin.design",
    "ftpin.io",
    "ftpin.io.urdf",
    "ftpin.workspace",
    "ftpin.physics",
    "ftpin.motion",
    "ftpin.pink",
    "ftpin.viz",
)


def _owners() -> dict[int, str]:
    """The first namespace (in NAMESPACES order) exporting each class, function or module."""
    owner: dict[int, str] = {}
    for namespace in NAMESPACES:
        module = importlib.import_module(namespace)
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isclass(obj) or inspect.isroutine(obj) or inspect.ismodule(obj):
                owner.setdefault(id(obj), f"{namespace}.{name}")
    return owner


def _constant(namespace: str, name: str, value: object) -> list[str]:
    """A ``py:data`` entry for a constant, with the docstring it has where it is defined."""
    doc: list[str] = []
    for info in pkgutil.walk_packages(ftpin.__path__, prefix="ftpin."):
        if info.name == "ftpin.__main__":
            continue
        module = importlib.import_module(info.name)
        if getattr(module, name, None) is value:
            doc = ModuleAnalyzer.for_module(info.name).find_attr_docs().get(("", name), [])
            if doc:
                break
    text = repr(value)
    lines = [f".. py:data:: {name}", f"   :module: {namespace}"]
    if len(text) <= 80:
        lines.append(f"   :value: {text}")
    return [*lines, "", *(f"   {line}" for line in doc), ""]


class PublicNames(SphinxDirective):
    """``.. public-names:: ftpin.analysis``: the module's docstring and every name of its
    ``__all__``. A class or function that an earlier namespace exports too (``ftpin.Report``
    is ``ftpin.analysis.Report``), and a module under a second name (``ftpin.urdf``), gets a
    one-line entry pointing to where it is documented: no object is described twice."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        namespace = self.arguments[0]
        module = importlib.import_module(namespace)
        owner = _owners()
        entries: list[str] = []
        skip: list[str] = []
        for name in module.__all__:
            obj, here = getattr(module, name), f"{namespace}.{name}"
            home = owner.get(id(obj), here)
            if isinstance(obj, ModuleType):
                if obj.__name__ == here:
                    continue  # ftpin.design: its own page is its entry
                kind, text = "data", f"The subpackage :py:mod:`{obj.__name__}`."
            elif home != here:
                kind = "class" if inspect.isclass(obj) else "function"
                text = f"The same object as :py:{'class' if kind == 'class' else 'func'}:`{home}`."
            elif not (inspect.isclass(obj) or inspect.isroutine(obj)):
                entries += _constant(namespace, name, obj)  # autodoc skips imported constants
                skip.append(name)
                continue
            else:
                continue
            skip.append(name)
            entries += [f".. py:{kind}:: {name}", f"   :module: {namespace}", "", f"   {text}", ""]
        rst = [f".. automodule:: {namespace}"]
        if skip:
            rst.append(f"   :exclude-members: {', '.join(skip)}")
        body = nodes.container()
        self.state.nested_parse(StringList([*rst, "", *entries]), self.content_offset, body)
        return list(body.children)


class SourceFolderLinks(SphinxPostTransform):
    """A markdown link to a folder of the repository (the README's ``examples/``) is a link on
    a code host, but the site holds only the documents: there it becomes the link's text."""

    default_priority = 8  # before myst-parser's reference resolver (9)

    def run(self, **kwargs: object) -> None:
        for node in list(self.document.findall(addnodes.pending_xref)):
            target = node.get("reftarget", "")
            if node.get("reftype") == "myst" and target.endswith("/"):
                if (Path(self.env.srcdir) / target).is_dir():
                    node.replace_self(node.children)


def setup(app: Sphinx) -> dict[str, bool]:
    app.add_directive("public-names", PublicNames)
    app.add_post_transform(SourceFolderLinks)
    return {"parallel_read_safe": True}
