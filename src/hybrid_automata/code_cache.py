"""Compiled vector functions shared across requests: one generated code per shape.

:func:`compile_vector` is the way the runtime gets a :class:`~hybrid_automata.codegen.
VectorFunction`. Requests with equal expressions share one function (a bounded process-wide
cache), and so do requests whose expressions differ only in their floating-point numbers: a
model's parameters are substituted as numbers, and a campaign varies them. The numbers become
placeholders (:func:`abstract_numbers`), the code is generated once per shape, and each
request binds its own numbers (:meth:`~hybrid_automata.codegen.VectorFunction.bind`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

import sympy

from .codegen import Output, VectorFunction, check_defined_outputs

__all__ = ["abstract_numbers", "compile_vector"]


@functools.lru_cache(maxsize=1024)
def _compile_cached(
    outputs: tuple[Output, ...],
    variables: tuple[str, ...],
    definitions: tuple[tuple[str, sympy.Expr], ...],
    where: str,
    constants: tuple[str, ...] = (),
) -> VectorFunction:
    return VectorFunction(outputs, variables, definitions, where, constants)


def compile_vector(
    outputs: Sequence[Output],
    variables: Sequence[str],
    definitions: Sequence[tuple[str, sympy.Expr]] = (),
    where: str = "",
) -> VectorFunction:
    """A :class:`VectorFunction`, shared by every request with equal outputs, variables,
    definitions and context (a bounded process-wide cache: repeated runs of one model, or
    models that differ elsewhere, compile each function once).

    Expressions that differ only in their numbers (a model's parameters are substituted as
    numbers, and a campaign varies them) share the generated code: the numbers become
    placeholders (:func:`abstract_numbers`), the code is generated once per shape and each
    request binds its own numbers (:meth:`VectorFunction.bind`), which gives the same values
    as code with the numbers written in."""
    key = (tuple(outputs), tuple(variables), tuple(definitions), where)
    hit = _EXACT.get(key)
    if hit is not None:
        return hit
    shape, shape_defs, values = abstract_numbers(key[0], key[2])
    fn: VectorFunction | None = None
    if values:
        check_defined_outputs(outputs, definitions, where)  # the shape has no numbers to check
        try:
            fn = _compile_cached(shape, key[1], shape_defs, where, tuple(values)).bind(key[0], key[2], values)
        except Exception:  # a shape the printers refuse: generate the code with the numbers in
            fn = None
    if fn is None:
        fn = _compile_cached(key[0], key[1], key[2], where)
    if len(_EXACT) >= 4096:
        _EXACT.clear()
    _EXACT[key] = fn
    return fn


#: Compiled functions by their exact expressions (numbers included).
_EXACT: dict[Any, VectorFunction] = {}


def abstract_numbers(
    outputs: tuple[Output, ...], definitions: tuple[tuple[str, sympy.Expr], ...]
) -> tuple[tuple[Output, ...], tuple[tuple[str, sympy.Expr], ...], dict[str, float]]:
    """``outputs`` and ``definitions`` with each distinct floating-point number replaced by a
    placeholder symbol ``_k0``, ``_k1``, ... (in order of first appearance), and the numbers by
    placeholder. Exponents stay numbers (the printer writes integer and half powers its own
    way), and so do integers and rationals (part of an expression's shape)."""
    found: dict[float, sympy.Symbol] = {}
    values: dict[str, float] = {}

    def walk(expr: sympy.Basic) -> None:
        if isinstance(expr, sympy.Float):
            value = float(expr)
            if value not in found and math.isfinite(value):
                name = f"_k{len(found)}"
                found[value] = sympy.Symbol(name, real=True)
                values[name] = value
            return
        if isinstance(expr, sympy.Pow):
            walk(expr.base)
            return
        for arg in expr.args:
            walk(arg)

    for o in outputs:
        walk(o.sym)
    for _, expr in definitions:
        walk(expr)
    if not found:
        return outputs, definitions, {}

    def replace(expr: sympy.Basic) -> sympy.Basic:
        if isinstance(expr, sympy.Float):
            return found.get(float(expr), expr)
        if isinstance(expr, sympy.Pow):
            return sympy.Pow(replace(expr.base), expr.exp, evaluate=False)
        if not expr.args:
            return expr
        args = [replace(a) for a in expr.args]
        try:  # unevaluated: the tree keeps its shape (no re-sorting around the placeholders)
            return expr.func(*args, evaluate=False)
        except TypeError:  # a class without that option (a Piecewise branch)
            return expr.func(*args)

    try:
        shape = tuple(Output(o.label, o.text, replace(o.sym)) for o in outputs)
        shape_defs = tuple((n, replace(e)) for n, e in definitions)
    except Exception:  # sympy may refuse a rebuilt tree: compile the numbers in
        return outputs, definitions, {}
    return shape, shape_defs, values
