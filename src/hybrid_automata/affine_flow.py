"""Flows affine in the state, evaluated as one matrix product.

A flow ``f(t, y) = A y + r(t, w, ...)`` with a constant matrix ``A`` (parameters substituted,
expression inputs and explicit algebraic variables substituted) is evaluated as ``A @ y``
plus the compiled remainder ``r``, when the automaton has at least
:data:`AFFINE_MIN_VARIABLES` variables: there one numpy product costs less than the scalar
code of every right-hand side (``python benchmarks/bench_engine.py --per-call``). Products
by the coefficients are the scalar code's; only the order of the sums may differ, by
rounding.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy
from sympy.solvers.solveset import NonlinearError

from .codegen import Output
from .model import FloatArray

__all__ = ["AFFINE_MIN_VARIABLES", "affine_rows", "affine_rows_with_constants", "affine_split"]

#: Fewest state variables for which an affine flow is evaluated as a matrix product.
AFFINE_MIN_VARIABLES = 16


def _substitute(expr: sympy.Expr, values: dict[str, sympy.Expr]) -> sympy.Expr:
    repl = {s: values[str(s)] for s in expr.free_symbols if str(s) in values}
    return expr.xreplace(repl) if repl else expr


def affine_split(
    outputs: Sequence[Output],
    variables: Sequence[str],
    definitions: Sequence[tuple[str, sympy.Expr]],
) -> tuple[FloatArray, list[Output]] | None:
    """``(A, remainder outputs)`` with ``outputs = A @ y + remainder``, or ``None`` when the
    outputs are not affine in ``variables`` with constant coefficients (or too few).
    Cached per process, like the compiled functions (``A`` is read-only)."""
    if len(variables) < AFFINE_MIN_VARIABLES:
        return None
    return _split_cached(tuple(outputs), tuple(variables), tuple(definitions))


@functools.lru_cache(maxsize=256)
def _split_cached(
    outputs: tuple[Output, ...],
    variables: tuple[str, ...],
    definitions: tuple[tuple[str, sympy.Expr], ...],
) -> tuple[FloatArray, list[Output]] | None:
    defined: dict[str, sympy.Expr] = {}
    for name, expr in definitions:
        defined[name] = _substitute(expr, defined)
    full = [_substitute(o.sym, defined) for o in outputs]
    by_name = {str(s): s for e in full for s in e.free_symbols}
    symbols = [by_name.get(v, sympy.Symbol(v, real=True)) for v in variables]
    try:
        A, B = sympy.linear_eq_to_matrix(full, symbols)
    except (NonlinearError, ValueError, TypeError):
        return None
    entries = A.todok()  # the nonzero coefficients
    if not all(a.is_Number for a in entries.values()):
        return None
    matrix = np.zeros((len(outputs), len(variables)))
    for (i, j), a in entries.items():
        matrix[i, j] = float(a)
    matrix.flags.writeable = False
    rest = [Output(o.label, o.text, -b) for o, b in zip(outputs, B, strict=True)]
    return matrix, rest


def affine_rows(
    exprs: tuple[sympy.Expr, ...],
    variables: tuple[str, ...],
    parameters: Mapping[str, float] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(C, e, affine)`` with ``expr_i = C[i] . y + e[i] t + const`` for each ``expr_i`` of
    ``affine[i]`` (a bool array): the expressions whose only names are the variables, ``t`` and
    ``parameters``, with coefficients that are numbers once the parameters' values are put in
    (and finite). Other rows of ``C`` and ``e`` are zero; the arrays are read-only.

    The symbolic work is done once per process and expressions: the coefficients are compiled
    as a function of the parameters (:func:`_coefficients`), so models that differ only in
    their parameters' values (a campaign's examples) cost one call of it."""
    C, e, _, affine = affine_rows_with_constants(exprs, variables, parameters)
    return C, e, affine


def affine_rows_with_constants(
    exprs: tuple[sympy.Expr, ...],
    variables: tuple[str, ...],
    parameters: Mapping[str, float] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`affine_rows` with the constants: ``(C, e, d, affine)``, ``expr_i = C[i] . y +
    e[i] t + d[i]`` where ``affine[i]`` (``d`` zero elsewhere, and ``nan`` where the
    constant is undefined at these parameters, as ``-1/c`` at ``c = 0``)."""
    names = tuple(sorted(parameters)) if parameters else ()
    rows = _coefficients(exprs, variables, names)
    values = [float(parameters[k]) for k in names] if parameters else []
    C = np.zeros((len(exprs), len(variables)))
    e = np.zeros(len(exprs))
    d = np.zeros(len(exprs))
    affine = np.zeros(len(exprs), dtype=bool)
    for i, fn, constant in rows:
        try:
            row = np.array(fn(*values), dtype=float)
        except (ArithmeticError, ValueError, TypeError):  # 1/k at k = 0: nothing is known
            continue
        if np.isfinite(row).all():
            C[i], e[i], affine[i] = row[:-1], row[-1], True
            try:
                d[i] = float(constant(*values))
            except (ArithmeticError, ValueError, TypeError):  # the atom is undefined there
                d[i] = math.nan
    for array in (C, e, d, affine):
        array.flags.writeable = False
    return C, e, d, affine


@functools.lru_cache(maxsize=1024)
def _coefficients(
    exprs: tuple[sympy.Expr, ...], variables: tuple[str, ...], parameters: tuple[str, ...]
) -> tuple[tuple[int, Callable[..., Sequence[float]], Callable[..., float]], ...]:
    """For each expression affine in the variables and ``t`` with coefficients that read only
    the ``parameters``: its index and a function of the parameters' values giving its
    coefficients ``(C[i], e[i])``, and one giving its constant ``d[i]``."""
    allowed = set(variables) | {"t"}
    constant = set(parameters)
    args = [sympy.Symbol(k, real=True) for k in parameters]
    out: list[tuple[int, Callable[..., Sequence[float]], Callable[..., float]]] = []
    for i, expr in enumerate(exprs):
        names = {str(s) for s in expr.free_symbols}
        if not names <= allowed | constant:
            continue
        by_name = {str(s): s for s in expr.free_symbols}
        symbols = [by_name.get(v, sympy.Symbol(v, real=True)) for v in (*variables, "t")]
        try:
            A, b = sympy.linear_eq_to_matrix([expr], symbols)
        except (NonlinearError, ValueError, TypeError):
            continue
        row = list(A.row(0))  # expr = A . (y, t) - b
        if not all({str(s) for s in a.free_symbols} <= constant for a in row):
            continue  # a coefficient that reads a variable: not affine
        if any(a.has(sympy.I, sympy.zoo, sympy.nan, sympy.oo, -sympy.oo) for a in row):
            continue
        coefficients = sympy.lambdify(args, row, modules="math")
        out.append((i, coefficients, sympy.lambdify(args, -b[0], modules="math")))
    return tuple(out)
