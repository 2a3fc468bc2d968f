"""The generic automaton of a validated spec document: declared names, inputs, signals,
locations (flows, algebraic and implicit variables, invariants), edges and the initial set
and state, built into a :class:`~hybrid_automata.model.HybridAutomaton`; every problem is
reported at its path."""

from __future__ import annotations

import math
from typing import Any

from ..errors import ModelError, known_list
from ..expressions import Expression
from ..model import Edge, HybridAutomaton, ImplicitAlgebraic, InitialSet, Input, Location
from .compilation import ExpressionCompiler, compile_signals
from .diagnostics import ErrorCollector
from .names import declare_names, name_problem
from .schema import SpecDocument
from .yaml_source import Path

__all__ = ["build_automaton", "initial_set_of"]


class _Builder:
    """Builds the automaton of one validated document; problems go to ``errors``."""

    def __init__(self, doc: SpecDocument, errors: ErrorCollector, broken: set[str]) -> None:
        self.doc = doc
        self.err = errors
        self.broken = broken
        self.compiler = ExpressionCompiler(doc.parameters, errors)

    def build(self) -> HybridAutomaton | None:
        d = self.doc
        params = dict(d.parameters)
        variables = list(d.variables or [])
        owner: dict[str, str] = {}
        declare_names(self.err, "parameter", list(params), ("parameters",), owner, by_index=False)
        declare_names(self.err, "variable", variables, ("variables",), owner, by_index=True)
        declare_names(self.err, "input", list(d.inputs), ("inputs",), owner, by_index=False)
        declare_names(self.err, "signal", list(d.signals), ("signals",), owner, by_index=False)
        declare_names(self.err, "label", list(d.labels), ("labels",), {}, by_index=True)
        for p, value in params.items():
            if not math.isfinite(value):
                self.err.add(("parameters", p), f"parameter {p!r} must be finite, got {value!r}")

        inputs: list[Input] = []
        for name, text in d.inputs.items():
            expr = self.compiler.expression(text, set(params), ("inputs", name))
            if expr is not None:
                inputs.append(Input(name, expr, description=str(text)))
        base = set(params) | set(variables) | {w.name for w in inputs}
        signal_exprs: dict[str, Expression] = {}
        for name, text in d.signals.items():
            expr = self.compiler.expression(text, base | set(signal_exprs), ("signals", name))
            if expr is not None:
                signal_exprs[name] = expr
        base |= set(d.signals)

        locations: list[Location] = []
        loc_algebraic: dict[str, set[str]] = {}
        for lname, spec in (d.locations or {}).items():
            lpath: Path = ("locations", lname)
            problem = name_problem(lname)
            if problem is not None:
                self.err.add(lpath, f"location {problem}", key=True)
            known = set(base)
            algebraic: dict[str, Expression] = {}
            for z, text in spec.algebraic.items():
                zpath: Path = (*lpath, "algebraic", z)
                problem = name_problem(z)
                if problem is not None or z in known:
                    why = problem or f"{z!r} shadows a {owner.get(z, 'name')}"
                    self.err.add(zpath, f"algebraic variable {why}", key=True)
                    continue
                expr = self.compiler.expression(text, known, zpath)
                known.add(z)
                if expr is not None:
                    algebraic[z] = expr
            implicit: ImplicitAlgebraic | None = None
            if spec.implicit:
                for z in spec.implicit:
                    problem = name_problem(z)
                    if problem is not None or z in known:
                        why = problem or f"{z!r} is already defined"
                        self.err.add((*lpath, "implicit", z), f"algebraic variable {why}", key=True)
                known |= set(spec.implicit)
                residuals = [
                    self.compiler.expression(s.residual, known, (*lpath, "implicit", z, "residual"))
                    for z, s in spec.implicit.items()
                ]
                if all(r is not None for r in residuals):
                    implicit = ImplicitAlgebraic(
                        tuple(spec.implicit),
                        tuple(r for r in residuals if r is not None),
                        tuple(s.guess for s in spec.implicit.values()),
                    )
            loc_algebraic[lname] = known - base
            flow: dict[str, Expression] = {}
            for v, text in spec.flow.items():
                if v not in variables:
                    message = f"unknown variable {v!r}; variables: {known_list(variables)}"
                    self.err.add((*lpath, "flow", v), message, key=True)
                    continue
                expr = self.compiler.expression(text, known, (*lpath, "flow", v))
                if expr is not None:
                    flow[v] = expr
            missing = [v for v in variables if v not in spec.flow]
            if missing:
                self.err.add(
                    (*lpath, "flow"),
                    f"flow misses variable(s) {', '.join(missing)}; every variable needs a derivative "
                    "(use 0 to hold it)",
                )
            invariant = self.compiler.condition(spec.invariant, known, (*lpath, "invariant"))
            if invariant is not None:
                locations.append(
                    Location(lname, flow, invariant, algebraic, implicit, spec.max_step, spec.description,
                             urgent=spec.urgent)
                )
        loc_names = [*(d.locations or {}), *sorted(self.broken)]

        edges: list[Edge] = []
        labels = set(d.labels)
        for i, e in enumerate(d.edges):
            epath: Path = ("edges", i)
            for key in ("source", "target"):
                value = getattr(e, key)
                if value not in loc_names:
                    self.err.add((*epath, key), f"unknown location {value!r}; known: {known_list(loc_names)}")
            if e.label is not None and e.label not in labels:
                self.err.add((*epath, "label"), f"unknown label {e.label!r}; known: {known_list(labels)}")
            known = base | loc_algebraic.get(e.source, set())
            guard = self.compiler.condition(e.guard, known, (*epath, "guard"))
            reset: dict[str, Expression] = {}
            for v, text in e.reset.items():
                if v not in variables:
                    self.err.add((*epath, "reset", v),
                                 f"reset assigns unknown variable {v!r}; variables: {known_list(variables)}",
                                 key=True)
                    continue
                expr = self.compiler.expression(text, known, (*epath, "reset", v))
                if expr is not None:
                    reset[v] = expr
            if guard is not None:
                edges.append(Edge(e.source, e.target, e.label, guard, reset, e.priority, e.urgency))

        initial_location = ""
        state: dict[str, float] = {}
        initial_set: InitialSet | None = None
        if d.initial is not None:
            initial_set, state = initial_set_of(d.initial, variables, loc_names, self.err)
            initial_location = d.initial.location if isinstance(d.initial.location, str) else ""
            if isinstance(d.initial.location, dict):
                self.err.add(("initial", "location"), "a location per instance needs a network spec")
            elif initial_location and initial_location not in loc_names:
                self.err.add(("initial", "location"),
                             f"unknown location {initial_location!r}; known: {known_list(loc_names)}")
            for v, x in d.initial.state.items():
                if v not in variables:
                    self.err.add(("initial", "state", v),
                                 f"unknown variable {v!r}; variables: {known_list(variables)}", key=True)
                elif not math.isfinite(x):
                    self.err.add(("initial", "state", v), f"initial value of {v!r} must be finite, got {x!r}")
            missing = [v for v in variables if v not in state]
            if missing:
                self.err.add(("initial", "state"),
                             f"initial state misses variable(s) {', '.join(missing)}; variables: "
                             f"{known_list(variables)}")
        if self.err.lines or self.broken:
            return None
        signals = compile_signals(signal_exprs, params, variables, {w.name: w for w in inputs})
        try:
            automaton = HybridAutomaton(
                name=d.name,
                variables=tuple(variables),
                locations=tuple(locations),
                edges=tuple(edges),
                initial_location=initial_location or locations[0].name,
                initial_state=state,
                labels=tuple(d.labels),
                inputs=tuple(inputs),
                parameters=params,
                signals=signals,
                description=d.description,
                initial_set=initial_set,
            )
            if not initial_location:
                from ..initial_sets import choose_location

                candidates = initial_set.locations if initial_set is not None else ()
                automaton = automaton.with_changes(
                    initial_location=choose_location(automaton, state, candidates, t0=0.0)
                )
            return automaton
        except ModelError as exc:  # defects the checks above do not cover
            self.err.add(("initial",) if "initial" in str(exc) else (), str(exc))
            return None


def initial_set_of(
    initial: Any, variables: list[str], loc_names: list[str], errors: ErrorCollector
) -> tuple[InitialSet | None, dict[str, float]]:
    """The initial set of ``initial`` (``None`` without box and locations) and the initial
    point: ``state``, completed with the centre of the box."""
    for v, (lo, hi) in initial.box.items():
        if v not in variables:
            errors.add(("initial", "box", v), f"unknown variable {v!r}; variables: {known_list(variables)}",
                       key=True)
        elif not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            errors.add(("initial", "box", v), f"box of {v!r} needs finite bounds with low <= high")
    for i, name in enumerate(initial.locations):
        if name not in loc_names:
            errors.add(("initial", "locations", i),
                       f"unknown location {name!r}; known: {known_list(loc_names)}")
    state = {v: 0.5 * (lo + hi) for v, (lo, hi) in initial.box.items()}
    state.update(initial.state)
    if not initial.box and not initial.locations:
        return None, state
    box = {v: (float(lo), float(hi)) for v, (lo, hi) in initial.box.items() if v in variables}
    return InitialSet(box, tuple(n for n in initial.locations if n in loc_names)), state


def build_automaton(
    doc: SpecDocument, errors: ErrorCollector, broken: set[str] | None = None
) -> HybridAutomaton | None:
    """Build the generic automaton of ``doc``; problems go to ``errors``. ``broken`` names
    locations dropped for schema errors (known to references, not built)."""
    missing = [key for key in ("variables", "locations", "initial") if getattr(doc, key) is None]
    for key in missing:
        errors.add((), f"missing required key {key!r} (required unless a plug-in builds the automaton)")
    if missing:
        return None
    return _Builder(doc, errors, broken or set()).build()
