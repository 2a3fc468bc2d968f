"""Compilation of a spec's texts: expressions and conditions parsed against the names in
scope and checked with the finite parameters as constants (problems reported at their path),
and signals compiled into functions ``fn(t, y, location) -> float``."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

from ..errors import ExpressionError
from ..expressions import (
    Condition,
    Expression,
    check_with_constants,
    condition_atoms,
    parse_condition,
    parse_expression,
)
from ..model import FloatArray, Input, Signal
from .diagnostics import ErrorCollector
from .yaml_source import Path

__all__ = ["ExpressionCompiler", "compile_signals"]


class ExpressionCompiler:
    """Parses and checks the expressions and conditions of one spec; a text that fails is
    reported to ``errors`` at its path and yields ``None``."""

    def __init__(self, parameters: Mapping[str, float], errors: ErrorCollector) -> None:
        self.parameters = parameters
        self.err = errors

    def _constants(self) -> dict[str, float]:
        return {k: v for k, v in self.parameters.items() if math.isfinite(v)}

    def expression(self, text: str | float, known: set[str], path: Path) -> Expression | None:
        try:
            expr = parse_expression(text, sorted(known), "")
            check_with_constants(expr, self._constants())
            return expr
        except ExpressionError as exc:
            self.err.add(path, str(exc))
            return None

    def condition(self, text: str | bool, known: set[str], path: Path) -> Condition | None:
        try:
            cond = parse_condition(text, sorted(known), "")
            for atom in condition_atoms(cond):
                check_with_constants(Expression(atom.text, atom.s.sym), self._constants())
            return cond
        except ExpressionError as exc:
            self.err.add(path, str(exc))
            return None


def _time_function(fn: Callable[..., Any], n_args: int) -> Callable[[float], float]:
    """``w(t)`` from a lambdified input whose only possible argument is ``t``."""

    def value(t: float) -> float:
        return float(fn(*([t] * n_args)))

    return value


def compile_signals(
    exprs: Mapping[str, Expression],
    params: Mapping[str, float],
    variables: list[str],
    inputs: Mapping[str, Input],
) -> tuple[Signal, ...]:
    """Compile each signal into ``fn(t, y, location) -> float`` (earlier signals callable)."""
    index = {v: i for i, v in enumerate(variables)}
    input_fns: dict[str, Callable[[float], float]] = {}
    for name, w in inputs.items():
        assert isinstance(w.value, Expression)
        args, fn = w.value.compile(params)
        input_fns[name] = _time_function(fn, len(args))
    compiled: dict[str, Callable[[float, FloatArray, str], float]] = {}
    out: list[Signal] = []
    for name, expr in exprs.items():
        args, fn = expr.compile(params)

        def value(
            t: float, y: FloatArray, location: str, fn: Any = fn, args: tuple[str, ...] = args
        ) -> float:
            vals: list[float] = []
            for a in args:
                if a == "t":
                    vals.append(t)
                elif a in index:
                    vals.append(float(y[index[a]]))
                elif a in input_fns:
                    vals.append(input_fns[a](t))
                else:
                    vals.append(compiled[a](t, y, location))
            return float(fn(*vals))

        compiled[name] = value
        out.append(Signal(name, value, description=expr.text))
    return tuple(out)
