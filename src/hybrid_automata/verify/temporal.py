"""Properties over the flows of a run: ``stl``, and ``always``/``eventually``/``invariants``.

All of them are evaluated on the run's shared sample grid (:mod:`.sampling`) with the STL
semantics of :mod:`.robustness`:

``stl: FORMULA``
    The formula holds at the run's initial point (Boolean semantics); the reported ``value``
    is its space robustness there, the time and location those of the sample that decides it
    (e.g. the minimum of an ``always``, the best point of a failed ``eventually``).
``always: COND``
    Exactly ``stl: always (COND)``: the verdict is the same; the violation reported is the
    *first* failing sample, refined by bisection on the dense output (its ``value`` is the
    robustness of ``COND`` there, just below zero), rather than the worst one.
``eventually: COND``
    Exactly ``stl: eventually (COND)``; reported at the end of the run with the closest
    approach (the formula's robustness) as ``value``.
``invariants: true``
    Each location's invariant holds (boundary widened by ``tolerance``) on its samples.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import HybridAutomatonError
from ..expressions import And, Atom, Condition, condition_atoms, condition_text
from ..runtime import CompiledAutomaton, CompiledExpression, Scope
from ..trajectory import Trajectory
from .property_base import Property, PropertyResult, Violation, state_dict
from .robustness import condition_arrays, evaluate
from .sampling import EvaluationFailure, RunSignals, SampleGrid, SignalTable
from .stl import Formula, InLocation, Predicate, StlSyntaxError, formula_text, parse_stl

__all__ = [
    "AlwaysProperty",
    "EventuallyProperty",
    "InvariantsProperty",
    "StlProperty",
    "build_stl_property",
]


def _signals(traj: Trajectory, ca: CompiledAutomaton, signals: RunSignals | None) -> RunSignals:
    return signals if signals is not None else RunSignals(traj, ca)


def _at(grid: SampleGrid, traj: Trajectory, i: int) -> tuple[float, str, int, dict[str, float]]:
    return float(grid.t[i]), grid.location(i), int(grid.j[i]), state_dict(traj, grid.y[i])


def _finite_or_none(x: float) -> float | None:
    return None if math.isnan(x) else float(x)


class _PointCondition:
    """A condition evaluated at single points (for bisection on the dense output)."""

    def __init__(self, cond: Condition, ca: CompiledAutomaton, constants: Mapping[str, float]) -> None:
        consts = {**ca.automaton.parameters, **constants}
        self.cond = cond
        self.ca = ca
        self.fns = {id(a): CompiledExpression(a.s, consts) for a in condition_atoms(cond)}

    def at(self, location: str, t: float, y: np.ndarray, tol: float) -> tuple[bool, float]:
        from .properties import robustness

        scope = Scope(self.ca.locations[location], t, y)
        cache: dict[int, float] = {}

        def value(a: Atom) -> float:
            k = id(a)
            if k not in cache:
                cache[k] = self.fns[k](scope)
            return cache[k]

        ok = _holds(self.cond, value, tol)
        return ok, robustness(self.cond, value)


def _holds(cond: Condition, value: Callable[[Atom], float], tol: float) -> bool:
    if isinstance(cond, Atom):
        return cond.holds(value(cond), tol)
    if isinstance(cond, And):
        return all(_holds(c, value, tol) for c in cond.children)
    return any(_holds(c, value, tol) for c in cond.children)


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
        self,
        traj: Trajectory,
        ca: CompiledAutomaton,
        constants: Mapping[str, float] | None = None,
        signals: RunSignals | None = None,
    ) -> PropertyResult:
        consts = dict(constants or {})
        tab = _signals(traj, ca, signals).table(self.points, self.max_dt)
        g = tab.grid
        try:
            r, b = condition_arrays(self.condition, tab, consts, self.tolerance)
        except EvaluationFailure as exc:
            t, loc, j, state = _at(g, traj, exc.index)
            why = f"{self.text!r} cannot be evaluated: {exc}"
            return self._fail(Violation(t, loc, math.nan, why, j, state), -math.inf)
        bad = (b == 0.0) | np.isnan(r)
        worst = float(np.min(r)) if len(r) else math.inf
        if not bad.any():
            return self._ok(worst)
        i = int(np.argmax(bad))
        value = float(r[i])
        t, loc, j, state = _at(g, traj, i)
        if math.isnan(value):
            why = f"{self.text!r} is not a number (NaN)"
        else:
            why = f"{self.text!r} is violated"
            if i > 0 and g.seg[i] >= 0 and g.seg[i - 1] == g.seg[i]:
                t, value, y = self._bisect(traj, ca, consts, int(g.seg[i]), float(g.t[i - 1]), t, loc, value,
                                           g.y[i])
                state = state_dict(traj, y)
        return self._fail(Violation(t, loc, value, f"{why} at t={t:.9g} in {loc!r} (robustness {value:.6g})",
                                    j, state), worst)

    def _bisect(self, traj: Trajectory, ca: CompiledAutomaton, consts: Mapping[str, float], k: int, lo: float,
                hi: float, loc: str, r_hi: float, y_hi: np.ndarray) -> tuple[float, float, np.ndarray]:
        """Narrow the first violation between a passing and a failing sample of segment ``k``."""
        seg = traj.segments[k]
        ev = _PointCondition(self.condition, ca, consts)
        for _ in range(60):
            if hi - lo <= 1e-12 * max(1.0, abs(hi)):
                break
            mid = 0.5 * (lo + hi)
            y = seg.state_at(mid)
            try:
                ok, r = ev.at(loc, mid, y, self.tolerance)
            except (HybridAutomatonError, ArithmeticError, ValueError):
                break
            if ok:
                lo = mid
            else:
                hi, r_hi, y_hi = mid, r, y
        return hi, r_hi, y_hi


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
        self,
        traj: Trajectory,
        ca: CompiledAutomaton,
        constants: Mapping[str, float] | None = None,
        signals: RunSignals | None = None,
    ) -> PropertyResult:
        tab = _signals(traj, ca, signals).table(self.points, self.max_dt)
        t_end, loc_end = traj.t_final, traj.final_location
        try:
            r, b = condition_arrays(self.condition, tab, dict(constants or {}), self.tolerance)
        except EvaluationFailure as exc:
            return self._fail(Violation(t_end, loc_end, None, f"{self.text!r} cannot be evaluated: {exc}",
                                        traj.segments[-1].j, traj.final_state), -math.inf)
        finite = ~np.isnan(r)
        best = float(np.max(r[finite])) if finite.any() else -math.inf
        if (b == 1.0).any():
            return self._ok(best)
        closest = ""
        if finite.any():
            i = int(np.flatnonzero(finite)[np.argmax(r[finite])])
            closest = f"; closest at t={float(tab.grid.t[i]):.9g} (robustness {best:.6g})"
        return self._fail(Violation(
            t_end, loc_end, best if finite.any() else None,
            f"{self.text!r} is never reached before the run ends at t={t_end:.9g} "
            f"({traj.termination.cause}){closest}",
            traj.segments[-1].j, traj.final_state), best)


@dataclass
class InvariantsProperty(Property):
    """``invariants: true``: each location's invariant holds while it is active."""

    name: str
    points: int = 100
    max_dt: float | None = None
    tolerance: float = 1e-6
    kind: str = "invariants"

    def check(
        self,
        traj: Trajectory,
        ca: CompiledAutomaton,
        constants: Mapping[str, float] | None = None,
        signals: RunSignals | None = None,
    ) -> PropertyResult:
        tab = _signals(traj, ca, signals).table(self.points, self.max_dt)
        g = tab.grid
        r = np.full(len(g), math.inf)
        b = np.ones(len(g))
        first_failure: EvaluationFailure | None = None
        for k, name in enumerate(g.locations):
            mask = tab.mask(k)
            if not mask.any():
                continue
            try:
                rk, bk = condition_arrays(ca.locations[name].invariant, tab, {}, self.tolerance, k)
            except EvaluationFailure as exc:
                if first_failure is None or exc.index < first_failure.index:
                    first_failure = exc
                continue
            r[mask], b[mask] = rk, bk
        bad = (b == 0.0) | np.isnan(r)
        if first_failure is not None:
            bad[first_failure.index] = True
        worst = float(np.min(r)) if len(r) else math.inf
        if not bad.any():
            return self._ok(worst)
        i = int(np.argmax(bad))
        t, loc, j, state = _at(g, traj, i)
        text = condition_text(ca.locations[loc].invariant)
        if first_failure is not None and first_failure.index == i:
            problem, value = f"cannot be evaluated: {first_failure}", math.nan
        else:
            value = float(r[i])
            problem = "is not a number (NaN)" if math.isnan(value) else "is violated"
        return self._fail(Violation(t, loc, value, f"invariant of {loc!r} ({text}) {problem} at t={t:.9g} "
                                    f"(robustness {value:.6g})", j, state), worst)


def _leaf_text(f: Formula) -> str:
    if isinstance(f, Predicate):
        return f.text
    return formula_text(f)


@dataclass
class StlProperty(Property):
    """``stl: FORMULA`` (see the module docstring and :mod:`.robustness`)."""

    name: str
    formula: Formula
    text: str
    points: int = 100
    max_dt: float | None = None
    tolerance: float = 0.0
    kind: str = "stl"

    def check(
        self,
        traj: Trajectory,
        ca: CompiledAutomaton,
        constants: Mapping[str, float] | None = None,
        signals: RunSignals | None = None,
    ) -> PropertyResult:
        tab: SignalTable = _signals(traj, ca, signals).table(self.points, self.max_dt)
        g = tab.grid
        try:
            ev = evaluate(self.formula, tab, dict(constants or {}), self.tolerance)
        except EvaluationFailure as exc:
            t, loc, j, state = _at(g, traj, exc.index)
            why = f"{self.text!r} cannot be evaluated: {exc}"
            return self._fail(Violation(t, loc, math.nan, why, j, state), -math.inf)
        r_all, b_all = ev.run(self.formula)
        r0, b0 = float(r_all[0]), bool(b_all[0] == 1.0)
        if b0 and not math.isnan(r0):
            return self._ok(r0)
        i, leaf = ev.decisive(self.formula, 0)
        t, loc, j, state = _at(g, traj, i)
        leaf_value = float(ev.run(leaf)[0][i])
        if math.isnan(r0):
            why = f"{self.text!r} is not a number (NaN)"
        else:
            why = f"{self.text!r} is violated (robustness {r0:.6g})"
        where = "" if isinstance(leaf, InLocation) else f": {_leaf_text(leaf)!r} is {leaf_value:.6g}"
        return self._fail(Violation(t, loc, _finite_or_none(r0) if not math.isinf(r0) else r0,
                                    f"{why}; decided at t={t:.9g} in {loc!r}{where}", j, state),
                          r0 if not math.isnan(r0) else -math.inf)


def build_stl_property(
    name: str,
    formula: str,
    *,
    known: Iterable[str] | None = None,
    locations: Iterable[str] | None = None,
    points: int = 100,
    max_dt: float | None = None,
    tolerance: float = 0.0,
) -> StlProperty:
    """An :class:`StlProperty` from a formula string (``known``: names the comparisons may use;
    ``locations``: names ``in(...)`` may use; both unchecked when ``None``).

    >>> p = build_stl_property("safe", "always (not (in(fall) and x < -1))")
    >>> p.kind
    'stl'
    """
    try:
        parsed = parse_stl(formula, known, locations)
    except StlSyntaxError as exc:
        raise StlSyntaxError(f"property {name!r}: STL formula {formula!r}: {exc}", exc.offset) from None
    return StlProperty(name, parsed, formula, points, max_dt, tolerance)

