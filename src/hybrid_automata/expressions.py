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
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal

import sympy

from .errors import (
    ExpressionError,
    ExpressionSyntaxError,
    ForbiddenExpressionError,
    UnknownFunctionError,
    UnknownSymbolError,
    known_list,
)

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
    "parse_condition",
    "parse_expression",
]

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

#: Longest expression text, in characters.
MAX_EXPRESSION_LENGTH = 10_000

#: Deepest nesting of an expression (parentheses, unary operators, powers, calls, not);
#: a left-to-right chain of ``+ -`` or of ``* /`` counts as one level.
MAX_EXPRESSION_DEPTH = 50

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

AtomKind = Literal["ge", "gt", "eq", "ne"]
_NEGATED: dict[str, AtomKind] = {"ge": "gt", "gt": "ge", "eq": "ne", "ne": "eq"}


def _symbol(name: str) -> sympy.Symbol:
    return sympy.Symbol(name, real=True)


@dataclass(frozen=True)
class Expression:
    """A checked real-valued expression.

    ``text`` is what the user wrote (or a plug-in generated), ``sym`` the sympy tree and
    ``names`` the symbols it uses (``t`` included when it appears).
    """

    text: str
    sym: sympy.Expr = field(compare=False, repr=False)

    @cached_property
    def names(self) -> frozenset[str]:
        return frozenset(str(s) for s in self.sym.free_symbols)

    def substitute(self, values: Mapping[str, float]) -> sympy.Expr:
        """Return ``sym`` with the named symbols replaced by numbers."""
        repl = {_symbol(k): sympy.Float(v) for k, v in values.items() if k in self.names}
        return self.sym.xreplace(repl) if repl else self.sym

    def compile(self, constants: Mapping[str, float]) -> tuple[tuple[str, ...], Callable[..., Any]]:
        """Substitute ``constants`` (parameters) and lambdify.

        Returns ``(argument names, function)``; the function takes the values of those names
        positionally (floats or numpy arrays) and returns a float or an array.
        """
        expr = self.substitute(constants)
        args = tuple(sorted(str(s) for s in expr.free_symbols))
        fn = sympy.lambdify([_symbol(a) for a in args], expr, modules=["numpy"])
        return args, fn

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class Atom:
    """A leaf of a condition: ``s >= 0`` (``ge``), ``s > 0`` (``gt``), ``s == 0`` or ``s != 0``.

    ``text`` is the human-readable comparison (e.g. ``x <= 0``). The atom's signed function
    ``s`` is positive on the side where the comparison holds.
    """

    s: Expression
    kind: AtomKind
    text: str

    def negated(self) -> Atom:
        return Atom(self.s, _NEGATED[self.kind], f"not ({self.text})")

    def holds(self, value: float, tol: float = 0.0) -> bool:
        """Whether the atom holds when ``s == value``; ``tol`` widens the boundary.

        ``ge``/``gt`` hold for ``s >= -tol`` / ``s > -tol`` (``tol = 0``: the exact test),
        ``eq`` for ``|s| <= tol``; ``ne`` keeps its strict form ``|s| > tol``.
        """
        if self.kind == "ge":
            return value >= -tol
        if self.kind == "gt":
            return value > -tol
        if self.kind == "eq":
            return abs(value) <= tol
        return abs(value) > tol


@dataclass(frozen=True)
class And:
    """Conjunction of conditions (empty: true)."""

    children: tuple[Condition, ...]


@dataclass(frozen=True)
class Or:
    """Disjunction of conditions (empty: false)."""

    children: tuple[Condition, ...]


Condition = Atom | And | Or
"""A boolean condition in negation normal form."""


def condition_atoms(cond: Condition) -> list[Atom]:
    """Every atom of ``cond``, in order of appearance (duplicates kept)."""
    if isinstance(cond, Atom):
        return [cond]
    out: list[Atom] = []
    for c in cond.children:
        out.extend(condition_atoms(c))
    return out


def evaluate_condition(cond: Condition, truth: Callable[[Atom], bool]) -> bool:
    """Evaluate ``cond`` given a truth function for its atoms (short-circuit)."""
    if isinstance(cond, Atom):
        return truth(cond)
    if isinstance(cond, And):
        return all(evaluate_condition(c, truth) for c in cond.children)
    return any(evaluate_condition(c, truth) for c in cond.children)


def condition_text(cond: Condition) -> str:
    """A readable rendering of ``cond`` in the expression language."""
    if isinstance(cond, Atom):
        return cond.text
    if not cond.children:
        return "true" if isinstance(cond, And) else "false"
    joiner = " and " if isinstance(cond, And) else " or "
    parts = []
    for c in cond.children:
        text = condition_text(c)
        parts.append(f"({text})" if isinstance(c, And | Or) and len(c.children) > 1 else text)
    return joiner.join(parts)


__all__ += ["condition_atoms", "condition_text", "evaluate_condition"]


class _Translator:
    """Walks a Python AST under the allow-list and builds sympy / condition trees."""

    def __init__(self, text: str, known: Mapping[str, str] | None, where: str) -> None:
        self.text = text
        self.known = known
        self.where = where

    # -- errors -------------------------------------------------------------------------
    def _segment(self, node: ast.AST) -> str:
        seg = ast.get_source_segment(self.text, node)
        return seg if seg is not None else type(node).__name__

    def _prefix(self) -> str:
        return f"{self.where}: " if self.where else ""

    def forbidden(self, node: ast.AST, what: str) -> ForbiddenExpressionError:
        return ForbiddenExpressionError(
            f"{self._prefix()}expression {self.text!r}: {what} is not allowed "
            f"(offending part: {self._segment(node)!r}); expressions may only use numbers, "
            "names, + - * / **, comparisons, and/or/not and the functions "
            f"{', '.join(sorted(FUNCTIONS))}"
        )

    # -- numeric ------------------------------------------------------------------------
    def number(self, node: ast.AST) -> sympy.Expr:
        if isinstance(node, ast.Constant):
            value = node.value
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise self.forbidden(node, f"the constant {value!r}")
            if isinstance(value, float) and not math.isfinite(value):
                raise self.forbidden(node, "a non-finite number")
            return sympy.Integer(value) if isinstance(value, int) else sympy.Float(value)
        if isinstance(node, ast.Name):
            return self.name(node)
        if isinstance(node, ast.BinOp) and _family(node.op) is not None:
            return self.chain(node)
        if isinstance(node, ast.BinOp):
            op = _BINOPS.get(type(node.op))
            if op is None:
                hint = _OPERATOR_HINTS.get(type(node.op), f"the operator {type(node.op).__name__}")
                raise self.forbidden(node, hint)
            left, right = self.number(node.left), self.number(node.right)
            if isinstance(node.op, ast.Pow) and left.is_Number and right.is_Number and float(left) != 0:
                # sympy evaluates numeric powers exactly: 10**10**10 would never finish.
                digits = abs(float(right)) * abs(math.log10(abs(float(left))))
                if not digits <= 308:
                    raise self.forbidden(node, "a power outside the floating-point range")
            return self._build(node, op, left, right)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                return -self.number(node.operand)
            if isinstance(node.op, ast.UAdd):
                return self.number(node.operand)
            if isinstance(node.op, ast.Not):
                raise self.forbidden(node, "'not' inside an arithmetic expression")
            raise self.forbidden(node, _OPERATOR_HINTS.get(type(node.op), "this operator"))
        if isinstance(node, ast.Call):
            return self.call(node)
        if isinstance(node, ast.Compare | ast.BoolOp):
            raise self.forbidden(node, "a comparison or logical operator where a number is expected")
        raise self.forbidden(node, self._describe(node))

    def chain(self, node: ast.BinOp) -> sympy.Expr:
        """``a + b - c ...`` or ``a * b / c ...``: walk the left spine without recursion."""
        family = _family(node.op)
        spine: list[ast.BinOp] = []
        left: ast.expr = node
        while isinstance(left, ast.BinOp) and _family(left.op) == family:
            spine.append(left)
            left = left.left
        terms = [self.number(left)]
        for op_node in reversed(spine):
            right = self.number(op_node.right)
            if isinstance(op_node.op, ast.Sub):
                right = -right
            elif isinstance(op_node.op, ast.Div):
                right = 1 / right
            terms.append(right)
        return sympy.Add(*terms) if family == "add" else sympy.Mul(*terms)

    def name(self, node: ast.Name) -> sympy.Expr:
        ident = node.id
        if ident.startswith("_"):
            raise self.forbidden(node, f"the name {ident!r} (names may not start with '_')")
        if ident in CONSTANTS:
            return sympy.sympify(CONSTANTS[ident])
        if ident in FUNCTIONS:
            raise self.forbidden(node, f"the function {ident!r} used without a call")
        if self.known is not None and ident != "t" and ident not in self.known:
            raise UnknownSymbolError(
                f"{self._prefix()}expression {self.text!r}: unknown name {ident!r}; "
                f"known names: {known_list([*self.known, 't', *CONSTANTS])}"
            )
        return _symbol(ident)

    def call(self, node: ast.Call) -> sympy.Expr:
        if not isinstance(node.func, ast.Name):
            raise self.forbidden(node.func, "calling anything but a plain function name")
        fname = node.func.id
        if fname.startswith("_"):
            raise self.forbidden(node.func, f"the name {fname!r} (names may not start with '_')")
        if fname not in FUNCTIONS:
            raise UnknownFunctionError(
                f"{self._prefix()}expression {self.text!r}: unknown function {fname!r}; "
                f"allowed functions: {', '.join(sorted(FUNCTIONS))}"
            )
        if node.keywords:
            raise self.forbidden(node.keywords[0], "a keyword argument")
        if any(isinstance(a, ast.Starred) for a in node.args):
            raise self.forbidden(node, "a starred argument")
        fn, counts = FUNCTIONS[fname]
        if len(node.args) not in counts:
            expected = " or ".join(str(c) for c in counts[:2]) + (" or more" if len(counts) > 2 else "")
            raise ExpressionSyntaxError(
                f"{self._prefix()}expression {self.text!r}: {fname}() takes {expected} "
                f"argument(s), got {len(node.args)}"
            )
        args = [self.number(a) for a in node.args]
        return self._build(node, fn, *args)

    def _build(self, node: ast.AST, fn: Callable[..., Any], *args: Any) -> sympy.Expr:
        """``fn(*args)`` as a sympy tree; sympy's own refusals become an ``ExpressionError``
        (e.g. ``max(log(-1), x)``: a complex number is not comparable)."""
        try:
            return sympy.sympify(fn(*args))
        except (ValueError, TypeError, ArithmeticError) as exc:
            raise ExpressionError(
                f"{self._prefix()}expression {_short(self.text)!r}: cannot evaluate "
                f"{_short(self._segment(node), 60)!r} ({exc})"
            ) from None

    @staticmethod
    def _describe(node: ast.AST) -> str:
        names = {
            ast.Attribute: "attribute access",
            ast.Subscript: "subscripting",
            ast.Lambda: "a lambda",
            ast.ListComp: "a comprehension",
            ast.SetComp: "a comprehension",
            ast.DictComp: "a comprehension",
            ast.GeneratorExp: "a generator expression",
            ast.List: "a list",
            ast.Tuple: "a tuple",
            ast.Dict: "a dict",
            ast.Set: "a set",
            ast.IfExp: "a conditional expression",
            ast.NamedExpr: "an assignment expression",
            ast.JoinedStr: "an f-string",
            ast.Await: "await",
            ast.Yield: "yield",
            ast.Starred: "a starred expression",
        }
        return names.get(type(node), f"the construct {type(node).__name__}")

    # -- boolean ------------------------------------------------------------------------
    def condition(self, node: ast.AST, negate: bool = False) -> Condition:
        if isinstance(node, ast.BoolOp):
            kids = tuple(self.condition(v, negate) for v in node.values)
            is_and = isinstance(node.op, ast.And) != negate
            return And(kids) if is_and else Or(kids)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            return self.condition(node.operand, not negate)
        if isinstance(node, ast.Compare):
            atoms: list[Condition] = []
            left_node = node.left
            for op, right_node in zip(node.ops, node.comparators, strict=True):
                atoms.append(self.comparison(left_node, op, right_node, negate))
                left_node = right_node
            if len(atoms) == 1:
                return atoms[0]
            return Or(tuple(atoms)) if negate else And(tuple(atoms))
        if isinstance(node, ast.Constant) and isinstance(node.value, bool):
            truth = node.value != negate
            return And(()) if truth else Or(())
        raise (
            self.forbidden(node, "a non-boolean expression where a condition is expected")
            if not isinstance(node, ast.BinOp | ast.Name | ast.Call | ast.Constant | ast.UnaryOp)
            else ExpressionSyntaxError(
                f"{self._prefix()}expression {self.text!r}: expected a condition (a comparison "
                f"such as 'x >= 0'), got the arithmetic expression {self._segment(node)!r}"
            )
        )

    def comparison(self, left: ast.AST, op: ast.cmpop, right: ast.AST, negate: bool) -> Atom:
        op_text = _OP_TEXT.get(type(op))
        if op_text is None:
            raise self.forbidden(left, f"the comparison {type(op).__name__}")
        if negate:
            op_text = _NEGATED_TEXT[op_text]
        lhs, rhs = self.number(left), self.number(right)
        text = f"{self._segment(left)} {op_text} {self._segment(right)}"
        # s is positive on the side where the comparison holds.
        kind, s = {
            ">=": ("ge", lhs - rhs),
            ">": ("gt", lhs - rhs),
            "<=": ("ge", rhs - lhs),
            "<": ("gt", rhs - lhs),
            "==": ("eq", lhs - rhs),
            "!=": ("ne", lhs - rhs),
        }[op_text]
        return Atom(self._expr(s), kind, text)  # type: ignore[arg-type]

    def _expr(self, sym: sympy.Expr) -> Expression:
        return Expression(str(sym), sympy.sympify(sym))


def _family(op: ast.operator) -> str | None:
    """``"add"`` for ``+ -``, ``"mul"`` for ``* /``, else ``None``."""
    if isinstance(op, ast.Add | ast.Sub):
        return "add"
    if isinstance(op, ast.Mult | ast.Div):
        return "mul"
    return None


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


_FLOAT_MAX = 1.7976931348623157e308


def _check_numbers(sym: sympy.Basic, text: str, where: str) -> None:
    """Every exact number (integer or fraction) in ``sym`` must be within the float range: a
    huge integer, written or made by exact arithmetic (``10**300*10**300``), cannot be
    compiled (Python limits integer-to-text conversion). Floats beyond the range that sympy
    makes by distributing (``1e308*(x + 10)``) are left to the run, which reports them."""
    for number in sym.atoms(sympy.Rational):
        ok = abs(number.p) <= _FLOAT_MAX and number.q <= _FLOAT_MAX
        if not ok:
            raise ExpressionError(
                f"{where + ': ' if where else ''}expression {_short(text)!r}: a number outside the "
                "floating-point range (about ±1.8e308)"
            )


def _short(text: str, limit: int = 80) -> str:
    """``text`` cut to ``limit`` characters for messages."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


_OP_TEXT: dict[type[ast.cmpop], str] = {
    ast.GtE: ">=",
    ast.Gt: ">",
    ast.LtE: "<=",
    ast.Lt: "<",
    ast.Eq: "==",
    ast.NotEq: "!=",
}
_NEGATED_TEXT = {">=": "<", "<=": ">", "==": "!=", "!=": "==", ">": "<=", "<": ">="}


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


def _check_value(sym: sympy.Basic, text: str, where: str, context: str = "") -> None:
    """Reject ``sym`` when it is undefined (division by zero), holds an out-of-range number,
    or is a constant that is not a finite real number; ``context`` ends the message."""
    _check_numbers(sym, text, where)
    prefix = f"{where}: " if where else ""
    if sym.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise ExpressionError(
            f"{prefix}expression {_short(text)!r} is undefined{context} (division by zero?)"
        )
    if sym.free_symbols:
        try:
            never_real = sym.is_extended_real is False
        except RecursionError:  # pragma: no cover - the depth limit keeps trees small
            never_real = False
        if never_real:
            raise ExpressionError(f"{prefix}expression {_short(text)!r} is never a real number{context}")
    else:
        try:
            value = complex(sym.evalf())
        except (TypeError, ValueError, OverflowError, RecursionError):
            value = complex(math.nan)
        if value.imag != 0 or not math.isfinite(value.real):
            shown = f" (it evaluates to {value:.6g})" if math.isfinite(abs(value)) else ""
            raise ExpressionError(
                f"{prefix}expression {_short(text)!r} is not a finite real number{context}{shown}"
            )


def check_with_constants(expr: Expression, constants: Mapping[str, float], where: str = "") -> None:
    """Raise :class:`ExpressionError` when ``expr`` becomes undefined (``x/(a-b)`` with
    ``a = b``), or a constant that is not a finite real number (``log(-k)`` with ``k > 0``),
    once ``constants`` (parameters) are substituted. The message names the expression and
    the constants it uses."""
    used = {k: v for k, v in constants.items() if k in expr.names}
    if not used:
        return
    try:
        sym = expr.substitute(used)
    except RecursionError:
        raise _too_complex(expr.text, where) from None
    shown = ", ".join(f"{k} = {v:.6g}" for k, v in sorted(used.items()))
    _check_value(sym, expr.text, where, f" with {shown}")


__all__ += ["check_with_constants"]


def _too_complex(text: str, where: str) -> ExpressionError:
    return ExpressionError(
        f"{where + ': ' if where else ''}expression {_short(text)!r} is too complex to translate "
        f"(nest it less deeply than {MAX_EXPRESSION_DEPTH} levels)"
    )
