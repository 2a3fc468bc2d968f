"""Expressions compiled for one-point evaluation, and the lazy name resolver of a point.

A :class:`Scope` resolves names one at a time at a point ``(t, y)`` of one location, lazily and
with caching (the location resolves what is not a variable or ``t``:
:meth:`~hybrid_automata.runtime.CompiledLocation.resolve`).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import sympy

from .code_cache import compile_vector
from .codegen import Output
from .errors import EvaluationError
from .expressions import Expression
from .model import FloatArray

if TYPE_CHECKING:
    from .runtime import CompiledLocation

__all__ = ["CompiledExpression", "Scope"]


class CompiledExpression:
    """An :class:`Expression` with parameters substituted, callable on a :class:`Scope`.

    Calling the object evaluates it at one point with real-valued ``math`` semantics and
    raises :class:`~hybrid_automata.errors.EvaluationError` on an arithmetic failure; the
    result may still be ``nan`` (e.g. ``inf - inf``): callers that need a sign check it.
    ``fn`` is the numpy version (the values of ``args`` positionally, floats or arrays)."""

    __slots__ = ("_fn", "_scalar", "_sym", "args", "constant", "text")

    def __init__(self, expr: Expression, parameters: Mapping[str, float]) -> None:
        self.text = expr.text
        self._sym = expr.substitute(parameters)
        self.args: tuple[str, ...] = tuple(sorted(str(s) for s in self._sym.free_symbols))
        self._fn: Callable[..., Any] | None = None
        self._scalar = compile_vector([Output("expression", expr.text, self._sym)], self.args)
        self.constant: float | None = None
        if not self.args:
            with contextlib.suppress(EvaluationError):  # raised again where it is evaluated
                self.constant = self.at(0.0, [])

    @property
    def fn(self) -> Callable[..., Any]:
        if self._fn is None:
            self._fn = sympy.lambdify(
                [sympy.Symbol(a, real=True) for a in self.args], self._sym, modules=["numpy"], dummify=True
            )
        return self._fn

    def __call__(self, scope: Scope) -> float:
        if self.constant is not None:
            return self.constant
        return self.at(scope.t, [scope.get(a) for a in self.args])

    def at(self, t: float, values: list[float]) -> float:
        """Value for the values of :attr:`args` (in order; ``t`` among them if used)."""
        return float(self._scalar.point(t, values, [])[0])


class Scope:
    """Values of names at one point ``(t, y)`` of one location, computed on demand."""

    __slots__ = ("_cache", "loc", "t", "y")

    def __init__(self, loc: CompiledLocation, t: float, y: FloatArray) -> None:
        self.loc = loc
        self.t = t
        self.y = y
        self._cache: dict[str, float] = {}

    def get(self, name: str) -> float:
        if name == "t":
            return self.t
        idx = self.loc.owner.var_index.get(name)
        if idx is not None:
            return float(self.y[idx])
        if name in self._cache:
            return self._cache[name]
        value = self.loc.resolve(name, self)
        self._cache[name] = value
        return value
