"""Evaluation of verification properties on one simulated run.

A property is checked on a :class:`~hybrid_automata.trajectory.Trajectory` together with the
:class:`~hybrid_automata.runtime.CompiledAutomaton` that produced it, so every name the
automaton knows can be used: variables, parameters, inputs, signals (e.g. a plug-in's
``gamma_q1``) and the algebraic variables of the active location. ``constants`` (the
``verify.constants`` of a spec) are numbers fixed once per run at its initial point.

Kinds (see :mod:`hybrid_automata.verify.section`); the flow kinds (``stl``, ``always``,
``eventually``, ``invariants``) live in :mod:`.temporal` and share the run's sample grid
(:mod:`.sampling`):

``stl: FORMULA``
    A Signal Temporal Logic formula (:mod:`.stl`, semantics in :mod:`.robustness`).
``always: COND``
    ``COND`` holds at every checked point of every flow (integrator points, ``points``
    uniformly spaced points per segment and, with ``max_dt``, points at most that far apart)
    and on both sides of every jump (the source location at ``state_before``, the target at
    ``state_after``). The first violation is localised by bisection on the dense output.
``invariants: true``
    Each location's invariant holds (boundary widened by ``tolerance``) at the same points
    while the location is active.
``continuous: [EXPR, ...]``
    At every jump, ``|EXPR(after) - EXPR(before)| <= tolerance`` where "before" is evaluated
    in the source location at ``state_before`` and "after" in the target at ``state_after``.
``eventually: COND``
    ``COND`` holds at some checked point before the run ends.
``max_jumps: N``
    The run takes at most ``N`` jumps.
``termination: [CAUSE, ...]``
    The run ends with one of these causes (:data:`~hybrid_automata.trajectory.CAUSES`).

Every result carries ``holds``; a violation gives its time ``t``, ``location``, a ``value``
and a message. For conditions the value is the *robustness* at ``t``: the atom's signed
function ``s`` (positive where the comparison holds), ``-|s|`` for ``==``, ``min`` over
``and`` and ``max`` over ``or``: how far from holding (negative) the condition is.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

from ..errors import HybridAutomatonError
from ..expressions import And, Atom, Condition, Expression, parse_condition, parse_expression
from ..model import HybridAutomaton
from ..runtime import CompiledAutomaton, CompiledExpression, Scope
from ..trajectory import Trajectory
from .property_base import Property, PropertyResult, Violation, state_vector
from .sampling import RunSignals, compiled
from .section import PropertySpec
from .stl import parse_stl
from .temporal import AlwaysProperty, EventuallyProperty, InvariantsProperty, StlProperty, build_stl_property

__all__ = [
    "AlwaysProperty",
    "ContinuousProperty",
    "EventuallyProperty",
    "InvariantsProperty",
    "MaxJumpsProperty",
    "Property",
    "PropertyResult",
    "StlProperty",
    "TerminationProperty",
    "Violation",
    "build_property",
    "build_stl_property",
    "evaluate_constants",
    "robustness",
]


# -- condition helpers -------------------------------------------------------------------


def _bind_expr(expr: Expression, constants: Mapping[str, float]) -> Expression:
    if not constants or not (expr.names & set(constants)):
        return expr
    return Expression(expr.text, expr.substitute(constants))


def robustness(cond: Condition, value: Callable[[Atom], float]) -> float:
    """Signed distance-like margin of ``cond`` (>= 0 where it holds, boundaries aside)."""
    if isinstance(cond, Atom):
        s = value(cond)
        if cond.kind in ("ge", "gt"):
            return s
        return -abs(s) if cond.kind == "eq" else abs(s)
    if not cond.children:
        return math.inf if isinstance(cond, And) else -math.inf
    vals = [robustness(c, value) for c in cond.children]
    return min(vals) if isinstance(cond, And) else max(vals)


# -- properties on jumps and run ends -------------------------------------------------------


@dataclass
class ContinuousProperty(Property):
    """``continuous: [EXPR, ...]``: no jump larger than ``tolerance`` at any switch."""

    name: str
    expressions: Sequence[Expression]
    tolerance: float = 1e-6
    kind: str = "continuous"

    def check(
        self,
        traj: Trajectory,
        ca: CompiledAutomaton,
        constants: Mapping[str, float] | None = None,
        signals: RunSignals | None = None,
    ) -> PropertyResult:
        consts = {**ca.automaton.parameters, **(constants or {})}
        fns = [(e.text, CompiledExpression(_bind_expr(e, constants or {}), consts)) for e in self.expressions]
        margin = math.inf
        for jp in traj.jumps:
            yb, ya = state_vector(traj, jp.state_before), state_vector(traj, jp.state_after)
            for text, fn in fns:
                try:
                    left = fn(Scope(ca.locations[jp.source], jp.t, yb))
                    right = fn(Scope(ca.locations[jp.target], jp.t, ya))
                except (HybridAutomatonError, ArithmeticError, ValueError) as exc:
                    return self._fail(Violation(
                        jp.t, jp.source, None,
                        f"{text!r} cannot be evaluated across jump {jp.j} "
                        f"({jp.source} -> {jp.target}): {exc}",
                        jp.j, dict(jp.state_before)))
                size = abs(right - left)
                margin = min(margin, self.tolerance - size)
                if not size <= self.tolerance:
                    return self._fail(Violation(
                        jp.t, jp.source, float(right - left),
                        f"{text!r} jumps by {right - left:.6g} (from {left:.9g} to {right:.9g}) at "
                        f"jump {jp.j} {jp.source} -> {jp.target} "
                        f"(label {jp.label}) at t={jp.t:.9g}; tolerance {self.tolerance:g}",
                        jp.j, dict(jp.state_before)), self.tolerance - size)
        return self._ok(margin)


@dataclass
class MaxJumpsProperty(Property):
    """``max_jumps: N``."""

    name: str
    n: int
    kind: str = "max_jumps"

    def check(
        self,
        traj: Trajectory,
        ca: CompiledAutomaton,
        constants: Mapping[str, float] | None = None,
        signals: RunSignals | None = None,
    ) -> PropertyResult:
        if len(traj.jumps) <= self.n:
            return self._ok(float(self.n - len(traj.jumps)) + 0.5)
        jp = traj.jumps[self.n]
        return self._fail(Violation(
            jp.t, jp.source, float(len(traj.jumps)),
            f"jump {jp.j} ({jp.source} -> {jp.target}) at t={jp.t:.9g} exceeds max_jumps={self.n}; "
            f"the run takes {len(traj.jumps)} jumps ({traj.termination.cause})",
            jp.j, dict(jp.state_before)), float(self.n - len(traj.jumps)) + 0.5)


@dataclass
class TerminationProperty(Property):
    """``termination: [CAUSE, ...]``: the run ends with one of the allowed causes."""

    name: str
    causes: tuple[str, ...]
    kind: str = "termination"

    def check(
        self,
        traj: Trajectory,
        ca: CompiledAutomaton,
        constants: Mapping[str, float] | None = None,
        signals: RunSignals | None = None,
    ) -> PropertyResult:
        term = traj.termination
        if term.cause in self.causes:
            return self._ok()
        return self._fail(Violation(
            term.t, term.location, None,
            f"run ends with {term.cause!r} (allowed: {', '.join(self.causes)}): {term.message}",
            traj.segments[-1].j, traj.final_state))


def build_property(
    spec: PropertySpec, known: Sequence[str] | None = None, locations: Iterable[str] | None = None
) -> Property:
    """The executable :class:`Property` for one validated ``verify.properties`` entry
    (``known``/``locations``: names checked when given)."""
    where = f"property {spec.name!r}"
    res = spec.resolution
    points = res.points if res is not None else 100
    max_dt = res.max_dt if res is not None else None
    if spec.stl is not None:
        return StlProperty(spec.name, parse_stl(spec.stl, known, locations, where), spec.stl, points, max_dt,
                           spec.tolerance or 0.0)
    if spec.always is not None:
        return AlwaysProperty(spec.name, parse_condition(spec.always, known, where), spec.always,
                              points, max_dt, spec.tolerance or 0.0)
    if spec.eventually is not None:
        return EventuallyProperty(spec.name, parse_condition(spec.eventually, known, where), spec.eventually,
                                  points, max_dt, spec.tolerance or 0.0)
    if spec.invariants is not None:
        return InvariantsProperty(spec.name, points, max_dt,
                                  1e-6 if spec.tolerance is None else spec.tolerance)
    if spec.continuous is not None:
        return ContinuousProperty(spec.name, [parse_expression(e, known, where) for e in spec.continuous],
                                  1e-6 if spec.tolerance is None else spec.tolerance)
    if spec.max_jumps is not None:
        return MaxJumpsProperty(spec.name, spec.max_jumps)
    assert spec.termination is not None
    return TerminationProperty(spec.name, tuple(spec.termination))


def evaluate_constants(
    constants: Mapping[str, str | float],
    automaton: HybridAutomaton,
    ca: CompiledAutomaton | None = None,
    t0: float = 0.0,
) -> dict[str, float]:
    """Values of ``verify.constants`` at the run's initial point ``(t0, initial location,
    initial state)``; a constant may use the ones declared before it."""
    ca = ca or CompiledAutomaton(automaton)
    y0 = automaton.state_vector(automaton.initial_state)
    out: dict[str, float] = {}
    scope = Scope(ca.locations[automaton.initial_location], t0, y0)
    params = automaton.parameters
    for name, text in constants.items():
        args, fn = compiled(_parsed(str(text), name))
        values = [out[a] if a in out else (params[a] if a in params else scope.get(a)) for a in args]
        out[name] = float(fn(*values))
    return out


_PARSED: dict[tuple[str, str], Expression] = {}


def _parsed(text: str, name: str) -> Expression:
    key = (text, name)
    if key not in _PARSED:
        _PARSED[key] = parse_expression(text, None, f"constant {name!r}")
    return _PARSED[key]

