"""Compiled form of an automaton: fast callables for flows, algebraic variables, conditions,
resets and signals.

Parameters are substituted as numbers and every expression is lambdified once. At run time
a :class:`Scope` resolves the names an expression uses at one point ``(t, y)`` of one
location, lazily and with caching: variables, inputs, algebraic variables (explicit,
implicit or plug-in supplied) and signals.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import scipy.optimize

from .errors import SimulationError
from .expressions import Atom, Condition, Expression, condition_atoms, evaluate_condition
from .model import (
    CallableAlgebraic,
    CallableFlow,
    CallableReset,
    Edge,
    FloatArray,
    HybridAutomaton,
    Location,
)

__all__ = ["CompiledAutomaton", "CompiledExpression", "CompiledLocation", "Scope"]

#: Largest residual |g_i(t, x, z)| accepted as a solution of implicit algebraic equations.
_IMPLICIT_RESIDUAL_TOL = 1e-9


class CompiledExpression:
    """An :class:`Expression` with parameters substituted, callable on a :class:`Scope`."""

    __slots__ = ("args", "constant", "fn", "text")

    def __init__(self, expr: Expression, parameters: Mapping[str, float]) -> None:
        self.text = expr.text
        self.args, self.fn = expr.compile(parameters)
        self.constant: float | None = float(self.fn()) if not self.args else None

    def __call__(self, scope: Scope) -> float:
        if self.constant is not None:
            return self.constant
        return float(self.fn(*[scope.get(a) for a in self.args]))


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


class CompiledLocation:
    """Runtime view of one location."""

    def __init__(self, owner: CompiledAutomaton, loc: Location) -> None:
        self.owner = owner
        self.location = loc
        self.name = loc.name
        params = owner.automaton.parameters
        self._flow_fn: Callable[[float, FloatArray], FloatArray] | None = None
        self._flow_exprs: list[CompiledExpression] = []
        if isinstance(loc.flow, CallableFlow):
            self._flow_fn = loc.flow.fn
        else:
            self._flow_exprs = [CompiledExpression(loc.flow[v], params) for v in owner.automaton.variables]
        self._explicit: dict[str, CompiledExpression] = {}
        self._callable_alg: CallableAlgebraic | None = None
        if isinstance(loc.algebraic, CallableAlgebraic):
            self._callable_alg = loc.algebraic
        else:
            self._explicit = {z: CompiledExpression(e, params) for z, e in loc.algebraic.items()}
        self._implicit = loc.implicit
        self._implicit_res: list[CompiledExpression] = []
        self._implicit_guess: FloatArray = np.zeros(0)
        if loc.implicit is not None:
            self._implicit_res = [CompiledExpression(r, params) for r in loc.implicit.residuals]
            self._implicit_guess = np.array(loc.implicit.guess, dtype=float)
        self.invariant = loc.invariant
        self.invariant_atoms = condition_atoms(loc.invariant)
        self.edges: list[tuple[int, Edge]] = list(owner.automaton.outgoing(loc.name))

    # -- names ----------------------------------------------------------------------------
    def resolve(self, name: str, scope: Scope) -> float:
        if name in self._explicit:
            return self._explicit[name](scope)
        if self._callable_alg is not None and name in self._callable_alg.names:
            values = np.asarray(self._callable_alg.fn(scope.t, scope.y), dtype=float)
            for n, v in zip(self._callable_alg.names, values, strict=True):
                scope._cache[n] = float(v)
            return scope._cache[name]
        if self._implicit is not None and name in self._implicit.unknowns:
            self._solve_implicit(scope)
            return scope._cache[name]
        inp = self.owner.inputs.get(name)
        if inp is not None:
            return inp(scope.t)
        sig = self.owner.signals.get(name)
        if sig is not None:
            return float(sig(scope.t, scope.y, self.name))
        raise SimulationError(f"location {self.name!r}: cannot resolve name {name!r}")

    def _solve_implicit(self, scope: Scope) -> None:
        assert self._implicit is not None
        unknowns = self._implicit.unknowns

        def residual(z: FloatArray) -> FloatArray:
            sub = Scope(self, scope.t, scope.y)
            sub._cache.update(scope._cache)
            for n, v in zip(unknowns, z, strict=True):
                sub._cache[n] = float(v)
            return np.array([r(sub) for r in self._implicit_res])

        # Judge a solve by its residual, not by ``success``: MINPACK may report success at a
        # non-root (a minimum of |g|) and failure at an exact root; retry from the model's guess.
        for guess in (self._implicit_guess, np.array(self._implicit.guess, dtype=float)):
            sol = scipy.optimize.root(residual, guess, method="hybr", tol=1e-12)
            fun = np.asarray(sol.fun, dtype=float)
            if np.all(np.isfinite(sol.x)) and np.all(np.abs(fun) <= _IMPLICIT_RESIDUAL_TOL):
                break
        else:
            raise SimulationError(
                f"location {self.name!r}: implicit algebraic equations for "
                f"{', '.join(unknowns)} have no solution at t={scope.t:.9g} (residual "
                f"{float(np.max(np.abs(fun))):.3g} > {_IMPLICIT_RESIDUAL_TOL:g}; {sol.message})"
            )
        self._implicit_guess = np.array(sol.x, dtype=float)
        for n, v in zip(unknowns, sol.x, strict=True):
            scope._cache[n] = float(v)

    # -- activities -----------------------------------------------------------------------
    def flow(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` at ``(t, y)``."""
        if self._flow_fn is not None:
            return np.asarray(self._flow_fn(t, y), dtype=float)
        scope = Scope(self, t, y)
        return np.array([f(scope) for f in self._flow_exprs], dtype=float)

    def value(self, expr: CompiledExpression, t: float, y: FloatArray) -> float:
        return expr(Scope(self, t, y))

    def atom_value(self, atom: Atom, t: float, y: FloatArray, scope: Scope | None = None) -> float:
        """The signed function ``s`` of ``atom`` at ``(t, y)``."""
        fn = self.owner.atom_fn(atom)
        return fn(scope if scope is not None else Scope(self, t, y))

    def algebraic_values(self, t: float, y: FloatArray) -> dict[str, float]:
        scope = Scope(self, t, y)
        return {z: scope.get(z) for z in self.location.algebraic_names}


class CompiledAutomaton:
    """Compiles every expression of ``automaton`` once."""

    def __init__(self, automaton: HybridAutomaton) -> None:
        self.automaton = automaton
        params = automaton.parameters
        self.var_index: dict[str, int] = {v: i for i, v in enumerate(automaton.variables)}
        self.inputs: dict[str, Callable[[float], float]] = {}
        for w in automaton.inputs:
            if isinstance(w.value, Expression):
                ce = CompiledExpression(w.value, params)
                self.inputs[w.name] = _input_from_expression(ce)
            else:
                self.inputs[w.name] = w.value
        self.signals: dict[str, Callable[[float, FloatArray, str], float]] = {
            s.name: s.fn for s in automaton.signals
        }
        self._atom_fns: dict[int, CompiledExpression] = {}
        self.locations: dict[str, CompiledLocation] = {}
        for loc in automaton.locations:
            self.locations[loc.name] = CompiledLocation(self, loc)
        self._resets: dict[int, Any] = {}

    def atom_fn(self, atom: Atom) -> CompiledExpression:
        key = id(atom.s)
        fn = self._atom_fns.get(key)
        if fn is None:
            fn = CompiledExpression(atom.s, self.automaton.parameters)
            self._atom_fns[key] = fn
        return fn

    def apply_reset(self, edge_index: int, t: float, y: FloatArray) -> FloatArray:
        """State after firing edge ``edge_index`` from ``(t, y)``; unassigned variables keep
        their value, and every assignment reads the state before the jump."""
        edge = self.automaton.edges[edge_index]
        if isinstance(edge.reset, CallableReset):
            out = np.asarray(edge.reset.fn(t, y.copy()), dtype=float)
            if out.shape != y.shape:
                raise SimulationError(
                    f"edge {edge_index}: plug-in reset returned shape {out.shape}, expected {y.shape}"
                )
            return out
        compiled = self._resets.get(edge_index)
        if compiled is None:
            compiled = [
                (self.var_index[v], CompiledExpression(e, self.automaton.parameters))
                for v, e in edge.reset.items()
            ]
            self._resets[edge_index] = compiled
        scope = Scope(self.locations[edge.source], t, y)
        new = y.copy()
        for idx, expr in compiled:
            new[idx] = expr(scope)
        return new

    def holds(self, location: str, cond: Condition, t: float, y: FloatArray, tol: float = 0.0) -> bool:
        """Whether ``cond`` holds at ``(t, y)`` in ``location`` (boundary widened by ``tol``)."""
        loc = self.locations[location]
        scope = Scope(loc, t, y)
        return evaluate_condition(cond, lambda a: a.holds(loc.atom_value(a, t, y, scope), tol))

    def signal_value(self, name: str, t: float, y: FloatArray, location: str) -> float:
        """Value of any name (variable, input, algebraic variable or signal) at a point."""
        return Scope(self.locations[location], t, y).get(name)

    def evaluate(self, expr: Expression, t: float, y: FloatArray, location: str) -> float:
        ce = CompiledExpression(expr, self.automaton.parameters)
        return ce(Scope(self.locations[location], t, y))


def _input_from_expression(ce: CompiledExpression) -> Callable[[float], float]:
    def value(t: float) -> float:
        return float(ce.fn(*[t for _ in ce.args])) if ce.args else float(ce.constant or 0.0)

    return value
