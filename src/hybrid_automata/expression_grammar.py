"""What the expression language allows: its functions, constants, reserved names and
operators (the allow-list the translator checks every AST node against)."""

from __future__ import annotations

import ast
from collections.abc import Callable
from typing import Any

import sympy

__all__ = ["CONSTANTS", "FUNCTIONS", "RESERVED"]

#: Functions callable from expressions: name -> (sympy function, allowed argument counts).
FUNCTIONS: dict[str, tuple[Any, tuple[int, ...]]] = {
    "sin": (sympy.sin, (1,)),
    "cos": (sympy.cos, (1,)),
    "tan": (sympy.tan, (1,)),
    "asin": (sympy.asin, (1,)),
    "acos": (sympy.acos, (1,)),
    "atan": (sympy.atan, (1,)),
    "atan2": (sympy.atan2, (2,)),
    "sinh": (sympy.sinh, (1,)),
    "cosh": (sympy.cosh, (1,)),
    "tanh": (sympy.tanh, (1,)),
    "exp": (sympy.exp, (1,)),
    "log": (sympy.log, (1,)),
    "sqrt": (sympy.sqrt, (1,)),
    "abs": (sympy.Abs, (1,)),
    "min": (sympy.Min, (2, 3, 4, 5, 6, 7, 8)),
    "max": (sympy.Max, (2, 3, 4, 5, 6, 7, 8)),
    "sign": (sympy.sign, (1,)),
}

#: Named constants.
CONSTANTS: dict[str, Any] = {"pi": sympy.pi}

#: Names no user element may take: functions, constants and the time ``t``.
RESERVED: frozenset[str] = frozenset(FUNCTIONS) | frozenset(CONSTANTS) | {"t"}

_BINOPS: dict[type[ast.operator], Callable[[Any, Any], Any]] = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}

_OPERATOR_HINTS: dict[type[ast.AST], str] = {
    ast.BitXor: "the operator '^' (it is not a power: use '**')",
    ast.BitAnd: "the operator '&' (use 'and')",
    ast.BitOr: "the operator '|' (use 'or')",
    ast.Invert: "the operator '~' (use 'not')",
}

_OP_TEXT: dict[type[ast.cmpop], str] = {
    ast.GtE: ">=",
    ast.Gt: ">",
    ast.LtE: "<=",
    ast.Lt: "<",
    ast.Eq: "==",
    ast.NotEq: "!=",
}
_NEGATED_TEXT = {">=": "<", "<=": ">", "==": "!=", "!=": "==", ">": "<=", "<": ">="}


def _family(op: ast.operator) -> str | None:
    """``"add"`` for ``+ -``, ``"mul"`` for ``* /``, else ``None``."""
    if isinstance(op, ast.Add | ast.Sub):
        return "add"
    if isinstance(op, ast.Mult | ast.Div):
        return "mul"
    return None
