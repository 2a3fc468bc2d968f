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

A :class:`Scope` resolves names one at a time at a point ``(t, y)`` of one location, lazily and
with caching; it serves the per-expression paths (``value``, ``holds``, ``signal_value``,
implicit equations) and the externals of the compiled functions.

Arithmetic failures (division by zero, overflow, ``log`` of a negative number, ``acos(2)``,
complex or ``nan`` results where a condition needs a sign) raise
:class:`~hybrid_automata.errors.EvaluationError` naming the expression and the point.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterator, Mapping
from typing import Any

import numpy as np
import scipy.optimize
import sympy

from .codegen import Output, VectorFunction, compile_vector, describe_point
from .errors import EvaluationError, SimulationError
from .expressions import Atom, Condition, Expression, condition_atoms, evaluate_condition
from .location_functions import LocationFunctions
from .model import (
    CallableAlgebraic,
    CallableFlow,
    CallableReset,
    Edge,
    FloatArray,
    HybridAutomaton,
    Location,
)

__all__ = ["CompiledAutomaton", "CompiledExpression", "CompiledLocation", "LazyLocations", "Scope"]

#: Largest residual |g_i(t, x, z)| accepted as a solution of implicit algebraic equations.
_IMPLICIT_RESIDUAL_TOL = 1e-9

#: Errors a plug-in callable (signal, algebraic variables) may raise on a bad point
#: (``TypeError`` only for a complex value, see ``_call_plugin``).
_PLUGIN_ERRORS: tuple[type[Exception], ...] = (ArithmeticError, ValueError, TypeError)

#: A marker for "not looked up yet".
_UNSET: Any = object()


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
        self._direct: dict[tuple[str, ...], Any] = {}  # external_values' fast path per names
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
        try:
            value = call()
            return value if isinstance(value, np.ndarray | list | tuple) else float(value)
        except _PLUGIN_ERRORS as exc:
            err = self._plugin_error(what, exc, scope.t)
            if err is exc:
                raise
            raise err from exc

    def _plugin_error(self, what: str, exc: Exception, t: float) -> Exception:
        """The EvaluationError for a plug-in callable's arithmetic failure at time ``t`` (a
        TypeError that is not about complex numbers is a bug: it is returned unchanged)."""
        if isinstance(exc, TypeError) and "complex" not in str(exc):
            return exc
        point = describe_point(t, [])
        return EvaluationError(
            f"location {self.name!r}: {what} cannot be evaluated at {point}: {type(exc).__name__}: {exc}",
            expression=what,
            t=t,
            reason=type(exc).__name__,
        )

    def _direct_signals(self, names: tuple[str, ...]) -> list[tuple[str, Callable[..., float]]] | None:
        """``(what, fn)`` per name when every name is a plain plug-in signal here (no explicit
        or plug-in algebraic variable, implicit unknown or input of that name), else ``None``."""
        out = []
        for name in names:
            fn = self.owner.signals.get(name)
            shadowed = (
                name in self._explicit_exprs
                or name in self.owner.inputs
                or name in self.owner.var_index
                or (self._callable_alg is not None and name in self._callable_alg.names)
                or (self._implicit is not None and name in self._implicit.unknowns)
            )
            if fn is None or shadowed or name == "t":
                return None
            out.append((f"signal {name!r}", fn))
        return out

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

    def signal_grid(self, name: str, ts: FloatArray, Y: FloatArray) -> FloatArray | None:
        """Signal ``name`` over a grid (``ts`` (n,), ``Y`` (n_vars, n)) in one call of its
        ``Signal.grid``, or ``None``: the name does not resolve to such a signal here, or the
        call raised or gave a wrong shape or a non-finite value (then evaluate point by point,
        which reports the error where it is)."""
        fn = self.owner.signal_grids.get(name)
        if fn is None or name in self._explicit_exprs or name in self.owner.inputs:
            return None
        if self._callable_alg is not None and name in self._callable_alg.names:
            return None
        if self._implicit is not None and name in self._implicit.unknowns:
            return None
        try:
            values = np.asarray(fn(ts, Y, self.name), dtype=float)
        except Exception:  # any failure: the point-by-point path reports it properly
            return None
        if values.shape != (len(ts),) or not np.isfinite(values).all():
            return None
        return values

    def external_grid(self, names: tuple[str, ...], ts: FloatArray, Y: FloatArray) -> list[FloatArray]:
        """Values of ``names`` over a grid: signals with a grid function in one call each
        (:meth:`signal_grid`), the others point by point as :meth:`external_values`."""
        found: dict[str, FloatArray] = {}
        rest = []
        for name in names:
            values = self.signal_grid(name, ts, Y)
            if values is None:
                rest.append(name)
            else:
                found[name] = values
        if rest:
            cols = [self.external_values(tuple(rest), float(tt), np.ascontiguousarray(Y[:, j]))
                    for j, tt in enumerate(ts)]
            table = np.array(cols, dtype=float).reshape(len(ts), len(rest)).T
            found.update(zip(rest, table, strict=True))
        return [found[name] for name in names]

    def external_values(self, names: tuple[str, ...], t: float, y: FloatArray) -> list[float]:
        """Values of ``names`` (signals, plug-in or implicit algebraic variables, callable
        inputs) at one point, each plug-in callable called once. When all are plain signals
        they are called directly, without a :class:`Scope` (same values, same errors)."""
        direct = self._direct.get(names, _UNSET)
        if direct is _UNSET:
            direct = self._direct[names] = self._direct_signals(names)
        if direct is None:
            scope = Scope(self, t, y)
            return [scope.get(n) for n in names]
        out = []
        for what, fn in direct:
            try:
                out.append(float(fn(t, y, self.name)))
            except _PLUGIN_ERRORS as exc:
                err = self._plugin_error(what, exc, t)
                if err is exc:
                    raise
                raise err from exc
        return out

    # -- activities -----------------------------------------------------------------------
    def flow(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` at ``(t, y)``: one compiled call for the whole vector."""
        if self._flow_fn is not None:
            return np.asarray(self._flow_fn(t, y), dtype=float)
        return self.functions.flow(float(t), y)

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
        self._resets: dict[int, tuple[tuple[int, ...], VectorFunction]] = {}

    def atom_fn(self, atom: Atom) -> CompiledExpression:
        """The compiled signed function of ``atom`` (shared by equal signed functions)."""
        key = (atom.text, atom.s.sym)
        fn = self._atom_fns.get(key)
        if fn is None:
            fn = self._atom_fns[key] = CompiledExpression(atom.s, self.automaton.parameters)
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
        source = self.locations[edge.source]
        if compiled is None:
            compiled = self._resets[edge_index] = (
                tuple(self.var_index[v] for v in edge.reset),
                source.functions.vector(
                    [
                        Output(f"reset of {v!r}", e.text, e.substitute(self.automaton.parameters))
                        for v, e in edge.reset.items()
                    ],
                    f"edge {edge_index} ({edge.source} -> {edge.target})",
                ),
            )
        indices, fn = compiled
        new = np.array(y, dtype=float)
        if indices:
            new[list(indices)] = source.functions.evaluate(fn, float(t), y)
        return new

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


