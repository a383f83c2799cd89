"""The package's shape, as ``docs/architecture.md`` states it, checked by an AST walk of ``ftpin/``.

Every ``import`` statement counts, wherever it stands (module level, inside a function, under
``if TYPE_CHECKING:``): an import hidden in a function is still a dependency and still closes
a cycle when it runs. The tests check:

* no import cycle between modules;
* imports go one way through the layers (a module imports its own unit or lower layers,
  never a higher layer; sibling units of one layer may import each other one way only);
* no module imports another module's ``_private`` name (nor reaches for ``mod._name`` on an
  imported module, nor imports a ``_private`` module of another package);
* the CLI imports only public entry points (packages: ``ftpin``, ``ftpin.<name>``, their public
  subpackages), never the modules inside them;
* every module has an explicit ``__all__`` and every name in it resolves.
"""

from __future__ import annotations

import ast
import importlib
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "ftpin"

# The layers, lowest first (docs/architecture.md). A unit is a top-level module of ftpin or a
# subpackage with everything in it; "ftpin" is the package's own __init__.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors",),
    (
        "kernel",
        "indices",
        "tasks",
        "robots",
        "dh",
        "checks",
        "execution",
        "limits",
        "progress",
    ),
    ("io",),
    ("arm", "arm_description", "held_joints", "mimic", "serial_chain"),
    ("design", "analysis", "workspace", "physics", "motion"),
    ("viz", "pink"),
    ("ftpin",),
    ("cli",),
    ("__main__",),
)
LAYER_OF = {unit: i for i, units in enumerate(LAYERS) for unit in units}


@dataclass(frozen=True)
class Import:
    """One imported name: ``target`` is the ftpin module it lands in, ``name`` the name taken
    from it (``None`` for ``import x.y``), ``line`` where it stands in ``source``."""

    source: str
    target: str
    name: str | None
    line: int


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _sources() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}


MODULES = _sources()


def _is_package(module: str) -> bool:
    return MODULES[module].name == "__init__.py"


def _unit(module: str) -> str:
    parts = module.split(".")
    return "ftpin" if len(parts) == 1 else parts[1]


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not _is_package(module):
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _ftpin_module(dotted: str) -> str | None:
    """The longest prefix of ``dotted`` that is an ftpin module, or None outside ftpin."""
    parts = dotted.split(".")
    for k in range(len(parts), 0, -1):
        cand = ".".join(parts[:k])
        if cand in MODULES:
            return cand
    return None


def _imports(module: str, tree: ast.AST) -> Iterator[Import]:
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                target = _ftpin_module(alias.name)
                if target is not None:
                    yield Import(module, target, None, node.lineno)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, node)
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                if sub in MODULES:  # from pkg import submodule
                    yield Import(module, sub, None, node.lineno)
                else:
                    target = _ftpin_module(base)
                    if target is not None:
                        yield Import(module, target, alias.name, node.lineno)


_TREES = {m: ast.parse(p.read_text(encoding="utf-8"), str(p)) for m, p in MODULES.items()}
IMPORTS = [imp for m, tree in _TREES.items() for imp in _imports(m, tree)]


def _where(imp: Import) -> str:
    return f"{MODULES[imp.source].relative_to(ROOT)}:{imp.line}"


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def test_every_unit_has_a_layer_and_is_documented() -> None:
    units = {_unit(m) for m in MODULES}
    unplaced = units - set(LAYER_OF)
    assert unplaced == set(), f"place {sorted(unplaced)} in LAYERS and in docs/architecture.md"
    doc = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    missing = [u for u in LAYER_OF if f"`{u}`" not in doc and f"`ftpin/{u}" not in doc]
    assert missing == [], f"docs/architecture.md does not name these layers' units: {missing}"


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), and self-loops."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in edges.get(v, ()):
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_cycle_finder_finds_cycles() -> None:
    # the finder itself, on a graph with a known answer
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a", "d"}, "e": {"f"}}
    assert sorted(_cycles(g)) == [["a", "b", "c"], ["d"]]


def test_no_import_cycles() -> None:
    edges: dict[str, set[str]] = {}
    for imp in IMPORTS:
        if imp.target != imp.source:
            edges.setdefault(imp.source, set()).add(imp.target)
    cycles = _cycles(edges)
    detail = []
    for comp in cycles:
        members = set(comp)
        legs = [
            f"{imp.source} -> {imp.target} ({_where(imp)})"
            for imp in IMPORTS
            if imp.source in members and imp.target in members and imp.source != imp.target
        ]
        detail.append("cycle " + " / ".join(comp) + ":\n    " + "\n    ".join(sorted(set(legs))))
    assert cycles == [], "\n".join(detail)


def _layer_violation(imp: Import) -> str | None:
    """ "upward" for an import of a higher layer, "sideways" for a sibling unit of the same
    layer (allowed while the siblings' imports stay acyclic), None otherwise."""
    su, tu = _unit(imp.source), _unit(imp.target)
    if su == tu or su not in LAYER_OF or tu not in LAYER_OF or LAYER_OF[tu] < LAYER_OF[su]:
        return None
    return "upward" if LAYER_OF[tu] > LAYER_OF[su] else "sideways"


def test_layer_rule_on_known_cases() -> None:
    def kind(src: str, dst: str) -> str | None:
        return _layer_violation(Import(src, dst, None, 1))

    assert kind("ftpin.io.tables", "ftpin.design.dh") == "upward"
    assert kind("ftpin.design.optimize", "ftpin.analysis.batch") == "sideways"
    assert kind("ftpin.indices", "ftpin") == "upward"
    assert kind("ftpin.arm", "ftpin.io.files") is None
    assert kind("ftpin.design.realize", "ftpin.design.dh") is None  # same unit
    assert kind("ftpin.cli.main", "ftpin") is None


def test_imports_follow_the_layers() -> None:
    bad = [
        f"{_where(imp)}: {imp.source} imports {imp.target} (upward)"
        for imp in IMPORTS
        if _layer_violation(imp) == "upward"
    ]
    assert bad == [], "imports against the layer order:\n" + "\n".join(sorted(set(bad)))


def test_units_of_one_layer_import_each_other_without_cycles() -> None:
    # siblings (e.g. dh -> checks, workspace -> analysis) may use each other one way only
    edges: dict[str, set[str]] = {}
    for imp in IMPORTS:
        if _layer_violation(imp) == "sideways":
            edges.setdefault(_unit(imp.source), set()).add(_unit(imp.target))
    assert _cycles(edges) == [], f"units of one layer import each other both ways: {edges}"


def test_no_private_names_across_modules() -> None:
    bad = []
    for imp in IMPORTS:
        if imp.source == imp.target:
            continue
        if imp.name is not None and _is_private(imp.name):
            bad.append(f"{_where(imp)}: {imp.source} imports {imp.target}.{imp.name}")
        # a private module belongs to its package: importing it from outside is private use
        parts = imp.target.split(".")
        for k, part in enumerate(parts):
            owner = ".".join(parts[:k])
            if _is_private(part) and not imp.source.startswith(owner + "."):
                bad.append(f"{_where(imp)}: {imp.source} imports private module {imp.target}")
                break
    for module, tree in _TREES.items():
        bad += list(_private_attribute_uses(module, tree))
    assert bad == [], "cross-module private names:\n" + "\n".join(sorted(set(bad)))


def _private_attribute_uses(module: str, tree: ast.AST) -> Iterator[str]:
    """``alias._name`` where ``alias`` is bound to another ftpin module by an import."""
    aliases: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.asname and a.name in MODULES:
                    aliases[a.asname] = a.name
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, node)
            for a in node.names:
                if f"{base}.{a.name}" in MODULES:
                    aliases[a.asname or a.name] = f"{base}.{a.name}"
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in aliases
            and _is_private(node.attr)
            and aliases[node.value.id] != module
        ):
            where = f"{MODULES[module].relative_to(ROOT)}:{node.lineno}"
            yield f"{where}: {module} uses {aliases[node.value.id]}.{node.attr}"


def test_private_name_check_sees_a_violation() -> None:
    # the checks above, on a made-up module: both forms are caught, dunders are not private
    tree = ast.parse(
        "from ftpin.indices import _x, __all__\n"
        "import ftpin.indices as ix\n"
        "from ftpin.design import synthesis\n"
        "ix._y, ix.__doc__, synthesis._float_array, synthesis.synthesize\n"
    )
    names = [imp.name for imp in _imports("ftpin.arm", tree)]
    assert [n for n in names if n and _is_private(n)] == ["_x"]
    uses = [u.split(": ")[1] for u in _private_attribute_uses("ftpin.arm", tree)]
    assert uses == [
        "ftpin.arm uses ftpin.indices._y",
        "ftpin.arm uses ftpin.design.synthesis._float_array",
    ]
    assert not _is_private("__all__") and _is_private("_pin_batch")


def test_cli_imports_only_public_entry_points() -> None:
    bad = [
        f"{_where(imp)}: {imp.source} imports {imp.target}"
        for imp in IMPORTS
        if _unit(imp.source) == "cli"
        and _unit(imp.target) != "cli"
        and (
            not (_is_package(imp.target) or len(imp.target.split(".")) == 2)
            or _is_private(imp.target.split(".")[-1])
        )
    ]
    assert bad == [], "the CLI imports deep modules:\n" + "\n".join(sorted(set(bad)))


# __main__ runs the CLI when imported
PUBLIC_MODULES = sorted(m for m in MODULES if m != "ftpin.__main__")


def test_every_module_declares_all() -> None:
    missing = [m for m in PUBLIC_MODULES if not re.search(r"^__all__\b", _text(m), re.M)]
    assert missing == [], f"modules without an explicit __all__: {missing}"


def _text(module: str) -> str:
    return MODULES[module].read_text(encoding="utf-8")


@pytest.mark.parametrize("module", PUBLIC_MODULES)
def test_every_name_in_all_resolves(module: str) -> None:
    mod = importlib.import_module(module)
    assert Path(mod.__file__ or "").resolve() == MODULES[module].resolve(), "wrong ftpin imported"
    names = getattr(mod, "__all__", [])
    assert len(names) == len(set(names)), f"{module}.__all__ lists a name twice"
    unresolved = [n for n in names if not hasattr(mod, n)]
    assert unresolved == [], f"{module}.__all__ names what it does not define"
