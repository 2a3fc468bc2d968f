"""Evaluation of verification properties on one simulated run.

A property is checked on a :class:`~hybrid_automata.trajectory.Trajectory` together with the
:class:`~hybrid_automata.runtime.CompiledAutomaton` that produced it, so every name the
automaton knows can be used: variables, parameters, inputs, signals (e.g. a plug-in's
``gamma_q1``) and the algebraic variables of the active location. ``constants`` (the
``verify.constants`` of a spec) are numbers fixed once per run at its initial point.

Kinds (see :mod:`hybrid_automata.verify.section`):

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
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import HybridAutomatonError
from ..expressions import (
    And,
    Atom,
    Condition,
    Expression,
    Or,
    condition_text,
    parse_condition,
    parse_expression,
)
from ..model import FloatArray, HybridAutomaton
from ..runtime import CompiledAutomaton, CompiledExpression, Scope
from ..trajectory import Trajectory
from .section import PropertySpec

__all__ = [
    "AlwaysProperty",
    "ContinuousProperty",
    "EventuallyProperty",
    "InvariantsProperty",
    "MaxJumpsProperty",
    "Property",
    "PropertyResult",
    "TerminationProperty",
    "Violation",
    "build_property",
    "evaluate_constants",
    "robustness",
]


@dataclass(frozen=True)
class Violation:
    """Where and how a property fails: time ``t``, active ``location``, hybrid index ``j``,
    a ``value`` (robustness, jump size or count; ``None`` when there is none) and the state
    (``{variable: value}``) at ``t``."""

    t: float
    location: str
    value: float | None
    message: str
    j: int | None = None
    state: Mapping[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "location": self.location,
            "j": self.j,
            "value": self.value,
            "message": self.message,
            "state": dict(self.state),
        }


@dataclass(frozen=True)
class PropertyResult:
    """Outcome of one property on one run."""

    name: str
    holds: bool
    violation: Violation | None = None


# -- condition helpers -------------------------------------------------------------------


def _bind_expr(expr: Expression, constants: Mapping[str, float]) -> Expression:
    if not constants or not (expr.names & set(constants)):
        return expr
    return Expression(expr.text, expr.substitute(constants))


def _bind(cond: Condition, constants: Mapping[str, float]) -> Condition:
    if isinstance(cond, Atom):
        return Atom(_bind_expr(cond.s, constants), cond.kind, cond.text)
    children = tuple(_bind(c, constants) for c in cond.children)
    return And(children) if isinstance(cond, And) else Or(children)


def _atoms(cond: Condition) -> Iterator[Atom]:
    if isinstance(cond, Atom):
        yield cond
    else:
        for c in cond.children:
            yield from _atoms(c)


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


def _holds(cond: Condition, value: Callable[[Atom], float], tol: float) -> bool:
    if isinstance(cond, Atom):
        return cond.holds(value(cond), tol)
    if isinstance(cond, And):
        return all(_holds(c, value, tol) for c in cond.children)
    return any(_holds(c, value, tol) for c in cond.children)


class _CondEval:
    """A condition compiled once for one automaton (parameters and constants substituted)."""

    def __init__(self, cond: Condition, ca: CompiledAutomaton, constants: Mapping[str, float]) -> None:
        self.cond = _bind(cond, constants)
        consts = {**ca.automaton.parameters, **constants}
        self.ca = ca
        self.fns: dict[int, CompiledExpression] = {
            id(a): CompiledExpression(a.s, consts) for a in _atoms(self.cond)
        }

    def at(self, location: str, t: float, y: FloatArray, tol: float) -> tuple[bool, float]:
        scope = Scope(self.ca.locations[location], t, y)
        cache: dict[int, float] = {}

        def value(a: Atom) -> float:
            k = id(a)
            if k not in cache:
                cache[k] = self.fns[k](scope)
            return cache[k]

        return _holds(self.cond, value, tol), robustness(self.cond, value)


# -- sampling ------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Point:
    t: float
    j: int
    location: str
    y: FloatArray
    seg: int  # index of the segment (for bisection); -1 for a jump side


def _flow_points(traj: Trajectory, points: int, max_dt: float | None) -> Iterator[_Point]:
    """Every checked point in hybrid-time order, both sides of each jump included."""
    for k, seg in enumerate(traj.segments):
        if k >= 1 and k - 1 < len(traj.jumps):
            jp = traj.jumps[k - 1]
            yield _Point(jp.t, jp.j - 1, jp.source, _vec(traj, jp.state_before), -1)
            yield _Point(jp.t, jp.j, jp.target, _vec(traj, jp.state_after), -1)
        if seg.t_end > seg.t_start:
            grid = np.union1d(seg.ts, np.linspace(seg.t_start, seg.t_end, points))
            if max_dt is not None:
                n = math.ceil((seg.t_end - seg.t_start) / max_dt) + 1
                grid = np.union1d(grid, np.linspace(seg.t_start, seg.t_end, n))
            grid = grid[(grid >= seg.t_start) & (grid <= seg.t_end)]
        else:
            grid = np.array([seg.t_start])
        for t in grid:
            yield _Point(float(t), seg.j, seg.location, seg.state_at(float(t)), k)


def _vec(traj: Trajectory, state: Mapping[str, float]) -> FloatArray:
    return np.array([float(state[v]) for v in traj.variables], dtype=float)


def _state(traj: Trajectory, y: FloatArray) -> dict[str, float]:
    return {v: float(x) for v, x in zip(traj.variables, y, strict=True)}


def _safe(fn: Callable[[], tuple[bool, float]]) -> tuple[bool, float, str | None]:
    try:
        ok, r = fn()
    except (HybridAutomatonError, ArithmeticError, ValueError) as exc:
        return False, math.nan, f"cannot be evaluated: {exc}"
    if not math.isfinite(r) and not math.isinf(r):
        return False, r, "is not a number (NaN)"
    return ok, r, None


# -- properties -----------------------------------------------------------------------------


class Property:
    """Base class: ``check(trajectory, compiled, constants) -> PropertyResult``."""

    name: str
    kind: str

    def check(
        self, traj: Trajectory, ca: CompiledAutomaton, constants: Mapping[str, float] | None = None
    ) -> PropertyResult:
        raise NotImplementedError

    def _ok(self) -> PropertyResult:
        return PropertyResult(self.name, True)

    def _fail(self, v: Violation) -> PropertyResult:
        return PropertyResult(self.name, False, v)


@dataclass
class AlwaysProperty(Property):
    """``always: COND`` (see the module docstring)."""

    name: str
    condition: Condition
    text: str
    points: int = 100
    max_dt: float | None = None
    tolerance: float = 0.0
    kind: str = "always"

    def check(
        self, traj: Trajectory, ca: CompiledAutomaton, constants: Mapping[str, float] | None = None
    ) -> PropertyResult:
        ev = _CondEval(self.condition, ca, constants or {})
        prev: _Point | None = None
        for p in _flow_points(traj, self.points, self.max_dt):
            ok, r, problem = _safe(lambda p=p: ev.at(p.location, p.t, p.y, self.tolerance))  # type: ignore[misc]
            if not ok:
                if problem is None and prev is not None and prev.seg == p.seg and p.seg >= 0:
                    p, r = _bisect(traj, ev, prev, p, self.tolerance)
                why = f"{self.text!r} {problem}" if problem else f"{self.text!r} is violated"
                return self._fail(Violation(
                    p.t, p.location, r, f"{why} at t={p.t:.9g} in {p.location!r} (robustness {r:.6g})",
                    p.j, _state(traj, p.y)))
            prev = p
        return self._ok()


def _bisect(traj: Trajectory, ev: _CondEval, good: _Point, bad: _Point, tol: float) -> tuple[_Point, float]:
    """Narrow the first violation between a passing and a failing point of one segment."""
    seg = traj.segments[bad.seg]
    lo, hi = good.t, bad.t
    r_hi = ev.at(bad.location, bad.t, bad.y, tol)[1]
    y_hi = bad.y
    for _ in range(60):
        if hi - lo <= 1e-12 * max(1.0, abs(hi)):
            break
        mid = 0.5 * (lo + hi)
        y = seg.state_at(mid)
        ok, r = ev.at(bad.location, mid, y, tol)
        if ok:
            lo = mid
        else:
            hi, r_hi, y_hi = mid, r, y
    return _Point(hi, bad.j, bad.location, y_hi, bad.seg), r_hi


@dataclass
class EventuallyProperty(Property):
    """``eventually: COND``: reached at some checked point before the run ends."""

    name: str
    condition: Condition
    text: str
    points: int = 100
    max_dt: float | None = None
    tolerance: float = 0.0
    kind: str = "eventually"

    def check(
        self, traj: Trajectory, ca: CompiledAutomaton, constants: Mapping[str, float] | None = None
    ) -> PropertyResult:
        ev = _CondEval(self.condition, ca, constants or {})
        best = -math.inf
        best_p: _Point | None = None
        for p in _flow_points(traj, self.points, self.max_dt):
            ok, r, problem = _safe(lambda p=p: ev.at(p.location, p.t, p.y, self.tolerance))  # type: ignore[misc]
            if ok:
                return self._ok()
            if problem is None and r > best:
                best, best_p = r, p
        t, loc = traj.t_final, traj.final_location
        closest = f"; closest at t={best_p.t:.9g} (robustness {best:.6g})" if best_p is not None else ""
        return self._fail(Violation(
            t, loc, best if best_p is not None else None,
            f"{self.text!r} is never reached before the run ends at t={t:.9g} "
            f"({traj.termination.cause}){closest}",
            traj.segments[-1].j, traj.final_state))


@dataclass
class InvariantsProperty(Property):
    """``invariants: true``: each location's invariant holds while it is active."""

    name: str
    points: int = 100
    max_dt: float | None = None
    tolerance: float = 1e-6
    kind: str = "invariants"

    def check(
        self, traj: Trajectory, ca: CompiledAutomaton, constants: Mapping[str, float] | None = None
    ) -> PropertyResult:
        evs = {name: _CondEval(loc.invariant, ca, {}) for name, loc in ca.locations.items()}
        texts = {loc.name: condition_text(loc.invariant) for loc in ca.automaton.locations}
        for p in _flow_points(traj, self.points, self.max_dt):
            ev = evs[p.location]
            ok, r, problem = _safe(lambda p=p, ev=ev: ev.at(p.location, p.t, p.y, self.tolerance))  # type: ignore[misc]
            if not ok:
                return self._fail(Violation(
                    p.t, p.location, r,
                    f"invariant of {p.location!r} ({texts[p.location]}) "
                    f"{problem or 'is violated'} at t={p.t:.9g} (robustness {r:.6g})",
                    p.j, _state(traj, p.y)))
        return self._ok()


@dataclass
class ContinuousProperty(Property):
    """``continuous: [EXPR, ...]``: no jump larger than ``tolerance`` at any switch."""

    name: str
    expressions: Sequence[Expression]
    tolerance: float = 1e-6
    kind: str = "continuous"

    def check(
        self, traj: Trajectory, ca: CompiledAutomaton, constants: Mapping[str, float] | None = None
    ) -> PropertyResult:
        consts = {**ca.automaton.parameters, **(constants or {})}
        fns = [(e.text, CompiledExpression(_bind_expr(e, constants or {}), consts)) for e in self.expressions]
        for jp in traj.jumps:
            yb, ya = _vec(traj, jp.state_before), _vec(traj, jp.state_after)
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
                if not size <= self.tolerance:
                    return self._fail(Violation(
                        jp.t, jp.source, float(right - left),
                        f"{text!r} jumps by {right - left:.6g} (from {left:.9g} to {right:.9g}) at "
                        f"jump {jp.j} {jp.source} -> {jp.target} "
                        f"(label {jp.label}) at t={jp.t:.9g}; tolerance {self.tolerance:g}",
                        jp.j, dict(jp.state_before)))
        return self._ok()


@dataclass
class MaxJumpsProperty(Property):
    """``max_jumps: N``."""

    name: str
    n: int
    kind: str = "max_jumps"

    def check(
        self, traj: Trajectory, ca: CompiledAutomaton, constants: Mapping[str, float] | None = None
    ) -> PropertyResult:
        if len(traj.jumps) <= self.n:
            return self._ok()
        jp = traj.jumps[self.n]
        return self._fail(Violation(
            jp.t, jp.source, float(len(traj.jumps)),
            f"jump {jp.j} ({jp.source} -> {jp.target}) at t={jp.t:.9g} exceeds max_jumps={self.n}; "
            f"the run takes {len(traj.jumps)} jumps ({traj.termination.cause})",
            jp.j, dict(jp.state_before)))


@dataclass
class TerminationProperty(Property):
    """``termination: [CAUSE, ...]``: the run ends with one of the allowed causes."""

    name: str
    causes: tuple[str, ...]
    kind: str = "termination"

    def check(
        self, traj: Trajectory, ca: CompiledAutomaton, constants: Mapping[str, float] | None = None
    ) -> PropertyResult:
        term = traj.termination
        if term.cause in self.causes:
            return self._ok()
        return self._fail(Violation(
            term.t, term.location, None,
            f"run ends with {term.cause!r} (allowed: {', '.join(self.causes)}): {term.message}",
            traj.segments[-1].j, traj.final_state))


def build_property(spec: PropertySpec, known: Sequence[str] | None = None) -> Property:
    """The executable :class:`Property` for one validated ``verify.properties`` entry."""
    where = f"property {spec.name!r}"
    res = spec.resolution
    points = res.points if res is not None else 100
    max_dt = res.max_dt if res is not None else None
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
    for name, text in constants.items():
        expr = parse_expression(text, None, f"constant {name!r}")
        expr = Expression(expr.text, expr.substitute(out)) if out else expr
        value = CompiledExpression(expr, automaton.parameters)(Scope(ca.locations[automaton.initial_location],
                                                                     t0, y0))
        out[name] = float(value)
    return out

