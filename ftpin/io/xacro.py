"""Reading ``.urdf.xacro`` files: expanded to URDF by xacro, with untrusted-input care.

ftpin uses xacro 2.x from PyPI (the ROS macro language itself, pure Python, no ROS install)
and makes it safe for an untrusted file by replacing what it would otherwise reach outside
the document (:func:`read_xacro`):

* **files** -- xacro opens every file through one name (its includes, YAML files, the file
  itself); ftpin serves each from inside the file's folder or a package dir only (symlinks
  resolved), a regular file of at most :data:`ftpin.limits.MAX_URDF_BYTES` without a DTD, at
  most :data:`ftpin.limits.MAX_XACRO_FILES` files and
  :data:`ftpin.limits.MAX_XACRO_INCLUDE_DEPTH` includes deep; YAML is read by ftpin's
  bounded reader (:func:`ftpin.io.parsers.load_yaml`, xacro's ``!degrees``-style unit tags
  kept);
* ``$(find PKG)`` -- the folder ``PKG`` in a package dir (``package_dirs`` /
  ``--package-dir``), never ROS's package index;
* ``$(env VAR)`` is refused and ``$(optenv VAR DEFAULT)`` gives its default: the environment
  is never read into a robot;
* ``${...}`` and ``$(eval ...)`` -- evaluated by :func:`ftpin.io.expressions.evaluate`, not by
  Python's ``eval`` (xacro's guard against ``__`` names is escaped with a string subscript,
  and ``$(eval ...)`` runs with all of Python's builtins);
* **time** -- at most :data:`ftpin.limits.MAX_XACRO_MACRO_CALLS` macro calls and
  :data:`ftpin.limits.MAX_XACRO_SECONDS` seconds (a few lines of nested macros double at each
  level).

``$(arg NAME)`` takes its value from ``args`` (``--xacro-arg NAME=VALUE``), else the file's
``<xacro:arg default>``. Every error is one :class:`ftpin.errors.UrdfError` naming the file;
xacro's own warnings become :class:`ftpin.errors.FtpinWarning`. xacro keeps its state in
module globals, so expansions run one at a time (a lock), and the replaced names are put
back after each.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import math
import os
import re
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import ftpin.limits as limits
from ftpin.errors import FtpinError, FtpinWarning, UrdfError
from ftpin.io.expressions import XACRO_HELPERS, ExpressionError, evaluate, safe_functions
from ftpin.io.files import one_line, read_text, shown_path
from ftpin.io.parsers import load_yaml
from ftpin.io.urdf.meshes import is_inside, package_folders, real_path
from ftpin.io.xml import check_no_dtd

__all__ = ["is_xacro", "read_xacro"]

_LOCK = threading.Lock()
_UNITS = {
    "!radians": 1.0,
    "!degrees": math.pi / 180.0,
    "!meters": 1.0,
    "!millimeters": 0.001,
    "!foot": 0.3048,
    "!inches": 0.0254,
}
_ARG_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def is_xacro(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` names a xacro file (``.xacro``, e.g. ``arm.urdf.xacro``)."""
    return os.fspath(path).lower().endswith(".xacro")


def read_xacro(
    path: str | os.PathLike[str],
    *,
    package_dirs: Sequence[str | os.PathLike[str]] = (),
    args: Mapping[str, str] | None = None,
) -> str:
    """Expand a xacro file to URDF text (see the module docstring for what it may read).

    Args:
        path: The ``.xacro`` file.
        package_dirs: Folders holding ROS packages: ``$(find PKG)`` is ``D/PKG`` (or ``D``
            itself when it is the folder named ``PKG``); they and the file's folder are the
            only places xacro may read from.
        args: Values of ``$(arg NAME)``: names are identifiers, names and values at most
            :data:`ftpin.limits.MAX_NAME_CHARS` characters.

    Returns:
        The URDF document (check it with :func:`ftpin.io.urdf.check.check_urdf`).

    Raises:
        UrdfError: A file it may not read, a missing package or argument, an expression or
            substitution that is not allowed, malformed XML or xacro (names the file).
        LimitError: Over a limit of :mod:`ftpin.limits` (files, depth, macro calls, time,
            sizes).
    """
    source = shown_path(path)
    read_text(path, "xacro", "MAX_URDF_BYTES", error=lambda m: UrdfError(m, source=source))
    file = Path(os.fspath(path)).resolve()
    mappings = _check_args(args, source)
    xacro = _xacro_module(source)
    session = _Session(xacro, file, [Path(p) for p in package_dirs])
    with _LOCK, session.patched():
        try:
            doc = xacro.process_file(str(file), mappings=mappings, verbosity=0)
            text = doc.documentElement.toxml()
        except Exception as exc:  # xacro wraps everything in its own exceptions
            raise session.error(exc) from None
    for line in session.stderr.getvalue().splitlines():
        if line.strip():
            warnings.warn(f"xacro ({source}): {line.strip()}", FtpinWarning, stacklevel=3)
    return str(text)


def _check_args(args: Mapping[str, str] | None, source: str) -> dict[str, str]:
    if args is None:
        return {}
    if not isinstance(args, Mapping):
        raise UrdfError(f"xacro args are a mapping NAME -> value; got {args!r:.60}", source=source)
    out: dict[str, str] = {}
    for name, value in args.items():
        ok = isinstance(name, str) and _ARG_NAME.fullmatch(name) is not None
        if (
            not ok
            or not isinstance(value, str)
            or max(len(name), len(value)) > limits.MAX_NAME_CHARS
        ):
            raise UrdfError(
                f"xacro arg {name!r:.60}={value!r:.60}: a name is an identifier and a value a "
                f"string, each at most {limits.MAX_NAME_CHARS} characters "
                "(ftpin.limits.MAX_NAME_CHARS)",
                source=source,
            )
        out[name] = value
    return out


def _xacro_module(source: str) -> Any:
    """The xacro package, checked to have the names ftpin replaces (else refused: it would
    run unguarded)."""
    try:
        xacro = importlib.import_module("xacro")
        subst = importlib.import_module("xacro.substitution_args")
    except ImportError:
        raise UrdfError(
            "reading .xacro files needs the xacro package (`pip install xacro`)", source=source
        ) from None
    names = ("safe_eval", "handle_macro_call", "process_file", "filestack", "_global_symbols")
    missing = [n for n in names if not hasattr(xacro, n)]
    missing += [
        n for n in ("_eval_find", "_eval_env", "_eval_optenv", "_eval") if not hasattr(subst, n)
    ]
    if missing:
        raise UrdfError(
            f"this version of xacro lacks {', '.join(missing)}, which ftpin replaces to read "
            "untrusted files safely; install xacro 2.x (`pip install 'xacro>=2,<3'`)",
            source=source,
        )
    return xacro


class _Names(Mapping[str, Any]):
    """xacro's locals, then its symbol table (whose lookup evaluates lazy properties)."""

    def __init__(self, *scopes: Mapping[str, Any] | None) -> None:
        self.scopes = [s for s in scopes if s is not None]

    def __getitem__(self, key: str) -> Any:
        for scope in self.scopes:
            if key in scope:
                return scope[key]
        raise KeyError(key)

    def __iter__(self) -> Iterator[str]:
        return iter(())

    def __len__(self) -> int:
        return 0


class _Session:
    """One expansion: the roots it may read, its counters, the names it replaces."""

    def __init__(self, xacro: Any, file: Path, package_dirs: list[Path]) -> None:
        self.xacro = xacro
        self.subst = importlib.import_module("xacro.substitution_args")
        self.file = file
        self.package_dirs = package_dirs
        roots = [file.parent, *map(real_path, package_dirs)]
        self.roots = list(dict.fromkeys(roots))
        self.files = 0
        self.calls = 0
        self.start = time.monotonic()
        self.stderr = io.StringIO()
        replace = {"load_yaml": self.load_yaml}
        g = xacro._global_symbols
        helpers = {k: g["xacro"][k] for k in XACRO_HELPERS if k in g["xacro"]}
        self.safe = safe_functions(helpers | replace)
        self.functions: dict[int, Callable[..., Any]] = {id(f): f for f in self.safe.values()}
        for scope in (g, g["math"], g["python"], g["xacro"]):
            for key, value in dict.items(scope):
                if callable(value) and key in self.safe:
                    self.functions[id(value)] = self.safe[key]

    @contextlib.contextmanager
    def patched(self) -> Iterator[None]:
        x, s = self.xacro, self.subst
        swaps = [
            (x, "open", self.open),
            (x, "safe_eval", self.safe_eval),
            (x, "handle_macro_call", self.macro_call(x.handle_macro_call)),
            (s, "_eval_find", self.find),
            (s, "_eval_env", self.env),
            (s, "_eval_optenv", lambda name, default="": default),
            (s, "_eval", self.eval_extension),
        ]
        old = [(mod, name, mod.__dict__.get(name, _MISSING)) for mod, name, _ in swaps]
        try:
            for mod, name, new in swaps:
                setattr(mod, name, new)
            with contextlib.redirect_stderr(self.stderr):
                yield
        finally:
            for mod, name, value in old:
                if value is _MISSING:
                    delattr(mod, name)
                else:
                    setattr(mod, name, value)

    def tick(self) -> None:
        if time.monotonic() - self.start > limits.MAX_XACRO_SECONDS:
            raise limits.limit_error(
                f"the time to expand {self.file.name}",
                f"over {limits.MAX_XACRO_SECONDS:g}",
                "MAX_XACRO_SECONDS",
                unit="s",
            )

    def open(self, name: str, mode: str = "r", *_: Any, **__: Any) -> io.StringIO:
        """The text of a file xacro may read (it opens every file through this name)."""
        shown = shown_path(name)
        if mode not in ("r", "rt"):
            raise UrdfError(
                f"xacro may only read files; it asked to open {shown} as {mode!r}",
                source=self.where(),
            )
        real = real_path(Path(name))
        if not any(is_inside(real, r) for r in self.roots):
            raise UrdfError(
                f"{shown} is outside the folders xacro may read ("
                + ", ".join(map(str, self.roots))
                + "); pass the package holding it with --package-dir / package_dirs",
                source=self.where(skip=name),
            )
        if not real.exists():  # an OSError: xacro reports it, and skips an optional include
            raise FileNotFoundError(2, "No such file or directory", shown)
        self.files += 1
        if self.files > limits.MAX_XACRO_FILES:
            raise limits.limit_error(
                f"the number of files {self.file.name} reads", self.files, "MAX_XACRO_FILES"
            )
        depth = len(self.xacro.filestack or ())
        if depth > limits.MAX_XACRO_INCLUDE_DEPTH:
            raise limits.limit_error(
                f"the include depth of {self.file.name}", depth, "MAX_XACRO_INCLUDE_DEPTH"
            )
        text = read_text(
            real, "xacro", "MAX_URDF_BYTES", error=lambda m: UrdfError(m, source=shown)
        )
        if real.suffix.lower() not in (".yaml", ".yml"):
            check_no_dtd(text, shown, "xacro file")
        return io.StringIO(text)

    def load_yaml(self, filename: str) -> Any:
        """xacro's ``load_yaml``: the file (relative to the current file) read by ftpin's
        bounded YAML reader, unit tags evaluated by the safe evaluator."""
        base = Path(self.xacro.filestack[-1] or self.file).parent
        path = Path(filename) if os.path.isabs(filename) else base / filename
        text = self.open(str(path)).getvalue()
        tags = {tag: _unit(self, factor) for tag, factor in _UNITS.items()}
        data = load_yaml(
            text, shown_path(path), lambda m: UrdfError(m, source=shown_path(path)), tags
        )
        return self.xacro.YamlListWrapper.wrap(data)

    def safe_eval(self, expr: str, globals: Any, locals: Any = None) -> Any:
        self.tick()
        return evaluate(expr, _Names(locals, globals), self.functions)

    def macro_call(self, original: Callable[..., bool]) -> Callable[..., bool]:
        def call(node: Any, macros: Any, symbols: Any) -> bool:
            if str(node.tagName).startswith("xacro:"):
                self.calls += 1
                if self.calls > limits.MAX_XACRO_MACRO_CALLS:
                    raise limits.limit_error(
                        f"the number of macro calls of {self.file.name}",
                        self.calls,
                        "MAX_XACRO_MACRO_CALLS",
                    )
                self.tick()
            return original(node, macros, symbols)

        return call

    def find(self, package: str) -> str:
        """``$(find PKG)``: the folder PKG in a package dir."""
        if folders := package_folders(package, self.package_dirs):
            self.roots.append(real_path(folders[0]))
            return str(self.roots[-1])
        raise UrdfError(
            f"$(find {package}): no package {package!r} in the package dirs ("
            + (", ".join(map(str, self.package_dirs)) or "none")
            + "); pass the folder holding it with --package-dir / package_dirs",
            source=self.where(),
        )

    def env(self, name: str) -> str:
        raise UrdfError(
            f"$(env {name}): ftpin does not read environment variables into a robot; give the "
            "value as a xacro argument ($(arg ...), --xacro-arg NAME=VALUE)",
            source=self.where(),
        )

    def eval_extension(self, expr: str, context: Mapping[str, Any]) -> str:
        """``$(eval ...)``: the safe evaluator, with xacro's names for it."""
        self.tick()
        arguments = context.get("arg", {})
        names: dict[str, Any] = {
            k: self.subst.convert_value(v, "auto") for k, v in arguments.items()
        }
        arg = lambda name: self.subst.convert_value(arguments[name], "auto")  # noqa: E731
        names |= {"true": True, "false": False, "pi": math.pi, "e": math.e, "arg": arg}
        names |= {"find": self.find, "env": self.env, "dirname": lambda: str(self.file.parent)}
        names |= {k: v for k, v in self.safe.items()}
        functions = dict(self.functions) | {id(v): v for v in names.values() if callable(v)}
        return str(evaluate(expr, names, functions))

    def where(self, skip: str | None = None) -> str:
        """The file being expanded (the including one, while ``skip`` is being opened)."""
        stack = [f for f in (self.xacro.filestack or ()) if f] or [str(self.file)]
        if skip is not None and len(stack) > 1 and stack[-1] == skip:
            stack.pop()
        return shown_path(stack[-1])

    def error(self, exc: BaseException) -> FtpinError:
        """One ftpin error for whatever the expansion raised."""
        inner: BaseException | None = exc
        seen: set[int] = set()
        while inner is not None and id(inner) not in seen:  # xacro wraps our errors: unwrap
            if isinstance(inner, FtpinError):
                return inner
            seen.add(id(inner))
            inner = getattr(inner, "exc", None) or inner.__cause__ or inner.__context__
        if isinstance(exc, RecursionError):
            text = "macros or elements are nested too deeply (a macro that calls itself?)"
        elif type(exc).__name__ == "ExpatError":
            text = f"not well-formed XML: {exc}"
        else:  # xacro repeats a wrapped message after "<class '...'>: "
            text = _CLASS.sub("", str(exc) or type(exc).__name__)
            text = _REPEAT.sub(r"\1", text)
        return UrdfError(f"xacro: {one_line(text)}", source=self.where())


_MISSING = object()
_CLASS = re.compile(r"<class '[\w.]+'>: ")
_REPEAT = re.compile(r"^(.{12,}?) \1")


def _unit(session: _Session, factor: float) -> Callable[[str], float]:
    def make(text: str) -> float:
        try:
            return float(session.safe_eval(text, session.xacro._global_symbols)) * factor
        except (ExpressionError, NameError, TypeError, ValueError) as exc:
            raise UrdfError(
                f"YAML unit value {text!r:.40}: {exc}", source=session.where()
            ) from None

    return make
