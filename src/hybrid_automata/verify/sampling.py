"""The values of names on the checked points of one run, computed once per run.

The points are a :class:`~hybrid_automata.verify.sample_grid.SampleGrid` (re-exported here).

:class:`SignalTable` evaluates names, expressions and atoms over the whole grid: variables
and ``t`` are columns, explicit algebraic variables and every expression are lambdified
numpy calls on arrays, and only opaque callables (plug-in signals, callable or implicit
algebraic variables, inputs) are called point by point, once per point and name. Values are
cached, so every property of a run shares them. :class:`RunSignals` keeps one table per
resolution for one run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import HybridAutomatonError
from ..expressions import Atom, Expression
from ..model import FloatArray
from ..runtime import CompiledAutomaton, CompiledExpression, Scope
from ..trajectory import Trajectory
from .sample_grid import SampleGrid

__all__ = ["EvaluationFailure", "RunSignals", "SampleGrid", "SignalTable", "atom_robustness", "compiled"]

_LAMBDAS: dict[Any, tuple[tuple[str, ...], Any]] = {}


def compiled(expr: Expression) -> tuple[tuple[str, ...], Any]:
    """``(argument names, numpy function)`` of ``expr`` with nothing substituted (parameters
    and constants are arguments too), lambdified once per process and expression."""
    key = expr.sym  # sympy caches its hash: no printing per lookup
    hit = _LAMBDAS.get(key)
    if hit is None:
        hit = expr.compile({})
        if len(_LAMBDAS) > 4096:
            _LAMBDAS.clear()
        _LAMBDAS[key] = hit
    return hit


class EvaluationFailure(Exception):
    """A name or expression cannot be evaluated at sample ``index`` (the first one)."""

    def __init__(self, index: int, message: str) -> None:
        super().__init__(message)
        self.index = index


_ERRORS = (HybridAutomatonError, ArithmeticError, ValueError, TypeError)


@dataclass
class SignalTable:
    """Values over one :class:`SampleGrid` of one run, computed on demand and cached.

    Names are resolved location by location (``name_in``); a name that cannot be resolved
    raises :class:`EvaluationFailure` at the first sample concerned."""

    grid: SampleGrid
    ca: CompiledAutomaton
    _per_loc: dict[tuple[str, int], FloatArray] = field(default_factory=dict)
    _names: dict[str, FloatArray] = field(default_factory=dict)
    _exprs: dict[tuple[Any, ...], FloatArray] = field(default_factory=dict)
    _scopes: dict[int, Scope] = field(default_factory=dict)
    _masks: dict[int, NDArray[np.bool_]] = field(default_factory=dict)
    #: Per-point name resolutions made (plug-in signals etc.), for benchmarks and tests.
    point_calls: int = 0

    def mask(self, k: int) -> NDArray[np.bool_]:
        """Samples where location ``k`` (index into ``grid.locations``) is active."""
        m = self._masks.get(k)
        if m is None:
            m = self.grid.loc == k
            self._masks[k] = m
        return m

    def name(self, name: str) -> FloatArray:
        """Values of a name (variable, ``t``, algebraic variable, input or signal)."""
        hit = self._names.get(name)
        if hit is not None:
            return hit
        g = self.grid
        idx = self.ca.var_index.get(name)
        if name == "t":
            out = g.t
        elif idx is not None:
            out = g.y[:, idx]
        else:
            out = np.full(len(g), np.nan)
            failure: EvaluationFailure | None = None
            for k in range(len(g.locations)):
                mask = self.mask(k)
                if not mask.any():
                    continue
                try:
                    out[mask] = self.name_in(name, k)
                except EvaluationFailure as exc:
                    if failure is None or exc.index < failure.index:
                        failure = exc
            if failure is not None:
                raise failure
        self._names[name] = out
        return out

    def name_in(self, name: str, k: int) -> FloatArray:
        """Values of ``name`` on the samples of location ``k``."""
        key = (name, k)
        hit = self._per_loc.get(key)
        if hit is not None:
            return hit
        mask = self.mask(k)
        if name == "t" or name in self.ca.var_index or name in self._names:
            out = self.name(name)[mask]
        else:
            cl = self.ca.locations[self.grid.locations[k]]
            explicit = getattr(cl, "_explicit", {})
            out = self._compiled_in(explicit[name], k) if name in explicit else self._points(name, cl, mask)
        self._per_loc[key] = out
        return out

    def _points(self, name: str, cl: Any, mask: NDArray[np.bool_]) -> FloatArray:
        where = np.flatnonzero(mask)
        if len(where) and cl.owner.signal_grids.get(name) is not None:
            values = cl.signal_grid(name, self.grid.t[where], self.grid.y[where].T)
            if values is not None:  # one call of the signal's grid function
                return np.asarray(values, dtype=float)
        out = np.empty(len(where))
        for n, i in enumerate(where):
            scope = self._scopes.get(int(i))
            if scope is None:
                scope = Scope(cl, float(self.grid.t[i]), self.grid.y[i])
                self._scopes[int(i)] = scope
            try:
                out[n] = scope.get(name)
            except _ERRORS as exc:
                raise EvaluationFailure(int(i), str(exc)) from None
            self.point_calls += 1
        return out

    def _compiled_in(self, ce: CompiledExpression, k: int) -> FloatArray:
        mask = self.mask(k)
        n = int(mask.sum())
        if ce.constant is not None:
            return np.full(n, ce.constant)
        args = [self.name_in(a, k) for a in ce.args]
        with np.errstate(all="ignore"):
            try:
                value = np.asarray(ce.fn(*args), dtype=float)
            except _ERRORS as exc:
                raise EvaluationFailure(int(np.flatnonzero(mask)[0]), str(exc)) from None
        return np.broadcast_to(value, (n,)).astype(float)

    def expression(
        self, expr: Expression, constants: Mapping[str, float], k: int | None = None
    ) -> FloatArray:
        """Values of ``expr`` (parameters and ``constants`` substituted) over the grid, or on
        the samples of location ``k`` only."""
        used = tuple(sorted((c, float(v)) for c, v in constants.items() if c in expr.names))
        key = (expr.sym, used, k)  # sympy caches its hash: no printing per lookup
        hit = self._exprs.get(key)
        if hit is not None:
            return hit
        args, fn = compiled(expr)
        params = self.ca.automaton.parameters
        n = len(self.grid) if k is None else int(self.mask(k).sum())
        cols: list[Any] = []
        failure: EvaluationFailure | None = None
        for a in args:
            if a in constants:
                cols.append(float(constants[a]))
            elif a in params and a not in self.ca.var_index:
                cols.append(float(params[a]))
            else:
                try:
                    cols.append(self.name(a) if k is None else self.name_in(a, k))
                except EvaluationFailure as exc:
                    if failure is None or exc.index < failure.index:
                        failure = exc
        if failure is not None:
            raise failure
        with np.errstate(all="ignore"):
            try:
                out = np.broadcast_to(np.asarray(fn(*cols), dtype=float), (n,)).astype(float)
            except _ERRORS as exc:
                first = 0 if k is None else int(np.flatnonzero(self.mask(k))[0])
                raise EvaluationFailure(first, str(exc)) from None
        self._exprs[key] = out
        return out

    def atom(self, atom: Atom, constants: Mapping[str, float], k: int | None = None) -> FloatArray:
        """The atom's signed function ``s`` (positive where it holds)."""
        return self.expression(atom.s, constants, k)


def atom_robustness(atom: Atom, s: FloatArray) -> FloatArray:
    """Space robustness of an atom from its signed function: ``s`` for ``>=``/``>``,
    ``-|s|`` for ``==``, ``|s|`` for ``!=``."""
    if atom.kind in ("ge", "gt"):
        return s
    return -np.abs(s) if atom.kind == "eq" else np.abs(s)


@dataclass
class RunSignals:
    """Every :class:`SignalTable` of one run, one per resolution ``(points, max_dt)``."""

    traj: Trajectory
    ca: CompiledAutomaton
    tables: dict[tuple[int, float | None], SignalTable] = field(default_factory=dict)

    def table(self, points: int = 100, max_dt: float | None = None) -> SignalTable:
        key = (points, max_dt)
        tab = self.tables.get(key)
        if tab is None:
            tab = SignalTable(SampleGrid.build(self.traj, points, max_dt), self.ca)
            self.tables[key] = tab
        return tab
