"""Compiled form of an automaton: fast callables for flows, algebraic variables, conditions,
resets and signals.

Parameters are substituted as numbers. Each location compiles, on first use, one function
for its whole flow vector and one for the signed functions of all the distinct atoms of its
outgoing guards and its invariant (:mod:`hybrid_automata.codegen`: sympy ``cse`` and
``lambdify``; expression inputs and explicit algebraic variables become intermediates of the
generated code). Names the generated code cannot compute (plug-in signals and algebraic
variables, callable inputs, implicit algebraic variables) are evaluated once per point and
passed in. Locations are compiled lazily: :attr:`CompiledAutomaton.locations` compiles a
location the first time it is looked up.

A :class:`~hybrid_automata.scope.Scope` resolves names one at a time at a point ``(t, y)`` of
one location, lazily and with caching; it serves the per-expression paths (``value``,
``holds``, ``signal_value``, implicit equations). The externals of the compiled functions
come from :mod:`hybrid_automata.externals`.

Arithmetic failures (division by zero, overflow, ``log`` of a negative number, ``acos(2)``,
complex or ``nan`` results where a condition needs a sign) raise
:class:`~hybrid_automata.errors.EvaluationError` naming the expression and the point.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator, Mapping
from typing import Any

import numpy as np
import scipy.optimize
import sympy

from .codegen import VectorFunction
from .errors import EvaluationError, SimulationError
from .expressions import Atom, Condition, Expression, condition_atoms, evaluate_condition
from .externals import ExternalValues
from .location_functions import LocationFunctions
from .model import (
    CallableAlgebraic,
    CallableFlow,
    Edge,
    FloatArray,
    HybridAutomaton,
    Location,
)
from .resets import CompiledResets
from .scope import CompiledExpression, Scope

__all__ = ["CompiledAutomaton", "CompiledExpression", "CompiledLocation", "LazyLocations", "Scope"]

#: Largest residual |g_i(t, x, z)| accepted as a solution of implicit algebraic equations.
_IMPLICIT_RESIDUAL_TOL = 1e-9



class CompiledLocation:
    """Runtime view of one location.

    Whole-location functions (compiled on first use): :meth:`flow` / :meth:`flow_grid`, and
    :attr:`atoms` with :meth:`atom_slot`, :meth:`atom_values` and :meth:`atom_values_grid`.
    """

    def __init__(self, owner: CompiledAutomaton, loc: Location) -> None:
        self.owner = owner
        self.location = loc
        self.name = loc.name
        self._flow_fn: Callable[[float, FloatArray], FloatArray] | None = (
            loc.flow.fn if isinstance(loc.flow, CallableFlow) else None
        )
        self._callable_alg: CallableAlgebraic | None = (
            loc.algebraic if isinstance(loc.algebraic, CallableAlgebraic) else None
        )
        self._explicit_exprs: Mapping[str, Expression] = (
            {} if isinstance(loc.algebraic, CallableAlgebraic) else loc.algebraic
        )
        self._explicit: dict[str, CompiledExpression] = {}
        self._implicit = loc.implicit
        #: Plug-in signals, algebraic variables and callable inputs at a point or over a grid.
        self.externals = ExternalValues(self)
        self._implicit_res: list[CompiledExpression] | None = None
        self._implicit_guess: FloatArray = (
            np.array(loc.implicit.guess, dtype=float) if loc.implicit is not None else np.zeros(0)
        )
        self.invariant = loc.invariant
        self.invariant_atoms = condition_atoms(loc.invariant)
        self.edges: list[tuple[int, Edge]] = list(owner.automaton.outgoing(loc.name))
        self._functions: LocationFunctions | None = None

    @property
    def functions(self) -> LocationFunctions:
        """The compiled whole-location functions (built on first use)."""
        if self._functions is None:
            self._functions = LocationFunctions(self)
        return self._functions

    # -- names ----------------------------------------------------------------------------
    def resolve(self, name: str, scope: Scope) -> float:
        expr = self._explicit_exprs.get(name)
        if expr is not None:
            ce = self._explicit.get(name)
            if ce is None:
                ce = self._explicit[name] = CompiledExpression(expr, self.owner.automaton.parameters)
            return ce(scope)
        if self._callable_alg is not None and name in self._callable_alg.names:
            alg = self._callable_alg
            values = self._call_plugin(alg.description, lambda: alg.fn(scope.t, scope.y), scope)
            values = np.asarray(values, dtype=float)
            for n, v in zip(alg.names, values, strict=True):
                scope._cache[n] = float(v)
            return scope._cache[name]
        if self._implicit is not None and name in self._implicit.unknowns:
            self._solve_implicit(scope)
            return scope._cache[name]
        inp = self.owner.inputs.get(name)
        if inp is not None:
            return self._call_plugin(f"input {name!r}", lambda: inp(scope.t), scope)
        sig = self.owner.signals.get(name)
        if sig is not None:
            return self._call_plugin(f"signal {name!r}", lambda: sig(scope.t, scope.y, self.name), scope)
        raise SimulationError(f"location {self.name!r}: cannot resolve name {name!r}")

    def _call_plugin(self, what: str, call: Callable[[], Any], scope: Scope) -> Any:
        """Call a plug-in callable; its arithmetic failures become an EvaluationError."""
        return self.externals.call(what, call, scope.t)

    def signal_grid(self, name: str, ts: FloatArray, Y: FloatArray) -> FloatArray | None:
        """:meth:`~hybrid_automata.externals.ExternalValues.signal_grid`."""
        return self.externals.signal_grid(name, ts, Y)

    def external_grid(self, names: tuple[str, ...], ts: FloatArray, Y: FloatArray) -> list[FloatArray]:
        """:meth:`~hybrid_automata.externals.ExternalValues.grid`."""
        return self.externals.grid(names, ts, Y)

    def external_values(self, names: tuple[str, ...], t: float, y: FloatArray) -> list[float]:
        """:meth:`~hybrid_automata.externals.ExternalValues.values`."""
        return self.externals.values(names, t, y)

    def _solve_implicit(self, scope: Scope) -> None:
        assert self._implicit is not None
        imp = self._implicit
        unknowns = imp.unknowns
        if self._implicit_res is None:
            self._implicit_res = [
                CompiledExpression(r, self.owner.automaton.parameters) for r in imp.residuals
            ]
        residuals = self._implicit_res

        def residual(z: FloatArray) -> FloatArray:
            sub = Scope(self, scope.t, scope.y)
            sub._cache.update(scope._cache)
            for n, v in zip(unknowns, z, strict=True):
                sub._cache[n] = float(v)
            try:
                return np.array([r(sub) for r in residuals])
            except EvaluationError:
                return np.full(len(residuals), np.nan)

        # Judge a solve by its residual, not by ``success``: MINPACK may report success at a
        # non-root (a minimum of |g|) and failure at an exact root; retry from the model's guess.
        for guess in (self._implicit_guess, np.array(imp.guess, dtype=float)):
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
        """``dy/dt`` at ``(t, y)``: one compiled call for the whole vector."""
        return self.flow_kernel(float(t), np.asarray(y, dtype=float))

    @functools.cached_property
    def flow_kernel(self) -> Callable[[float, FloatArray], FloatArray]:
        """:meth:`flow` as one bare function of ``(t, y)`` (``y`` a float array; the
        solver's calls): a plug-in's callable, or the compiled flow without wrappers."""
        plugin = self._flow_fn
        if plugin is not None:

            def kernel(t: float, y: FloatArray) -> FloatArray:
                return np.asarray(plugin(t, y), dtype=float)

            return kernel
        return self.functions.flow_kernel()

    @functools.cached_property
    def flow_code(self) -> VectorFunction | None:
        """The compiled flow's generated scalar function
        (:meth:`~hybrid_automata.location_functions.LocationFunctions.flow_code`); ``None``
        for a plug-in's callable, an affine flow or externals."""
        if self._flow_fn is not None:
            return None
        return self.functions.flow_code()

    def flow_grid(self, ts: FloatArray, Y: FloatArray) -> FloatArray:
        """``dy/dt`` at every column: ``ts`` of shape ``(n,)``, ``Y`` of ``(n_vars, n)``;
        returns ``(n_vars, n)``."""
        if self._flow_fn is not None:
            ts = np.asarray(ts, dtype=float)
            out = np.empty((len(self.owner.automaton.variables), ts.shape[0]))
            for j in range(ts.shape[0]):
                out[:, j] = self.flow(float(ts[j]), np.ascontiguousarray(Y[:, j]))
            return out
        return self.functions.flow_grid(ts, Y)

    @property
    def atoms(self) -> tuple[Atom, ...]:
        """The distinct atoms of the outgoing guards (in firing order, then order of
        appearance) and of the invariant. Atoms with equal kind and equal signed function
        (parameters substituted) share one entry."""
        return self.functions.atoms

    def atom_slot(self, atom: Atom) -> int:
        """Index in :attr:`atoms` (and in :meth:`atom_values`) of any atom of the location's
        guards and invariant, or of an atom equal to one of them (same kind and signed
        function); :class:`KeyError` otherwise."""
        return self.functions.atom_slot(atom)

    def atom_values(self, t: float, y: FloatArray) -> FloatArray:
        """Signed functions of all :attr:`atoms` at ``(t, y)``, a new array of shape
        ``(n_atoms,)`` (the values of the last point are memoised). ``nan`` raises
        EvaluationError; ``±inf`` is kept."""
        return self.functions.atom_values(float(t), y)

    def atom_values_grid(self, ts: FloatArray, Y: FloatArray) -> FloatArray:
        """Signed functions of all :attr:`atoms` at every column: ``ts`` of shape ``(n,)``, ``Y``
        of ``(n_vars, n)``; returns ``(n_atoms, n)``, equal to :meth:`atom_values` per column
        up to rounding of numpy's elementary functions."""
        return self.functions.atom_values_grid(ts, Y)

    def value(self, expr: CompiledExpression, t: float, y: FloatArray) -> float:
        return expr(Scope(self, t, y))

    def atom_value(self, atom: Atom, t: float, y: FloatArray, scope: Scope | None = None) -> float:
        """The signed function ``s`` of ``atom`` at ``(t, y)``; EvaluationError if ``nan``.

        An atom of this location's guards and invariant is read from :meth:`atom_values` (all
        atoms at once, memoised on the last point); ``scope`` serves other atoms."""
        fns = self._functions if self._functions is not None else self.functions
        slot = fns._slot_by_id.get(id(atom))
        if slot is None:
            slot = fns.find_slot(atom)
        if slot is not None:
            return float(fns.atom_list(float(t), y)[slot])
        if scope is None:
            scope = Scope(self, t, y)
        value = self.owner.atom_fn(atom)(scope)
        if math.isnan(value):
            raise self.functions.nan_error(atom.text, scope.t, atom.s.names, scope)
        return value

    def algebraic_values(self, t: float, y: FloatArray) -> dict[str, float]:
        scope = Scope(self, t, y)
        return {z: scope.get(z) for z in self.location.algebraic_names}


class LazyLocations(Mapping[str, CompiledLocation]):
    """``name -> CompiledLocation``, compiling a location the first time it is looked up.

    ``source`` maps names to the model's :class:`Location` objects (a plain dict, or any
    mapping that builds locations on demand); iteration and ``len`` do not compile."""

    def __init__(self, owner: CompiledAutomaton, source: Mapping[str, Location]) -> None:
        self._owner = owner
        self._source = source
        self._compiled: dict[str, CompiledLocation] = {}

    def __getitem__(self, name: str) -> CompiledLocation:
        loc = self._compiled.get(name)
        if loc is None:
            loc = self._compiled[name] = CompiledLocation(self._owner, self._source[name])
        return loc

    def __contains__(self, name: object) -> bool:
        return name in self._source

    def __iter__(self) -> Iterator[str]:
        return iter(self._source)

    def __len__(self) -> int:
        return len(self._source)

    @property
    def compiled(self) -> tuple[str, ...]:
        """Names of the locations compiled so far, in order of first use."""
        return tuple(self._compiled)


class CompiledAutomaton:
    """Compiled callables of ``automaton``; each location is compiled on first use."""

    def __init__(self, automaton: HybridAutomaton) -> None:
        self.automaton = automaton
        params = automaton.parameters
        self.var_index: dict[str, int] = {v: i for i, v in enumerate(automaton.variables)}
        self.inputs: dict[str, Callable[[float], float]] = {}
        #: Inputs given as expressions of ``t``: inlined into the compiled location functions.
        self.input_definitions: dict[str, sympy.Expr] = {}
        for w in automaton.inputs:
            if isinstance(w.value, Expression):
                ce = CompiledExpression(w.value, params)
                self.inputs[w.name] = _input_from_expression(ce)
                self.input_definitions[w.name] = w.value.substitute(params)
            else:
                self.inputs[w.name] = w.value
        self.signals: dict[str, Callable[[float, FloatArray, str], float]] = {
            s.name: s.fn for s in automaton.signals
        }
        #: Signals that also evaluate over a grid in one call (``Signal.grid``).
        self.signal_grids: dict[str, Callable[[FloatArray, FloatArray, str], FloatArray]] = {
            s.name: s.grid for s in automaton.signals if s.grid is not None
        }
        self._atom_fns: dict[tuple[str, sympy.Expr], CompiledExpression] = {}
        self._expr_fns: dict[sympy.Expr, CompiledExpression] = {}
        self.locations: LazyLocations = LazyLocations(self, {loc.name: loc for loc in automaton.locations})
        #: The edges' resets, compiled on first use.
        self.resets = CompiledResets(self)

    def atom_fn(self, atom: Atom) -> CompiledExpression:
        """The compiled signed function of ``atom`` (shared by equal signed functions)."""
        key = (atom.text, atom.s.sym)
        fn = self._atom_fns.get(key)
        if fn is None:
            fn = self._atom_fns[key] = CompiledExpression(atom.s, self.automaton.parameters)
        return fn

    def apply_reset(self, edge_index: int, t: float, y: FloatArray) -> FloatArray:
        """State after firing edge ``edge_index`` from ``(t, y)``
        (:meth:`~hybrid_automata.resets.CompiledResets.apply`)."""
        return self.resets.apply(edge_index, t, y)

    def holds(self, location: str, cond: Condition, t: float, y: FloatArray, tol: float = 0.0) -> bool:
        """Whether ``cond`` holds at ``(t, y)`` in ``location`` (boundary widened by ``tol``).
        A ``nan`` atom value raises EvaluationError rather than counting as false."""
        loc = self.locations[location]
        scope = Scope(loc, t, y)
        return evaluate_condition(cond, lambda a: a.holds(loc.atom_value(a, t, y, scope), tol))

    def signal_value(self, name: str, t: float, y: FloatArray, location: str) -> float:
        """Value of any name (variable, input, algebraic variable or signal) at a point."""
        return Scope(self.locations[location], t, y).get(name)

    def evaluate(self, expr: Expression, t: float, y: FloatArray, location: str) -> float:
        ce = self._expr_fns.get(expr.sym)
        if ce is None:
            ce = self._expr_fns[expr.sym] = CompiledExpression(expr, self.automaton.parameters)
        return ce(Scope(self.locations[location], t, y))


def _input_from_expression(ce: CompiledExpression) -> Callable[[float], float]:
    def value(t: float) -> float:
        return ce.at(t, [t for _ in ce.args]) if ce.args else float(ce.constant or 0.0)

    return value
