"""xacro's ``${...}`` and ``$(eval ...)`` expressions, evaluated without Python's ``eval``.

xacro evaluates expressions with Python's ``eval``, guarded only against names that start
with ``__``; that guard is escaped with a string subscript (``vars(object)['__getattribute__']``
reaches any function's ``__globals__``), and ``$(eval ...)`` runs with all of Python's
builtins (``open``, ``exec``). A xacro file is untrusted input, so ftpin evaluates its
expressions itself (:func:`evaluate`) by walking the syntax tree and allowing only:

* numbers, strings, ``True``/``False``/``None``, lists, tuples, sets and dicts;
* names (looked up in the xacro symbols), never one starting with ``_``;
* arithmetic, comparison, boolean and conditional (``a if c else b``) expressions;
* subscripts and slices of strings, lists, tuples and mappings;
* attributes of xacro namespaces (``math.pi``, ``xacro.arg``) and YAML mappings, and the
  string methods of :data:`STRING_METHODS` and mapping methods ``get``/``keys``/``values``/
  ``items``;
* calls of the functions :func:`safe_functions` names (the math functions that run in
  bounded time, the harmless builtins, xacro's own helpers).

Every string, list or integer an expression builds is bounded
(:data:`ftpin.limits.MAX_XACRO_VALUE_SIZE`) before it is built, so no expression can take
unbounded time or memory. Anything else (lambdas, comprehensions, f-strings, ``**kwargs``,
other attributes) is refused with :class:`ExpressionError`.
"""

from __future__ import annotations

import ast
import builtins
import math
import operator
import re
from collections.abc import Callable, Mapping
from typing import Any

import ftpin.limits as limits

__all__ = ["STRING_METHODS", "XACRO_HELPERS", "ExpressionError", "evaluate", "safe_functions"]


class ExpressionError(ValueError):
    """An expression ftpin does not evaluate (not an ftpin error yet: the xacro reader turns it
    into a :class:`ftpin.errors.UrdfError` naming the file)."""


STRING_METHODS = frozenset(
    "upper lower strip lstrip rstrip split rsplit startswith endswith find count capitalize "
    "title join replace".split()
)
"""The string methods an expression may call."""

_MATH = (
    "sin cos tan asin acos atan atan2 sinh cosh tanh asinh acosh atanh exp expm1 log log10 "
    "log2 log1p sqrt pow fabs floor ceil trunc degrees radians hypot fmod copysign isclose "
    "isfinite isinf isnan modf frexp remainder"
).split()
_BUILTINS = (
    "list dict len str float int bool min max round abs all any sorted sum tuple set "
    "frozenset zip enumerate reversed isinstance divmod ord repr slice filter map"
).split()
XACRO_HELPERS = tuple(
    "arg message warning error print_location fatal tokenize dotify abs_filename".split()
)
"""xacro's own helper functions (namespace ``xacro``) an expression may call."""

_BINARY: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.FloorDiv: operator.floordiv,
    ast.Mod: operator.mod,
    ast.Pow: operator.pow,
    ast.BitAnd: operator.and_,
    ast.BitOr: operator.or_,
    ast.BitXor: operator.xor,
}
_UNARY: dict[type, Callable[[Any], Any]] = {
    ast.UAdd: operator.pos,
    ast.USub: operator.neg,
    ast.Not: operator.not_,
    ast.Invert: operator.invert,
}
_COMPARE: dict[type, Callable[[Any, Any], Any]] = {
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
    ast.In: lambda a, b: a in b,
    ast.NotIn: lambda a, b: a not in b,
    ast.Is: operator.is_,
    ast.IsNot: operator.is_not,
}
_WIDE_FORMAT = re.compile(r"%[-+ #0]*(\*|\d{4,})|%[-+ #0]*\d*\.(\*|\d{4,})")


def safe_functions(
    replace: Mapping[str, Callable[..., Any]] | None = None,
) -> dict[str, Callable[..., Any]]:
    """The functions an expression may call, by name: ``math``'s bounded-time functions, the
    harmless builtins, a bounded ``range``, and xacro's helper names (whose functions the
    caller supplies in ``replace``, together with any replacement, e.g. a confined
    ``load_yaml``)."""
    out: dict[str, Callable[..., Any]] = {k: getattr(math, k) for k in _MATH}
    out |= {k: getattr(builtins, k) for k in _BUILTINS}
    out["range"] = _range
    out |= dict(replace or {})
    return out


def _range(*args: int) -> range:
    r = range(*args)
    _check_size(len(r), "range")
    return r


def _check_size(size: int, what: str) -> None:
    if size > limits.MAX_XACRO_VALUE_SIZE:
        raise ExpressionError(
            f"{what} would have {size:,} elements, over the limit of "
            f"{limits.MAX_XACRO_VALUE_SIZE:,} (ftpin.limits.MAX_XACRO_VALUE_SIZE)"
        )


def _size(value: Any) -> int:
    if isinstance(value, int) and not isinstance(value, bool):
        return value.bit_length() // 8
    return len(value) if isinstance(value, (str, list, tuple, bytes)) else 0


def _binary(op: ast.operator, a: Any, b: Any) -> Any:
    """``a op b``, refused before it is computed when its result would be too large."""
    if isinstance(op, ast.Mult) and isinstance(b, (str, list, tuple)):
        a, b = b, a
    if isinstance(op, ast.Mult) and isinstance(a, (str, list, tuple)) and isinstance(b, int):
        _check_size(len(a) * max(b, 0), "a repeated string or list")
    elif isinstance(op, (ast.Add, ast.Mult)):
        _check_size(_size(a) + _size(b), "a string, list or integer")
    elif isinstance(op, ast.Pow) and isinstance(a, int) and isinstance(b, int):
        _check_size(abs(b) * max(abs(a), 2).bit_length() // 8, "an integer power")
    elif isinstance(op, ast.Mod) and isinstance(a, str) and _WIDE_FORMAT.search(a):
        raise ExpressionError("a % format with a width or precision over 999 is not allowed")
    if type(op) not in _BINARY:
        raise ExpressionError(f"the operator {type(op).__name__} is not allowed")
    return _BINARY[type(op)](a, b)


def _name(value: Any) -> str:
    return str(getattr(value, "__name__", type(value).__name__))


class _Evaluator:
    def __init__(self, names: Mapping[str, Any], functions: Mapping[int, Callable[..., Any]]):
        self.names = names
        self.functions = functions

    def __call__(self, node: ast.AST) -> Any:
        ev = self
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Name):
            if node.id.startswith("_"):
                raise ExpressionError(f"name {node.id!r} is not allowed (it starts with _)")
            try:
                return self.names[node.id]
            except KeyError:
                raise NameError(f"name {node.id!r} is not defined") from None
        if isinstance(node, ast.BinOp):
            return _binary(node.op, ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp):
            return _UNARY[type(node.op)](ev(node.operand))
        if isinstance(node, ast.BoolOp):
            value = ev(node.values[0])
            for item in node.values[1:]:
                if bool(value) == isinstance(node.op, ast.Or):
                    break
                value = ev(item)
            return value
        if isinstance(node, ast.Compare):
            left = ev(node.left)
            for op, right_node in zip(node.ops, node.comparators, strict=True):
                right = ev(right_node)
                if not _COMPARE[type(op)](left, right):
                    return False
                left = right
            return True
        if isinstance(node, ast.IfExp):
            return ev(node.body) if ev(node.test) else ev(node.orelse)
        if isinstance(node, (ast.List, ast.Tuple, ast.Set)):
            items = [ev(e) for e in node.elts]
            kind = {ast.List: list, ast.Tuple: tuple, ast.Set: set}[type(node)]
            return kind(items)
        if isinstance(node, ast.Dict) and None not in node.keys:
            return {ev(k): ev(v) for k, v in zip(node.keys, node.values, strict=True)}  # type: ignore[arg-type]
        if isinstance(node, ast.Subscript):
            return self._subscript(ev(node.value), node.slice)
        if isinstance(node, ast.Attribute):
            return self._attribute(ev(node.value), node.attr)
        if isinstance(node, ast.Call):
            return self._call(node)
        raise ExpressionError(f"{type(node).__name__} is not allowed in a xacro expression")

    def _subscript(self, value: Any, index: ast.AST) -> Any:
        if not isinstance(value, (str, list, tuple, Mapping, range)):
            raise ExpressionError(f"subscripts of {type(value).__name__} are not allowed")
        if isinstance(index, ast.Slice):
            parts = [None if p is None else self(p) for p in (index.lower, index.upper, index.step)]
            return value[slice(*parts)]  # type: ignore[index]
        return value[self(index)]

    def _attribute(self, value: Any, attr: str) -> Any:
        if attr.startswith("_"):
            raise ExpressionError(f"attribute {attr!r} is not allowed (it starts with _)")
        if isinstance(value, Mapping) and type(value) is not dict:  # namespaces, YAML maps
            try:
                return value[attr]
            except KeyError:
                raise NameError(f"name {attr!r} is not defined") from None
        raise ExpressionError(f"attribute {attr!r} of {type(value).__name__} is not allowed")

    def _argument(self, value: Any) -> Any:
        """An argument, a function among them replaced by what runs in its place."""
        if not callable(value):
            return value
        if id(value) not in self.functions:
            raise ExpressionError(f"passing {_name(value)!r} as an argument is not allowed")
        return self.functions[id(value)]

    def _call(self, node: ast.Call) -> Any:
        if any(isinstance(a, ast.Starred) for a in node.args) or any(
            k.arg is None for k in node.keywords
        ):
            raise ExpressionError("*args and **kwargs are not allowed in a xacro expression")
        args = [self(a) for a in node.args]
        kwargs = {str(k.arg): self(k.value) for k in node.keywords}
        args = [self._argument(a) for a in args]  # map(f, ...) and key=f call f themselves
        kwargs = {k: self._argument(v) for k, v in kwargs.items()}
        if isinstance(node.func, ast.Attribute):
            owner = self(node.func.value)
            name = node.func.attr
            if isinstance(owner, str) and name in STRING_METHODS:
                if name in ("join", "replace"):  # bounded before the string is built
                    parts = list(args[0]) if name == "join" else [args[1]] * owner.count(args[0])
                    size = len(owner) * (len(parts) + 1) + sum(len(str(p)) for p in parts)
                    _check_size(size, "a string")
                return getattr(owner, name)(*args, **kwargs)
            if isinstance(owner, Mapping) and name in ("get", "keys", "values", "items"):
                return getattr(owner, name)(*args, **kwargs)
            func = self._attribute(owner, name)
        else:
            func = self(node.func)
        safe = self.functions.get(id(func))
        if safe is None:
            raise ExpressionError(f"calling {_name(func)!r} is not allowed")
        result = safe(*args, **kwargs)
        _check_size(_size(result), "a value")
        return result


def evaluate(
    expr: str, names: Mapping[str, Any], functions: Mapping[int, Callable[..., Any]]
) -> Any:
    """The value of a xacro expression (see the module docstring for what is allowed).

    Args:
        expr: The expression (the text inside ``${...}``, or after ``$(eval``).
        names: Symbol lookup (xacro's symbol table).
        functions: ``id(function object) -> the function to call instead``: the callables
            an expression may reach through ``names``, mapped to what runs.

    Raises:
        ExpressionError: Something not allowed, or a value over its size limit.
        NameError, TypeError, ValueError, ...: What the allowed operations raise.
    """
    if len(expr) > limits.MAX_XACRO_VALUE_SIZE:
        _check_size(len(expr), "an expression")
    try:
        tree = ast.parse(expr.strip(), "<expression>", "eval")
    except SyntaxError as exc:
        raise ExpressionError(f"not a valid expression: {exc.msg}") from None
    return _Evaluator(names, functions)(tree)
