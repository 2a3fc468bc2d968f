"""The safe expression language: text -> checked AST -> sympy -> fast numpy callables.

Expressions appear in flows, invariants, guards, resets, inputs and properties. The grammar
is a strict subset of Python expressions, checked node by node against an allow-list:

* numbers, names, ``+ - * / **``, unary ``-``/``+``, parentheses;
* comparisons ``< <= > >= == !=`` (chains such as ``0 <= x <= 1`` allowed);
* ``and``, ``or``, ``not``;
* calls of the functions in :data:`FUNCTIONS` with positional arguments;
* the constant ``pi`` and the time ``t``.

Anything else (attribute access, subscripts, lambdas, comprehensions, keyword arguments,
strings, dunder names, unknown functions) raises a specific :class:`ExpressionError` that
names the expression and the offending part. User text is never passed to ``eval``: the
checked AST is rebuilt as a sympy tree, and only sympy's own code printer generates the
numpy callable.

Limits: at most :data:`MAX_EXPRESSION_LENGTH` characters and :data:`MAX_EXPRESSION_DEPTH`
levels of nesting (a chain ``a + b - c + ...`` or ``a * b / c ...`` is one level however long);
every number must be a finite float (no integer beyond the float range).

Boolean expressions are turned into :class:`Condition` trees in negation normal form whose
leaves are :class:`Atom` objects ``s(t, x) >= 0`` (or ``> 0``, ``== 0``, ``!= 0``): each atom's
signed function ``s`` becomes one solver event.

The parts live in their own modules: the allow-list in :mod:`.expression_grammar`, the AST
walk in :mod:`.expression_translator`, the value checks in :mod:`.expression_checks`,
:class:`Expression` in :mod:`.symbolic_expression` and the condition tree in
:mod:`.condition_tree`. This module reads text under the limits, remembers what it parsed
and re-exports every public name.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Iterable, Mapping
from typing import Any

import sympy

from .condition_tree import (
    And,
    Atom,
    AtomKind,
    Condition,
    Or,
    condition_atoms,
    condition_text,
    evaluate_condition,
)
from .errors import ExpressionError, ExpressionSyntaxError
from .expression_checks import _check_value, _short
from .expression_grammar import CONSTANTS, FUNCTIONS, RESERVED, _family
from .expression_translator import _Translator
from .symbolic_expression import Expression, OutOfRangeError

__all__ = [
    "CONSTANTS",
    "FUNCTIONS",
    "MAX_EXPRESSION_DEPTH",
    "MAX_EXPRESSION_LENGTH",
    "RESERVED",
    "And",
    "Atom",
    "AtomKind",
    "Condition",
    "Expression",
    "Or",
    "check_with_constants",
    "condition_atoms",
    "condition_text",
    "evaluate_condition",
    "parse_condition",
    "parse_expression",
]

#: Longest expression text, in characters.
MAX_EXPRESSION_LENGTH = 10_000

#: Deepest nesting of an expression (parentheses, unary operators, powers, calls, not);
#: a left-to-right chain of ``+ -`` or of ``* /`` counts as one level.
MAX_EXPRESSION_DEPTH = 50


def _depth(tree: ast.AST) -> int:
    """Nesting depth of ``tree`` (iterative; a ``+ -`` or ``* /`` chain is one level)."""
    deepest = 0
    stack: list[tuple[ast.AST, int]] = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.expr_context):
                continue
            same = (
                isinstance(node, ast.BinOp) and child is node.left and isinstance(child, ast.BinOp)
                and _family(node.op) is not None and _family(node.op) == _family(child.op)
            )
            stack.append((child, depth if same else depth + 1))
    return deepest


def _parse(text: str, where: str) -> ast.expr:
    if not isinstance(text, str):
        raise ExpressionSyntaxError(
            f"{where + ': ' if where else ''}expected an expression as text, got {text!r}"
        )
    prefix = f"{where}: " if where else ""
    if len(text) > MAX_EXPRESSION_LENGTH:
        raise ExpressionSyntaxError(
            f"{prefix}expression {_short(text)!r} is too long ({len(text)} characters; "
            f"at most {MAX_EXPRESSION_LENGTH})"
        )
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        col = f" at column {exc.offset}" if exc.offset else ""
        raise ExpressionSyntaxError(
            f"{prefix}expression {_short(text)!r} does not parse{col}: {exc.msg}"
        ) from None
    except (RecursionError, MemoryError):
        raise ExpressionSyntaxError(
            f"{prefix}expression {_short(text)!r} is nested too deeply to parse "
            f"(at most {MAX_EXPRESSION_DEPTH} levels)"
        ) from None
    depth = _depth(tree.body)
    if depth > MAX_EXPRESSION_DEPTH:
        raise ExpressionSyntaxError(
            f"{prefix}expression {_short(text)!r} is nested too deeply ({depth} levels; "
            f"at most {MAX_EXPRESSION_DEPTH})"
        )
    return tree.body


def parse_expression(
    text: str | float | int, known: Iterable[str] | None = None, where: str = ""
) -> Expression:
    """Parse a real-valued expression.

    ``known`` lists the names the expression may use (besides ``t`` and ``pi``); ``None``
    accepts any name. ``where`` prefixes error messages (e.g. ``"location 'on' flow x"``).

    >>> parse_expression("-g + 0.5*v", known=["g", "v"]).names == {"g", "v"}
    True
    """
    if isinstance(text, bool):
        raise ExpressionSyntaxError(f"{where + ': ' if where else ''}expected a number, got {text!r}")
    if isinstance(text, int | float):
        if not math.isfinite(text):
            raise ExpressionSyntaxError(f"{where + ': ' if where else ''}non-finite number {text!r}")
        return Expression(repr(text), sympy.Float(text) if isinstance(text, float) else sympy.Integer(text))
    stripped = text.strip() if isinstance(text, str) else text
    key, names = _parse_key("expression", stripped, known)
    hit = _PARSED.get(key) if key is not None else None
    if hit is not None:
        return hit
    node = _parse(stripped, where)
    tr = _Translator(stripped, None if names is None else dict.fromkeys(names, ""), where)
    try:
        sym = tr.number(node)
    except RecursionError:
        raise _too_complex(stripped, where) from None
    _check_value(sym, stripped, where)
    return _remember(key, Expression(stripped, sym))


def parse_condition(text: str | bool, known: Iterable[str] | None = None, where: str = "") -> Condition:
    """Parse a boolean condition into negation normal form.

    >>> c = parse_condition("x <= 0 and v < 0", known=["x", "v"])
    >>> [a.kind for a in condition_atoms(c)]
    ['ge', 'gt']
    """
    if isinstance(text, bool):
        return And(()) if text else Or(())
    stripped = text.strip() if isinstance(text, str) else text
    key, names = _parse_key("condition", stripped, known)
    hit = _PARSED.get(key) if key is not None else None
    if hit is not None:
        return hit
    node = _parse(stripped, where)
    tr = _Translator(stripped, None if names is None else dict.fromkeys(names, ""), where)
    try:
        cond = tr.condition(node)
    except RecursionError:
        raise _too_complex(stripped, where) from None
    for atom in condition_atoms(cond):
        _check_value(atom.s.sym, stripped, where)
    return _remember(key, cond)


#: Parsed expressions and conditions by ``(kind, text, known names)``: the results are
#: immutable and do not depend on ``where`` (which only words errors), so a spec loaded again
#: (a campaign loads it once per example) is not parsed again. Failures are not remembered.
_PARSED: dict[tuple[str, str, frozenset[str] | None], Any] = {}


def _parse_key(
    kind: str, text: Any, known: Iterable[str] | None
) -> tuple[tuple[str, str, frozenset[str] | None] | None, frozenset[str] | None]:
    """The :data:`_PARSED` key of a text (``None`` for a non-text, which raises below) and the
    known names as a set."""
    names = None if known is None else frozenset(known)
    return ((kind, text, names) if isinstance(text, str) else None), names


def _remember(key: tuple[str, str, frozenset[str] | None] | None, value: Any) -> Any:
    if key is None:
        return value
    if len(_PARSED) >= 8192:
        _PARSED.clear()
    _PARSED[key] = value
    return value


def check_with_constants(expr: Expression, constants: Mapping[str, float], where: str = "") -> None:
    """Raise :class:`ExpressionError` when ``expr`` becomes undefined (``x/(a-b)`` with
    ``a = b``), or a constant that is not a finite real number (``log(-k)`` with ``k > 0``),
    once ``constants`` (parameters) are substituted. The message names the expression and
    the constants it uses."""
    used = {k: v for k, v in constants.items() if k in expr.names}
    if not used:
        return
    key = (expr.sym, tuple(sorted((k, float(v).hex()) for k, v in used.items())))
    if key in _CHECKED:
        return
    shown = ", ".join(f"{k} = {v:.6g}" for k, v in sorted(used.items()))
    try:
        sym = expr.substitute(used)
    except RecursionError:
        raise _too_complex(expr.text, where) from None
    except OutOfRangeError as exc:
        raise OutOfRangeError(f"{where + ': ' if where else ''}{exc} with {shown}") from None
    _check_value(sym, expr.text, where, f" with {shown}")
    if len(_CHECKED) >= 8192:
        _CHECKED.clear()
    _CHECKED.add(key)


#: The ``(tree, constants)`` pairs :func:`check_with_constants` passed: the check depends on
#: nothing else (``where`` only words its errors), and a campaign loads its spec again for
#: every example, most constants unchanged. Failures are not remembered.
_CHECKED: set[tuple[Any, tuple[tuple[str, str], ...]]] = set()


def _too_complex(text: str, where: str) -> ExpressionError:
    return ExpressionError(
        f"{where + ': ' if where else ''}expression {_short(text)!r} is too complex to translate "
        f"(nest it less deeply than {MAX_EXPRESSION_DEPTH} levels)"
    )
