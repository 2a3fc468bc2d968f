"""Python code of sympy expressions over the :mod:`math` module, real-valued: the printer
and the ``lambdify`` of :mod:`hybrid_automata.codegen`'s point functions, and the copy of a
generated function that reads given numbers as globals."""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Any

import sympy
from sympy.printing.pycode import PythonCodePrinter

__all__ = ["lambdify_math", "with_globals"]


class _RealPrinter(PythonCodePrinter):
    """Python/``math`` code with real-only powers: a non-integer power is ``math.pow``, which
    raises on a negative base where Python's ``**`` would return a complex number."""

    def _print_Pow(self, expr: sympy.Pow, rational: bool = False) -> str:
        exp = expr.exp
        if exp.is_Integer or exp in (sympy.S.Half, -sympy.S.Half):
            return str(super()._print_Pow(expr, rational=rational))
        return f"{self._module_format('math.pow')}({self._print(expr.base)}, {self._print(exp)})"


def _real_printer() -> _RealPrinter:
    # The settings lambdify gives its own printers: names as in the module namespace.
    return _RealPrinter(
        {
            "fully_qualified_modules": False,
            "inline": True,
            "allow_unknown_functions": True,
            "user_functions": {},
        }
    )


def lambdify_math(args: list[Any], exprs: Any, cse: Any = False) -> Callable[..., Any]:
    """``sympy.lambdify`` over the :mod:`math` module with :class:`_RealPrinter` (``cse`` as
    for ``lambdify``; no docstring)."""
    return sympy.lambdify(args, exprs, modules=["math"], printer=_real_printer(), cse=cse, docstring_limit=0)


def with_globals(fn: Callable[..., Any], values: dict[str, float]) -> Callable[..., Any]:
    """A copy of generated function ``fn`` whose global names include ``values``."""
    if not values:
        return fn
    namespace = dict(fn.__globals__)
    namespace.update(values)
    return types.FunctionType(fn.__code__, namespace, fn.__name__, fn.__defaults__, fn.__closure__)
