"""From a spec file to a :class:`~hybrid_automata.model.HybridAutomaton` and
:class:`~hybrid_automata.simulate.SimulationOptions`.

:func:`load_spec` reads the YAML (with positions), applies ``--set`` overrides, loads the
plug-in named by ``plugin:`` (whose sections become allowed top-level keys), validates the
generic sections with the pydantic models of :mod:`.schema`, and builds the automaton. Every
problem found is collected and raised at once as one
:class:`~hybrid_automata.errors.SpecError` whose lines read
``file:line:column: path: message``, e.g.
``specs/x.yaml:14:5: edges[2].target: unknown location 'q9'; known: q0, q1, q3``.
"""

from __future__ import annotations

import math
import os
import unicodedata
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import ValidationError

from ..errors import (
    ExpressionError,
    HybridAutomatonError,
    ModelError,
    PluginError,
    SpecError,
    known_list,
)
from ..expressions import (
    RESERVED,
    Condition,
    Expression,
    check_with_constants,
    condition_atoms,
    parse_condition,
    parse_expression,
)
from ..model import (
    Edge,
    FloatArray,
    HybridAutomaton,
    ImplicitAlgebraic,
    InitialSet,
    Input,
    Location,
    Signal,
)
from ..network import Network, flatten
from ..network.product import initial_stub
from ..plugins import PluginContext, SpecPlugin, load_plugin
from ..simulate import SimulationOptions
from .limits import MAX_SPEC_CHARS
from .overrides import apply_overrides
from .schema import SimulationSpec, SpecDocument, allowed_keys
from .yaml_source import Path, SourceMap, format_path, load_yaml, plain

__all__ = ["LoadedSpec", "build_automaton", "build_options", "load_spec", "validation_messages"]


@dataclass
class LoadedSpec:
    """A loaded, validated spec.

    ``document`` is the whole spec as plain data with ``--set`` overrides applied (plug-in
    sections and ``verify`` included, unvalidated by the framework); ``source`` maps paths to
    positions; ``overridden`` maps each overridden path to its ``NAME=VALUE``.
    """

    path: str
    document: dict[str, Any]
    automaton: HybridAutomaton
    options: SimulationOptions
    plugin: SpecPlugin | None
    source: SourceMap
    overridden: dict[Path, str] = field(default_factory=dict)
    #: For a network spec (``components:``/``network:``): the network; ``automaton`` is then
    #: its flattened reachable product (or, loaded with ``flatten_network=False``, only the
    #: initial product location), and ``hybrid simulate`` composes it on the fly.
    network: Network | None = None

    def locate(self, path: Path) -> tuple[int, int]:
        """1-based ``(line, column)`` of the element at ``path`` (or its nearest ancestor)."""
        return self.source.locate(tuple(path))

    def error(self, path: Path, message: str) -> str:
        """``file:line:column: a.b[2].c: message`` for the element at ``path``."""
        return _Collector(self.source, self.overridden).format(tuple(path), message)


class _Collector:
    """Collects ``file:line:column: path: message`` lines."""

    def __init__(self, source: SourceMap, overridden: Mapping[Path, str]) -> None:
        self.source = source
        self.overridden = overridden
        self.lines: list[str] = []
        self.positions: list[tuple[int, int]] = []

    def format(self, path: Path, message: str, *, key: bool = False) -> str:
        for opath, shown in self.overridden.items():
            if path[: len(opath)] == opath:
                shown = shown if len(shown) <= 80 else shown[:77] + "..."
                message = f"{message} (value from --set {shown})"
                break
        return self.source.error(path, message, key=key)

    def add(self, path: Path, message: str, *, key: bool = False) -> None:
        self.lines.append(self.format(path, message, key=key))
        self.positions.append(self.source.locate(path, key=key))

    def raise_if_any(self) -> None:
        """Raise one ``SpecError`` with every line collected, in the order of the file."""
        if self.lines:
            order = sorted(range(len(self.lines)), key=lambda i: self.positions[i])
            raise SpecError([self.lines[i] for i in order])


# -- pydantic errors -> messages ----------------------------------------------------------


def _got(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def validation_messages(
    exc: ValidationError, prefix: Path = (), extra_top_level: tuple[str, ...] = ()
) -> list[tuple[Path, str, bool]]:
    """``(path, message, at_key)`` for every error of ``exc`` (paths below ``prefix``)."""
    out: list[tuple[Path, str, bool]] = []
    for err in exc.errors():
        loc: Path = (*prefix, *err["loc"])
        kind = err["type"]
        value = err.get("input")
        ctx = err.get("ctx") or {}
        if kind == "extra_forbidden":
            allowed = allowed_keys(loc[:-1])
            if not loc[:-1]:
                allowed = sorted({*allowed, *extra_top_level})
            out.append((loc, f"unknown key {loc[-1]!r}; allowed keys: {', '.join(allowed)}", True))
            continue
        if kind == "missing":
            out.append((loc[:-1], f"missing required key {loc[-1]!r}", False))
            continue
        if kind == "literal_error":
            message = f"expected one of {ctx.get('expected', '')}, got {_got(value)}"
        elif kind in ("float_type", "float_parsing", "finite_number"):
            message = f"expected a number, got {_got(value)}"
        elif kind in ("int_type", "int_parsing", "int_from_float"):
            message = f"expected an integer, got {_got(value)}"
        elif kind in ("string_type",):
            message = f"expected text, got {_got(value)}"
        elif kind in ("dict_type", "model_type", "model_attributes_type"):
            message = f"expected a mapping (key: value), got {_got(value)}"
        elif kind in ("list_type",):
            message = f"expected a list, got {_got(value)}"
        elif kind == "greater_than":
            message = f"must be greater than {ctx.get('gt')}, got {_got(value)}"
        elif kind == "greater_than_equal":
            message = f"must be at least {ctx.get('ge')}, got {_got(value)}"
        elif kind == "string_too_short":
            message = "must not be empty"
        else:
            message = str(err["msg"])
        out.append((loc, message, False))
    return out


# -- names and expressions ----------------------------------------------------------------


def _name_problem(name: str) -> str | None:
    if not name.isidentifier() or name.startswith("_"):
        return (
            f"{name!r} is not a valid name (letters, digits and '_', not starting with a digit or '_')"
        )
    normal = unicodedata.normalize("NFKC", name)
    if normal != name:
        # Python reads identifiers in NFKC form: 'ｘ' in an expression *is* 'x'.
        return (f"{name!r} is not in Unicode normal form: expressions read it as {normal!r} "
                f"(NFKC); write {normal!r}")
    if name in RESERVED:
        return f"{name!r} is reserved (reserved names: {known_list(RESERVED)})"
    return None


class _Builder:
    def __init__(self, doc: SpecDocument, errors: _Collector, broken: set[str]) -> None:
        self.doc = doc
        self.err = errors
        self.broken = broken

    def _constants(self) -> dict[str, float]:
        return {k: v for k, v in self.doc.parameters.items() if math.isfinite(v)}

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

    def declare(self, kind: str, names: list[str], path: Path, owner: dict[str, str], by_index: bool) -> None:
        seen: set[str] = set()
        for i, name in enumerate(names):
            p: Path = (*path, i) if by_index else (*path, name)
            problem = _name_problem(name)
            normal = unicodedata.normalize("NFKC", name)
            twin = next((n for n in [*seen, *owner]
                         if n != name and unicodedata.normalize("NFKC", n) == normal), None)
            if twin is not None:
                what = kind if twin in seen else owner[twin]
                self.err.add(p, f"{kind} {name!r} looks like the {what} {twin!r}: expressions read both "
                                f"as {normal!r} (Unicode NFKC); rename one", key=not by_index)
            elif problem is not None:
                self.err.add(p, f"{kind} {problem}", key=not by_index)
            elif name in seen:
                self.err.add(p, f"duplicate {kind} {name!r}", key=not by_index)
            elif name in owner:
                self.err.add(p, f"{kind} {name!r} is already a {owner[name]}", key=not by_index)
            seen.add(name)
            owner.setdefault(name, kind)

    def build(self) -> HybridAutomaton | None:
        d = self.doc
        params = dict(d.parameters)
        variables = list(d.variables or [])
        owner: dict[str, str] = {}
        self.declare("parameter", list(params), ("parameters",), owner, by_index=False)
        self.declare("variable", variables, ("variables",), owner, by_index=True)
        self.declare("input", list(d.inputs), ("inputs",), owner, by_index=False)
        self.declare("signal", list(d.signals), ("signals",), owner, by_index=False)
        self.declare("label", list(d.labels), ("labels",), {}, by_index=True)
        for p, value in params.items():
            if not math.isfinite(value):
                self.err.add(("parameters", p), f"parameter {p!r} must be finite, got {value!r}")

        inputs: list[Input] = []
        for name, text in d.inputs.items():
            expr = self.expression(text, set(params), ("inputs", name))
            if expr is not None:
                inputs.append(Input(name, expr, description=str(text)))
        base = set(params) | set(variables) | {w.name for w in inputs}
        signal_exprs: dict[str, Expression] = {}
        for name, text in d.signals.items():
            expr = self.expression(text, base | set(signal_exprs), ("signals", name))
            if expr is not None:
                signal_exprs[name] = expr
        base |= set(d.signals)

        locations: list[Location] = []
        loc_algebraic: dict[str, set[str]] = {}
        for lname, spec in (d.locations or {}).items():
            lpath: Path = ("locations", lname)
            problem = _name_problem(lname)
            if problem is not None:
                self.err.add(lpath, f"location {problem}", key=True)
            known = set(base)
            algebraic: dict[str, Expression] = {}
            for z, text in spec.algebraic.items():
                zpath: Path = (*lpath, "algebraic", z)
                problem = _name_problem(z)
                if problem is not None or z in known:
                    why = problem or f"{z!r} shadows a {owner.get(z, 'name')}"
                    self.err.add(zpath, f"algebraic variable {why}", key=True)
                    continue
                expr = self.expression(text, known, zpath)
                known.add(z)
                if expr is not None:
                    algebraic[z] = expr
            implicit: ImplicitAlgebraic | None = None
            if spec.implicit:
                for z in spec.implicit:
                    problem = _name_problem(z)
                    if problem is not None or z in known:
                        why = problem or f"{z!r} is already defined"
                        self.err.add((*lpath, "implicit", z), f"algebraic variable {why}", key=True)
                known |= set(spec.implicit)
                residuals = [
                    self.expression(s.residual, known, (*lpath, "implicit", z, "residual"))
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
                expr = self.expression(text, known, (*lpath, "flow", v))
                if expr is not None:
                    flow[v] = expr
            missing = [v for v in variables if v not in spec.flow]
            if missing:
                self.err.add(
                    (*lpath, "flow"),
                    f"flow misses variable(s) {', '.join(missing)}; every variable needs a derivative "
                    "(use 0 to hold it)",
                )
            invariant = self.condition(spec.invariant, known, (*lpath, "invariant"))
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
            guard = self.condition(e.guard, known, (*epath, "guard"))
            reset: dict[str, Expression] = {}
            for v, text in e.reset.items():
                if v not in variables:
                    self.err.add((*epath, "reset", v),
                                 f"reset assigns unknown variable {v!r}; variables: {known_list(variables)}",
                                 key=True)
                    continue
                expr = self.expression(text, known, (*epath, "reset", v))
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
        signals = _signals(signal_exprs, params, variables, {w.name: w for w in inputs})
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
    initial: Any, variables: list[str], loc_names: list[str], errors: _Collector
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


def _time_function(fn: Callable[..., Any], n_args: int) -> Callable[[float], float]:
    """``w(t)`` from a lambdified input whose only possible argument is ``t``."""

    def value(t: float) -> float:
        return float(fn(*([t] * n_args)))

    return value


def _signals(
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


def build_options(sim: SimulationSpec, t_end: float | None = None) -> SimulationOptions:
    """:class:`SimulationOptions` from the validated ``simulation`` section."""
    return SimulationOptions(
        t_end=float(t_end if t_end is not None else sim.t_end),
        method=sim.method,
        rtol=sim.rtol,
        atol=sim.atol,
        max_step=sim.max_step,
        max_jumps=sim.max_jumps,
        zeno_jumps=sim.zeno.jumps,
        zeno_window=sim.zeno.window,
        event_tol=sim.event_tol,
        euler_dt=sim.euler_dt,
        target_invariant=sim.target_invariant,
        max_memory_mb=sim.max_memory_mb,
        record=sim.record,
        transitions=sim.transitions,
    )


def build_automaton(
    doc: SpecDocument, errors: _Collector, broken: set[str] | None = None
) -> HybridAutomaton | None:
    """Build the generic automaton of ``doc``; problems go to ``errors``. ``broken`` names
    locations dropped for schema errors (known to references, not built)."""
    missing = [key for key in ("variables", "locations", "initial") if getattr(doc, key) is None]
    for key in missing:
        errors.add((), f"missing required key {key!r} (required unless a plug-in builds the automaton)")
    if missing:
        return None
    return _Builder(doc, errors, broken or set()).build()


def _check_initial(automaton: Any, options: SimulationOptions, errors: _Collector) -> None:
    """The initial state must satisfy the initial location's invariant, unless an edge leaves at once.
    ``automaton`` is a :class:`HybridAutomaton` or a network's on-the-fly product."""
    from ..runtime import CompiledAutomaton

    try:
        lazy = getattr(automaton, "compile_for_simulation", None)
        ca = lazy() if lazy is not None else CompiledAutomaton(automaton)
        y = automaton.state_vector(automaton.initial_state)
        loc = automaton.location(automaton.initial_location)
        if ca.holds(loc.name, loc.invariant, options.t0, y, tol=options.event_tol):
            return
        for _, edge in automaton.outgoing(loc.name):
            if ca.holds(loc.name, edge.guard, options.t0, y, tol=options.event_tol):
                return
    except (HybridAutomatonError, ArithmeticError, ValueError, np.linalg.LinAlgError):
        return  # reported by the simulator with its own cause
    errors.add(
        ("initial", "state"),
        f"the initial state violates the invariant of location {loc.name!r} "
        f"({_invariant_text(loc)}) and no edge is enabled",
    )


def _invariant_text(loc: Location) -> str:
    from ..expressions import condition_text

    return condition_text(loc.invariant)


def _validate_document(
    generic: dict[str, Any], sections: tuple[str, ...], errors: _Collector
) -> tuple[SpecDocument, set[str]]:
    """Validate the generic sections. When only some edges, some locations or the
    ``simulation`` section are invalid, drop them and validate the rest, so that the
    remaining elements are checked too (every error reported at once). Returns the document
    and the names of the dropped locations (still known to references)."""
    try:
        return SpecDocument.model_validate(generic), set()
    except ValidationError as exc:
        failures = validation_messages(exc, extra_top_level=sections)
        for p, message, at_key in failures:
            errors.add(p, message, key=at_key)
        first = exc
    pruned = dict(generic)
    bad_edges: set[int] = set()
    broken: set[str] = set()
    for err in first.errors():
        loc = err["loc"]
        if len(loc) >= 2 and loc[0] == "edges" and isinstance(loc[1], int):
            bad_edges.add(loc[1])
        elif len(loc) >= 2 and loc[0] == "locations" and isinstance(loc[1], str):
            broken.add(loc[1])
        elif loc and loc[0] == "simulation":
            pruned.pop("simulation", None)
        elif len(loc) == 1 and err["type"] == "extra_forbidden":
            pruned.pop(str(loc[0]), None)  # an unknown top-level key: reported, the rest checked
        else:
            errors.raise_if_any()
    if isinstance(pruned.get("edges"), list):
        pruned["edges"] = [e for i, e in enumerate(pruned["edges"]) if i not in bad_edges]
    if isinstance(pruned.get("locations"), dict):
        pruned["locations"] = {k: v for k, v in pruned["locations"].items() if k not in broken}
    try:
        doc = SpecDocument.model_validate(pruned)
    except ValidationError:
        errors.raise_if_any()
        raise  # pragma: no cover
    # Edge indices shift when some are dropped: build reports nothing for edges then.
    if bad_edges:
        doc = doc.model_copy(update={"edges": []})
    return doc, broken


#: Parsed spec texts (``(filename, text)`` -> plain data and source map): a campaign loads
#: the same file once per example with different overrides.
_PARSED: dict[tuple[str, str], tuple[Any, SourceMap]] = {}


def _parsed(text: str, filename: str) -> tuple[Any, SourceMap]:
    """``load_yaml(text, filename)``, memoised; the data is handed out as a fresh copy."""
    key = (filename, text)
    hit = _PARSED.get(key)
    if hit is None:
        hit = load_yaml(text, filename)
        if len(_PARSED) >= 16:
            _PARSED.clear()  # (safe against other threads loading specs meanwhile)
        _PARSED[key] = hit
    return plain(hit[0]), hit[1]


def load_spec(
    path: str | os.PathLike[str],
    overrides: Mapping[str, Any] | None = None,
    t_end: float | None = None,
    *,
    flatten_network: bool = True,
) -> LoadedSpec:
    """Load, validate and build the spec file at ``path``.

    ``overrides`` maps ``--set`` names to values (text is read as YAML, see
    :mod:`.overrides`); ``t_end`` replaces ``simulation.t_end``. Raises
    :class:`~hybrid_automata.errors.SpecError` listing every problem found.
    For a network spec, ``automaton`` is the flattened reachable product; with
    ``flatten_network=False`` it is only the initial product location (see
    :func:`~hybrid_automata.network.product.initial_stub`): simulate ``network`` on the fly.
    """
    filename = os.fspath(path)
    try:
        with open(filename, encoding="utf-8") as fh:
            text = fh.read(MAX_SPEC_CHARS + 1)
    except OSError as exc:
        raise SpecError([f"{filename}: cannot read spec: {exc.strerror or exc}"]) from None
    except UnicodeDecodeError as exc:
        raise SpecError([f"{filename}: cannot read spec: not UTF-8 text ({exc.reason})"]) from None
    if len(text) > MAX_SPEC_CHARS:
        raise SpecError([f"{filename}:1:1: spec file too large (more than {MAX_SPEC_CHARS} characters)"])
    raw, source = _parsed(text, filename)
    if not isinstance(raw, dict):
        raise SpecError([f"{filename}:1:1: (top level): expected a mapping of spec sections, got "
                         f"{type(raw).__name__ if raw is not None else 'an empty document'}"])
    document, overridden = apply_overrides(raw, overrides or {}, filename)
    errors = _Collector(source, overridden)

    plugin: SpecPlugin | None = None
    plugin_name = document.get("plugin")
    sections: tuple[str, ...] = ()
    if isinstance(plugin_name, str) and plugin_name:
        try:
            plugin = load_plugin(plugin_name)
        except PluginError as exc:
            errors.add(("plugin",), str(exc))
            errors.raise_if_any()
        assert plugin is not None
        sections = tuple(plugin.sections)
    generic = {k: v for k, v in document.items() if k not in sections}
    doc, broken = _validate_document(generic, sections, errors)

    automaton: HybridAutomaton | None = None
    if plugin is not None:
        context = PluginContext(
            document=document, source=filename, generic=doc.model_dump(), locate=source.locate
        )
        try:
            automaton = plugin.build(context)
        except SpecError:
            raise
        except HybridAutomatonError as exc:
            errors.add(("plugin",), f"plug-in {plugin.name!r}: {exc}")
        except Exception as exc:  # a broken plug-in must not crash the loader with a traceback
            errors.add(("plugin",), f"plug-in {plugin.name!r} failed: {type(exc).__name__}: {exc}")
        for p, message in context.issues:
            errors.add(tuple(p), message)
        errors.raise_if_any()
    network: Network | None = None
    if automaton is None and (doc.components is not None or doc.network is not None):
        from .build_network import build_network

        network = build_network(doc, errors)
        errors.raise_if_any()
        assert network is not None
        try:
            automaton = flatten(network) if flatten_network else initial_stub(network)
        except HybridAutomatonError as exc:
            errors.add(("network",), str(exc))
    if automaton is None:
        automaton = build_automaton(doc, errors, broken)
    errors.raise_if_any()
    assert automaton is not None

    try:
        options = build_options(doc.simulation, t_end)
    except HybridAutomatonError as exc:
        where: Path = ("simulation", "t_end") if "t_end" in str(exc) else ("simulation",)
        message = str(exc) + (" (from --t-end)" if t_end is not None and "t_end" in str(exc) else "")
        errors.add(where, message)
        errors.raise_if_any()
        raise  # pragma: no cover
    if plugin is None:
        if network is not None and not flatten_network:
            from ..network import ProductAutomaton

            _check_initial(ProductAutomaton(network), options, errors)
        else:
            _check_initial(automaton, options, errors)
        errors.raise_if_any()
    return LoadedSpec(
        path=filename,
        document=document,
        automaton=automaton,
        options=options,
        plugin=plugin,
        source=source,
        overridden=overridden,
        network=network,
    )


def describe_path(path: Path) -> str:
    """``("edges", 2, "target")`` -> ``edges[2].target``."""
    return format_path(path)


__all__ += ["describe_path"]
