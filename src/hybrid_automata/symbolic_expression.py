"""A checked real-valued expression (:class:`Expression`): its sympy tree, substitution of
numbers and compilation to a numpy callable."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import sympy
from sympy.core.function import Application

from .errors import ExpressionError
from .expression_checks import _FLOAT_MAX, _short

__all__ = ["Expression", "OutOfRangeError", "in_float_range", "replace_numbers"]


class OutOfRangeError(ExpressionError):
    """A function would be applied to a number outside the floating-point range."""


def in_float_range(arg: sympy.Basic) -> bool:
    """Whether a constant ``arg`` is within the floating-point range (or not a plain number,
    which the value checks report)."""
    try:
        value = complex(arg if arg.is_Number else arg.evalf(15))
    except (TypeError, ValueError, OverflowError):
        return True
    return abs(value) <= _FLOAT_MAX


def replace_numbers(expr: sympy.Basic, rule: Mapping[sympy.Basic, sympy.Basic]) -> sympy.Basic:
    """``expr.xreplace(rule)``, built the same way (each changed node rebuilt from its new
    arguments, so sympy evaluates what it evaluates there), except that a function whose
    argument becomes a constant outside the floating-point range raises
    :class:`OutOfRangeError`: sympy evaluates such a call with unbounded exponents and no
    end in sight (``sinh(cosh(k))`` with ``k = 1e6`` takes a minute, with ``1e12`` it
    exhausts memory), where the run's double arithmetic would only overflow. Nodes are
    rebuilt innermost first, so each check evaluates a function of in-range numbers."""
    if not rule:
        return expr
    return _replace(expr, rule)[0]


def _replace(node: sympy.Basic, rule: Mapping[sympy.Basic, sympy.Basic]) -> tuple[sympy.Basic, bool]:
    hit = rule.get(node)
    if hit is not None:
        return hit, True
    args = []
    changed = False
    for a in node.args:
        if isinstance(a, sympy.Basic):
            new, moved = _replace(a, rule)
            args.append(new)
            changed |= moved
        else:
            args.append(a)
    if not changed:
        return node, False
    if isinstance(node, Application):
        for a in args:
            if not a.free_symbols and not in_float_range(a):
                raise OutOfRangeError(
                    f"{node.func}() of a value outside the floating-point range ({_short(str(a), 60)})"
                )
    return node.func(*args), True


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
        # (a Symbol's name is its text: ``str`` would run sympy's printer for each)
        return frozenset(s.name if type(s) is sympy.Symbol else str(s) for s in self.sym.free_symbols)

    def substitute(self, values: Mapping[str, float]) -> sympy.Expr:
        """Return ``sym`` with the named symbols replaced by numbers (:func:`replace_numbers`:
        :class:`OutOfRangeError`, naming this expression, where a function's argument becomes
        a number outside the floating-point range)."""
        repl = {_symbol(k): sympy.Float(v) for k, v in values.items() if k in self.names}
        if not repl:
            return self.sym
        try:
            return replace_numbers(self.sym, repl)
        except OutOfRangeError as exc:
            raise OutOfRangeError(f"expression {_short(self.text)!r}: {exc}") from None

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
