"""Typed, immutable hybrid automata M = (L, X, A, W, E, Inv, Act).

* ``L``: :attr:`HybridAutomaton.locations` (:class:`Location`),
* ``X``: :attr:`HybridAutomaton.variables`, the continuous state (ordered; a state vector
  ``y`` holds them in this order),
* ``A``: :attr:`HybridAutomaton.labels`, the edge labels,
* ``W``: :attr:`HybridAutomaton.inputs`, external variables given as functions of time,
* ``E``: :attr:`HybridAutomaton.edges` (:class:`Edge`: source, target, label, guard, reset,
  priority),
* ``Inv``: each location's invariant (a :data:`~hybrid_automata.expressions.Condition`),
* ``Act``: each location's activities: the flow ``dx/dt = f(t, x, w, z)`` with optional
  algebraic variables ``z`` (explicit ``z = h(t, x, w)`` or implicit ``0 = g(t, x, w, z)``,
  index 1), which together form a semi-explicit DAE.

Expressions are checked against the automaton's namespace at construction, and every defect
raises a specific subclass of :class:`~hybrid_automata.errors.ModelError` naming the
offending element. Plug-ins may supply flows, algebraic variables, resets, inputs and signals
as Python callables (:class:`CallableFlow`, :class:`CallableAlgebraic`,
:class:`CallableReset`, :class:`Signal`); these are trusted code, not user text.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import (
    DuplicateNameError,
    FlowMismatchError,
    InvalidInitialStateError,
    ModelError,
    UnknownLabelError,
    UnknownLocationError,
    UnknownResetVariableError,
    UnknownVariableError,
    known_list,
)
from .expressions import (
    RESERVED,
    And,
    Condition,
    Expression,
    Or,
    condition_atoms,
    condition_text,
    parse_condition,
    parse_expression,
)

__all__ = [
    "TRUE",
    "CallableAlgebraic",
    "CallableFlow",
    "CallableReset",
    "Edge",
    "HybridAutomaton",
    "ImplicitAlgebraic",
    "InitialSet",
    "Input",
    "Location",
    "Signal",
]

FloatArray = NDArray[np.float64]

#: The condition that always holds (an empty conjunction).
TRUE: Condition = And(())


@dataclass(frozen=True)
class CallableFlow:
    """A flow supplied by a plug-in: ``fn(t, y) -> dy/dt`` over all variables, in order.

    ``uses`` names the variables the description refers to (for diagrams); ``description``
    is shown in diagrams and reports instead of per-variable expressions.
    """

    fn: Callable[[float, FloatArray], FloatArray]
    description: str = "plug-in flow"


@dataclass(frozen=True)
class CallableReset:
    """A reset supplied by a plug-in: ``fn(t, y) -> y_new`` over all variables, in order."""

    fn: Callable[[float, FloatArray], FloatArray]
    description: str = "plug-in reset"


@dataclass(frozen=True)
class CallableAlgebraic:
    """Algebraic variables supplied by a plug-in: ``fn(t, y) -> z`` (one value per name)."""

    names: tuple[str, ...]
    fn: Callable[[float, FloatArray], FloatArray]
    description: str = "plug-in algebraic variables"


@dataclass(frozen=True)
class ImplicitAlgebraic:
    """Index-1 algebraic equations ``0 = g_i(t, x, w, z)``, solved for ``z`` at each evaluation.

    ``unknowns`` are the algebraic variables ``z``, ``residuals`` one expression per unknown,
    ``guess`` the starting point of the first solve (later solves start from the last root).
    """

    unknowns: tuple[str, ...]
    residuals: tuple[Expression, ...]
    guess: tuple[float, ...]


@dataclass(frozen=True)
class Signal:
    """A named scalar observable ``fn(t, y, location) -> float``, usable in expressions.

    Plug-ins use signals to expose quantities (e.g. a performance index) to guards,
    invariants and verification properties.

    ``grid``, when given, is the same observable over many points in one call:
    ``grid(ts, Y, location) -> values`` with ``ts`` of shape (n,), ``Y`` of (n_vars, n) and
    values of (n,), equal to ``fn`` per column up to rounding. The simulator's crossing scan
    and the property checks use it. If it raises, or returns the wrong shape or a non-finite
    value, they fall back to ``fn`` point by point, which reports any error at its point.
    """

    name: str
    fn: Callable[[float, FloatArray, str], float]
    description: str = ""
    unit: str = ""
    grid: Callable[[FloatArray, FloatArray, str], FloatArray] | None = None


@dataclass(frozen=True)
class Input:
    """An external variable ``w(t)``: an expression of ``t`` and parameters, or a callable."""

    name: str
    value: Expression | Callable[[float], float]
    description: str = ""


@dataclass(frozen=True)
class Location:
    """A discrete state: its activities (flow and algebraic variables) and its invariant.

    ``flow`` maps every variable to its derivative expression, or is a :class:`CallableFlow`.
    ``algebraic`` holds explicit algebraic variables, evaluated in order (each may use the
    ones before it). ``implicit`` holds index-1 algebraic equations. ``max_step`` bounds the
    solver step in this location (``None``: the simulation default).
    """

    name: str
    flow: Mapping[str, Expression] | CallableFlow
    invariant: Condition = TRUE
    algebraic: Mapping[str, Expression] | CallableAlgebraic = field(
        default_factory=lambda: MappingProxyType({})
    )
    implicit: ImplicitAlgebraic | None = None
    max_step: float | None = None
    description: str = ""
    #: An urgent location lets no time pass (SpaceEx ``flow false``): an edge must fire at once.
    urgent: bool = False

    @property
    def algebraic_names(self) -> tuple[str, ...]:
        """Names of every algebraic variable of the location (explicit, then implicit)."""
        names: tuple[str, ...]
        if isinstance(self.algebraic, CallableAlgebraic):
            names = self.algebraic.names
        else:
            names = tuple(self.algebraic)
        if self.implicit is not None:
            names += self.implicit.unknowns
        return names

    def flow_text(self) -> dict[str, str]:
        """Readable flow: ``{variable: expression}`` or ``{"*": description}``."""
        if isinstance(self.flow, CallableFlow):
            return {"*": self.flow.description}
        return {k: v.text for k, v in self.flow.items()}


@dataclass(frozen=True)
class Edge:
    """A discrete transition ``source -> target``.

    ``guard`` enables the edge (urgent semantics: an enabled edge fires at once).
    ``reset`` maps variables to expressions evaluated on the state *before* the jump
    (unassigned variables keep their value), or is a :class:`CallableReset`.
    ``priority``: when several edges are enabled at once, the smallest priority fires;
    ties go to the edge declared first.
    ``urgency``: ``"urgent"`` fires as soon as the guard holds; ``"forced"`` (a SpaceEx "may"
    transition) fires only when the source invariant is about to be violated (or the source
    location is urgent); ``None`` takes the simulation's default (``simulation.transitions``).
    """

    source: str
    target: str
    label: str | None = None
    guard: Condition = TRUE
    reset: Mapping[str, Expression] | CallableReset = field(default_factory=lambda: MappingProxyType({}))
    priority: int = 0
    urgency: str | None = None

    def guard_text(self) -> str:
        return condition_text(self.guard)

    def reset_text(self) -> dict[str, str]:
        if isinstance(self.reset, CallableReset):
            return {"*": self.reset.description}
        return {k: v.text for k, v in self.reset.items()}


#: Values of :attr:`Edge.urgency` (``None``: the simulation default).
URGENCIES = ("urgent", "forced")


@dataclass(frozen=True)
class InitialSet:
    """A set of initial conditions: a box ``{variable: (low, high)}`` (variables not in the box
    keep their value of :attr:`HybridAutomaton.initial_state`) and the locations it may start
    in (empty: every location whose invariant holds at the point)."""

    box: Mapping[str, tuple[float, float]] = field(default_factory=lambda: MappingProxyType({}))
    locations: tuple[str, ...] = ()

    def center(self) -> dict[str, float]:
        return {v: 0.5 * (lo + hi) for v, (lo, hi) in self.box.items()}


def _freeze(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True)
class HybridAutomaton:
    """The automaton M = (L, X, A, W, E, Inv, Act), validated at construction.

    ``parameters`` are named constants usable in every expression. ``initial_location`` and
    ``initial_state`` (a value for every variable) define the initial condition.
    ``breakpoints`` are times where a flow is not smooth (e.g. where an input's profile
    changes): the integrator stops and restarts there, without a jump, so that no step
    straddles them. A callable ``breakpoints(t, y)`` may give state-dependent times.
    """

    name: str
    variables: tuple[str, ...]
    locations: tuple[Location, ...]
    edges: tuple[Edge, ...]
    initial_location: str
    initial_state: Mapping[str, float]
    labels: tuple[str, ...] = ()
    inputs: tuple[Input, ...] = ()
    parameters: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    signals: tuple[Signal, ...] = ()
    description: str = ""
    metadata: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    breakpoints: tuple[float, ...] | Callable[[float, FloatArray], Iterable[float]] = ()
    initial_set: InitialSet | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "variables", tuple(self.variables))
        object.__setattr__(self, "locations", tuple(self.locations))
        object.__setattr__(self, "edges", tuple(self.edges))
        object.__setattr__(self, "labels", tuple(self.labels))
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "signals", tuple(self.signals))
        object.__setattr__(self, "parameters", _freeze({k: float(v) for k, v in self.parameters.items()}))
        object.__setattr__(self, "initial_state", _freeze(dict(self.initial_state)))
        object.__setattr__(self, "metadata", _freeze(self.metadata))
        if not callable(self.breakpoints):
            object.__setattr__(self, "breakpoints", tuple(sorted(float(b) for b in self.breakpoints)))
        _validate(self)

    # -- look-ups -------------------------------------------------------------------------
    @property
    def location_names(self) -> tuple[str, ...]:
        return tuple(loc.name for loc in self.locations)

    def location(self, name: str) -> Location:
        """The location called ``name``; :class:`UnknownLocationError` otherwise."""
        for loc in self.locations:
            if loc.name == name:
                return loc
        raise UnknownLocationError(
            f"unknown location {name!r}; known locations: {known_list(self.location_names)}"
        )

    def outgoing(self, name: str) -> tuple[tuple[int, Edge], ...]:
        """``(index, edge)`` pairs leaving ``name``, in firing order (priority, then index)."""
        out = [(i, e) for i, e in enumerate(self.edges) if e.source == name]
        return tuple(sorted(out, key=lambda p: (p[1].priority, p[0])))

    def signal(self, name: str) -> Signal:
        for s in self.signals:
            if s.name == name:
                return s
        raise UnknownVariableError(
            f"unknown signal {name!r}; known signals: {known_list(s.name for s in self.signals)}"
        )

    def state_vector(self, state: Mapping[str, float]) -> FloatArray:
        """The state ``{name: value}`` as a vector in the order of :attr:`variables`."""
        return np.array([float(state[v]) for v in self.variables], dtype=float)

    def state_dict(self, y: Iterable[float]) -> dict[str, float]:
        return {v: float(x) for v, x in zip(self.variables, y, strict=True)}

    @property
    def namespace(self) -> tuple[str, ...]:
        """Every name an expression may use (besides ``t`` and ``pi``), location-independent."""
        return (
            *self.parameters,
            *self.variables,
            *(w.name for w in self.inputs),
            *(s.name for s in self.signals),
        )

    def with_changes(self, **changes: Any) -> HybridAutomaton:
        """A validated copy with some fields replaced (e.g. ``initial_state=...``)."""
        fields = {f: getattr(self, f) for f in self.__dataclass_fields__}
        fields.update(changes)
        return HybridAutomaton(**fields)

    # -- display (see hybrid_automata.display) ---------------------------------------------
    def __repr__(self) -> str:
        from .display import automaton_repr

        return automaton_repr(self)

    def _repr_svg_(self) -> str:
        """The diagram in a notebook (Graphviz, else matplotlib)."""
        from .display import automaton_svg

        return automaton_svg(self)


# -- validation --------------------------------------------------------------------------


def _check_unique(kind: str, names: Iterable[str]) -> None:
    seen: set[str] = set()
    for n in names:
        if n in seen:
            raise DuplicateNameError(f"duplicate {kind} name {n!r}")
        seen.add(n)


def _check_identifier(kind: str, name: str) -> None:
    if not isinstance(name, str) or not name.isidentifier() or name.startswith("_"):
        raise ModelError(
            f"{kind} name {name!r} is not a valid identifier (letters, digits and '_', not "
            "starting with a digit or '_')"
        )
    if name in RESERVED:
        raise DuplicateNameError(f"{kind} name {name!r} is reserved (reserved names: {known_list(RESERVED)})")


def _check_names(expr: Expression, allowed: set[str], where: str, text: str | None = None) -> None:
    unknown = sorted(expr.names - allowed - {"t"})
    if unknown:
        raise UnknownVariableError(
            f"{where}: expression {(text if text is not None else expr.text)!r} uses unknown name "
            f"{unknown[0]!r}; known names: {known_list(allowed | {'t'})}"
        )


def _check_condition(cond: Condition, allowed: set[str], where: str) -> None:
    for atom in condition_atoms(cond):
        # Name the comparison as written (the atom's text), not its signed function.
        _check_names(atom.s, allowed, where, atom.text)


def _validate(m: HybridAutomaton) -> None:
    if not m.name:
        raise ModelError("the automaton needs a non-empty name")
    for kind, names in (
        ("variable", m.variables),
        ("parameter", tuple(m.parameters)),
        ("input", tuple(w.name for w in m.inputs)),
        ("signal", tuple(s.name for s in m.signals)),
        ("location", m.location_names),
        ("label", m.labels),
    ):
        _check_unique(kind, names)
        for n in names:
            _check_identifier(kind, n)
    # One name, one meaning, across the kinds that share the expression namespace.
    owner: dict[str, str] = {}
    for kind, names in (
        ("parameter", tuple(m.parameters)),
        ("variable", m.variables),
        ("input", tuple(w.name for w in m.inputs)),
        ("signal", tuple(s.name for s in m.signals)),
    ):
        for n in names:
            if n in owner:
                article = "an" if kind[0] in "aeiou" else "a"
                raise DuplicateNameError(f"name {n!r} is both a {owner[n]} and {article} {kind}")
            owner[n] = kind
    for p, pv in m.parameters.items():
        if not math.isfinite(pv):
            raise ModelError(f"parameter {p!r} has the non-finite value {pv!r}")
    if not m.locations:
        raise ModelError("the automaton needs at least one location")
    if not callable(m.breakpoints) and not all(math.isfinite(b) for b in m.breakpoints):
        raise ModelError(f"breakpoints must be finite times, got {m.breakpoints!r}")

    base = set(m.namespace)
    loc_names = set(m.location_names)
    input_allowed = set(m.parameters)
    for w in m.inputs:
        if isinstance(w.value, Expression):
            _check_names(w.value, input_allowed, f"input {w.name!r}")

    for loc in m.locations:
        where = f"location {loc.name!r}"
        allowed = set(base)
        if isinstance(loc.algebraic, CallableAlgebraic):
            allowed |= set(loc.algebraic.names)
        else:
            for z, expr in loc.algebraic.items():
                _check_identifier(f"{where} algebraic variable", z)
                if z in allowed:
                    raise DuplicateNameError(
                        f"{where}: algebraic variable {z!r} shadows a {owner.get(z, 'name')}"
                    )
                _check_names(expr, allowed, f"{where} algebraic {z!r}")
                allowed.add(z)
        if loc.implicit is not None:
            imp = loc.implicit
            if not (len(imp.unknowns) == len(imp.residuals) == len(imp.guess)):
                raise ModelError(
                    f"{where}: implicit algebraic equations need one residual and one guess per "
                    f"unknown; got {len(imp.unknowns)} unknowns, {len(imp.residuals)} residuals, "
                    f"{len(imp.guess)} guesses"
                )
            for z in imp.unknowns:
                _check_identifier(f"{where} algebraic variable", z)
                if z in allowed:
                    raise DuplicateNameError(f"{where}: algebraic variable {z!r} is defined twice")
            allowed |= set(imp.unknowns)
            for i, r in enumerate(imp.residuals):
                _check_names(r, allowed, f"{where} implicit residual {i}")
        if not isinstance(loc.flow, CallableFlow):
            missing = [v for v in m.variables if v not in loc.flow]
            extra = [v for v in loc.flow if v not in m.variables]
            if extra:
                raise FlowMismatchError(
                    f"{where}: flow defines unknown variable {extra[0]!r}; "
                    f"variables: {known_list(m.variables)}"
                )
            if missing:
                raise FlowMismatchError(
                    f"{where}: flow misses variable(s) {', '.join(missing)}; every variable "
                    f"needs a derivative (use 0 to hold it); variables: {known_list(m.variables)}"
                )
            for v, expr in loc.flow.items():
                _check_names(expr, allowed, f"{where} flow {v!r}")
        _check_condition(loc.invariant, allowed, f"{where} invariant")
        if loc.max_step is not None and not (loc.max_step > 0):
            raise ModelError(f"{where}: max_step must be positive, got {loc.max_step!r}")

    labels = set(m.labels)
    for i, e in enumerate(m.edges):
        where = f"edge {i} ({e.source} -> {e.target})"
        if e.source not in loc_names:
            raise UnknownLocationError(
                f"edge {i} has unknown source location {e.source!r}; known locations: {known_list(loc_names)}"
            )
        if e.target not in loc_names:
            raise UnknownLocationError(
                f"edge {i} targets unknown location {e.target!r}; known locations: {known_list(loc_names)}"
            )
        if e.label is not None and e.label not in labels:
            raise UnknownLabelError(
                f"{where} has unknown label {e.label!r}; known labels: {known_list(labels)}"
            )
        src = m.location(e.source)
        allowed = base | set(src.algebraic_names)
        _check_condition(e.guard, allowed, f"{where} guard")
        if not isinstance(e.reset, CallableReset):
            for v, expr in e.reset.items():
                if v not in m.variables:
                    raise UnknownResetVariableError(
                        f"{where}: reset assigns unknown variable {v!r}; variables: {known_list(m.variables)}"
                    )
                _check_names(expr, allowed, f"{where} reset {v!r}")
        if not isinstance(e.priority, int):
            raise ModelError(f"{where}: priority must be an integer, got {e.priority!r}")
        if e.urgency is not None and e.urgency not in URGENCIES:
            raise ModelError(f"{where}: urgency must be one of {', '.join(URGENCIES)}, got {e.urgency!r}")
    if m.initial_set is not None:
        _validate_initial_set(m.initial_set, m.variables, loc_names)

    if m.initial_location not in loc_names:
        raise UnknownLocationError(
            f"initial location {m.initial_location!r} is unknown; known locations: {known_list(loc_names)}"
        )
    missing = [v for v in m.variables if v not in m.initial_state]
    extra = [v for v in m.initial_state if v not in m.variables]
    if extra:
        raise UnknownVariableError(
            f"initial state names unknown variable {extra[0]!r}; variables: {known_list(m.variables)}"
        )
    if missing:
        raise InvalidInitialStateError(
            f"initial state misses variable(s) {', '.join(missing)}; variables: {known_list(m.variables)}"
        )
    for var, x in m.initial_state.items():
        try:
            ok = math.isfinite(float(x))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise InvalidInitialStateError(f"initial value of {var!r} must be a finite number, got {x!r}")


def _validate_initial_set(s: InitialSet, variables: tuple[str, ...], loc_names: set[str]) -> None:
    for v, bounds in s.box.items():
        if v not in variables:
            raise UnknownVariableError(
                f"initial set names unknown variable {v!r}; variables: {known_list(variables)}"
            )
        lo, hi = (float(b) for b in bounds)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise InvalidInitialStateError(
                f"initial set of {v!r} must be finite with low <= high, got {bounds!r}"
            )
    for name in s.locations:
        if name not in loc_names:
            raise UnknownLocationError(
                f"initial set names unknown location {name!r}; known locations: {known_list(loc_names)}"
            )


# -- convenience constructors (used by the spec loader and by Python users) ---------------


def location_from_text(
    name: str,
    flow: Mapping[str, str | float],
    invariant: str | bool = True,
    *,
    algebraic: Mapping[str, str | float] | None = None,
    max_step: float | None = None,
    known: Iterable[str] | None = None,
) -> Location:
    """Build a :class:`Location` from expression strings (checked when the automaton is built)."""
    where = f"location {name!r}"
    return Location(
        name=name,
        flow={v: parse_expression(e, known, f"{where} flow {v!r}") for v, e in flow.items()},
        invariant=parse_condition(invariant, known, f"{where} invariant"),
        algebraic={
            z: parse_expression(e, None, f"{where} algebraic {z!r}") for z, e in (algebraic or {}).items()
        },
        max_step=max_step,
    )


def edge_from_text(
    source: str,
    target: str,
    label: str | None = None,
    guard: str | bool = True,
    reset: Mapping[str, str | float] | None = None,
    priority: int = 0,
) -> Edge:
    """Build an :class:`Edge` from expression strings (checked when the automaton is built)."""
    where = f"edge {source} -> {target}"
    return Edge(
        source=source,
        target=target,
        label=label,
        guard=parse_condition(guard, None, f"{where} guard"),
        reset={v: parse_expression(e, None, f"{where} reset {v!r}") for v, e in (reset or {}).items()},
        priority=priority,
    )


__all__ += ["Or", "edge_from_text", "location_from_text"]
