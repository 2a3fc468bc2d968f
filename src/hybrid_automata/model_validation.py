"""Validation of a whole automaton: names, expressions, flows, edges and the initial condition.

:func:`validate_automaton` runs when a :class:`~hybrid_automata.automaton.HybridAutomaton`
is built. Expressions are checked against the automaton's namespace (plus each location's
algebraic variables), and every defect raises a specific subclass of
:class:`~hybrid_automata.errors.ModelError` naming the offending element.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING

from .components import URGENCIES, CallableAlgebraic, CallableFlow, CallableReset, InitialSet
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
from .expressions import RESERVED, Condition, Expression, condition_atoms

if TYPE_CHECKING:  # pragma: no cover
    from .automaton import HybridAutomaton

__all__ = ["validate_automaton"]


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


def validate_automaton(m: HybridAutomaton) -> None:
    """Check ``m`` as a whole; raise the specific :class:`~hybrid_automata.errors.ModelError`."""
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
