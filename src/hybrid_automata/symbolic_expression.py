"""A checked real-valued expression (:class:`Expression`): its sympy tree, substitution of
numbers and compilation to a numpy callable."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import sympy

__all__ = ["Expression"]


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
