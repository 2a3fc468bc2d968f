"""Event-accurate simulation of hybrid automata with ``scipy.integrate.solve_ivp``.

Semantics (see ``docs/semantics.md``):

* **Flow.** In each location the flow is integrated by ``solve_ivp`` (``method``, ``rtol``,
  ``atol``, ``max_step``; dense output). Every atom of every outgoing guard is a terminal
  event that fires when the atom becomes true (direction +1 on its signed function ``s``);
  every atom of the invariant is a terminal event that fires when it becomes false
  (direction -1). Between the solver's steps the dense output is also sampled
  (``dense_checks`` points a step) so that two crossings inside one step are not missed.
* **Urgency and priority.** At every point where the run may jump (the start, after each
  event, after each jump), the outgoing edges are examined in order of ascending
  ``priority``, then declaration order; the first whose guard *genuinely holds* fires at
  once. A guard genuinely holds when it holds now *and just after* along the flow: an atom
  on its boundary (``|s| <= event_tol``) counts as true when ``s`` is increasing there
  (``ge``/``gt``), as it is for a crossing in progress, and as false when ``s`` is
  decreasing. This is what stops an edge from re-firing on the boundary it just crossed.
* **Invariants.** When the invariant does not hold just after the current point and no
  edge is enabled, the run ends with cause ``blocked`` at that exact time.
* **Resets** assign the listed variables from the state before the jump; others keep
  their value.
* **Termination** (:data:`~hybrid_automata.trajectory.CAUSES`): ``t_end``; ``zeno`` when
  ``zeno_jumps`` jumps fall within ``zeno_window`` time units (this includes zero-time
  cycles); ``max_jumps``; ``blocked``; ``solver_failure`` (the integrator or a plug-in
  callable failed); ``non_finite`` (the state or its derivative stopped being finite).

``method="Euler"`` selects the fixed-step explicit Euler method with step ``euler_dt`` and
guards checked once per step (no crossing localisation), as used by many published
simulations; it is there for comparison.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import scipy.integrate
import scipy.optimize

from .errors import HybridAutomatonError, InvalidOptionError
from .expressions import Atom, condition_atoms, evaluate_condition
from .model import URGENCIES, Edge, FloatArray, HybridAutomaton
from .runtime import CompiledAutomaton, CompiledLocation, Scope
from .trajectory import Jump, Segment, Termination, Trajectory

__all__ = ["SOLVE_IVP_METHODS", "SimulationOptions", "simulate"]

SOLVE_IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")

#: Euler: an invariant violated by a jump's overshoot is tolerated while the flow brings it
#: back within this many steps (see ``_Runner._euler_reenters``).
_EULER_REENTRY_STEPS = 10


@dataclass(frozen=True)
class SimulationOptions:
    """Options of a run. Times are in the model's time unit.

    ``max_step=None`` bounds the step to ``(t_end - t0) / 100`` so that sign changes of the
    event functions cannot hide inside a long step; ``math.inf`` lifts the bound.
    ``event_tol`` is the absolute band ``|s| <= event_tol`` within which an atom counts as on
    its boundary.
    """

    t_end: float = 10.0
    t0: float = 0.0
    method: str = "RK45"
    rtol: float = 1e-8
    atol: float = 1e-10
    max_step: float | None = None
    first_step: float | None = None
    euler_dt: float = 2e-3
    max_jumps: int = 10_000
    zeno_jumps: int = 10
    zeno_window: float = 1e-2
    event_tol: float = 1e-9
    dense_checks: int = 8
    #: Default urgency of edges with ``urgency=None``: "urgent" or "forced" (see Edge).
    transitions: str = "urgent"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.t_end) and math.isfinite(self.t0)) or self.t_end < self.t0:
            raise InvalidOptionError(f"t_end must be finite and >= t0={self.t0}, got {self.t_end!r}")
        if self.method not in (*SOLVE_IVP_METHODS, "Euler"):
            raise InvalidOptionError(
                f"unknown method {self.method!r}; known methods: {', '.join((*SOLVE_IVP_METHODS, 'Euler'))}"
            )
        for name in ("rtol", "atol", "euler_dt", "zeno_window", "event_tol"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and v > 0 and math.isfinite(v)):
                raise InvalidOptionError(f"{name} must be a positive number, got {v!r}")
        if self.max_step is not None and not self.max_step > 0:
            raise InvalidOptionError(f"max_step must be positive, got {self.max_step!r}")
        if self.transitions not in URGENCIES:
            raise InvalidOptionError(
                f"transitions must be one of {', '.join(URGENCIES)}, got {self.transitions!r}"
            )
        for name in ("max_jumps", "zeno_jumps", "dense_checks"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise InvalidOptionError(f"{name} must be a positive integer, got {v!r}")

    def with_changes(self, **kw: Any) -> SimulationOptions:
        return replace(self, **kw)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        if d["max_step"] is not None and math.isinf(d["max_step"]):
            d["max_step"] = "inf"
        return d


#: Flow segments in a row that may end without advancing time before the run is stopped.
_MAX_STALLS = 50


class _Stop(Exception):
    """Raised from inside the integrator to end the run with a cause."""

    def __init__(self, cause: str, t: float, message: str) -> None:
        super().__init__(message)
        self.cause = cause
        self.t = float(t)
        self.message = message


@dataclass
class _Event:
    """One event function: an atom of a guard (becoming true) or of the invariant (becoming
    false), or a re-arm event for a guard atom that starts on its boundary."""

    atom: Atom
    role: str  # "guard" | "invariant" | "rearm"
    direction: float
    offset: float = 0.0  # hysteresis: the event function is s + offset (or |s| + offset)
    absolute: bool = False


class _PointView:
    """Atom values at one point ``(t, y)`` of one location, their slopes along the flow and
    their truth "just after" (see the module docstring), computed once each."""

    def __init__(self, runner: _Runner, loc: CompiledLocation, t: float, y: FloatArray) -> None:
        self.runner = runner
        self.loc = loc
        self.t = t
        self.y = y
        self.scope = Scope(loc, t, y)
        self._dy: FloatArray | None = None
        self._truth: dict[int, bool] = {}

    def slope(self, atom: Atom, s: float) -> float:
        """Forward difference of the atom's signed function along the flow."""
        if self._dy is None:
            self._dy = self.runner._rhs(self.loc, self.t, self.y)
        h = 1e-7 * max(1.0, abs(self.t))
        return (self.loc.atom_value(atom, self.t + h, self.y + h * self._dy) - s) / h

    def truth_after(self, atom: Atom) -> bool:
        key = id(atom)
        if key in self._truth:
            return self._truth[key]
        tol = self.runner.opt.event_tol
        s = self.loc.atom_value(atom, self.t, self.y, self.scope)
        if not math.isfinite(s):
            raise _Stop("non_finite", self.t, f"condition {atom.text!r} is not finite at t={self.t:.12g}")
        if atom.kind in ("eq", "ne"):
            result = atom.holds(s, tol)
        elif abs(s) > tol:
            result = s > 0
        else:
            ds = self.slope(atom, s)
            result = ds > 0 if abs(ds) > tol else atom.kind == "ge"
        self._truth[key] = result
        return result


class _Runner:
    def __init__(
        self, automaton: HybridAutomaton, options: SimulationOptions, progress: Callable[[float], None] | None
    ) -> None:
        self.m = automaton
        self.opt = options
        # Hook for networks: an automaton that composes its locations on the fly supplies its
        # own compiled form (locations built on first access, see hybrid_automata.network).
        compile_lazily = getattr(automaton, "compile_for_simulation", None)
        self.ca: CompiledAutomaton = compile_lazily() if compile_lazily else CompiledAutomaton(automaton)
        self.progress = progress
        self.segments: list[Segment] = []
        self.jumps: list[Jump] = []
        self.stats: dict[str, float] = {
            "segments": 0,
            "rhs_evaluations": 0,
            "solver_calls": 0,
            "missed_crossings_recovered": 0,
        }
        span = options.t_end - options.t0
        self.default_max_step = (
            options.max_step if options.max_step is not None else (span / 100 if span > 0 else math.inf)
        )

    # -- truth of atoms at a point, "just after" along the flow ---------------------------
    def _after_truth(self, loc: CompiledLocation, t: float, y: FloatArray) -> Callable[[Atom], bool]:
        return _PointView(self, loc, t, y).truth_after

    def _rhs(self, loc: CompiledLocation, t: float, y: FloatArray) -> FloatArray:
        self.stats["rhs_evaluations"] += 1
        try:
            dy = loc.flow(t, y)
        except _Stop:
            raise
        except HybridAutomatonError as exc:
            prefix = f"location {loc.name!r}: "
            msg = str(exc) if str(exc).startswith(prefix) else prefix + str(exc)
            raise _Stop("solver_failure", t, msg) from None
        except (np.linalg.LinAlgError, ArithmeticError) as exc:
            raise _Stop(
                "solver_failure", t, f"location {loc.name!r}: flow failed at t={t:.12g}: {exc}"
            ) from None
        if dy.shape != y.shape:
            raise _Stop(
                "solver_failure",
                t,
                f"location {loc.name!r}: flow returned shape {dy.shape}, expected {y.shape}",
            )
        if not np.all(np.isfinite(dy)):
            bad = [v for v, d in zip(self.m.variables, dy, strict=True) if not math.isfinite(d)]
            raise _Stop(
                "non_finite",
                t,
                f"location {loc.name!r}: derivative of {', '.join(bad)} is not finite at t={t:.12g}",
            )
        return dy

    # -- discrete phase -------------------------------------------------------------------
    def _is_forced(self, edge: Edge) -> bool:
        """Whether ``edge`` is a "may" transition fired only when time cannot pass."""
        return (edge.urgency or self.opt.transitions) == "forced"

    def _time_cannot_pass(self, loc: CompiledLocation, t: float, y: FloatArray) -> bool:
        """An urgent location, or an invariant about to be violated: forced edges may fire."""
        return loc.location.urgent or not self._invariant_ok(loc, t, y)

    def _enabled_edge(self, loc: CompiledLocation, t: float, y: FloatArray) -> int | None:
        truth = self._after_truth(loc, t, y)
        forced_ok: bool | None = None
        for idx, edge in loc.edges:
            if self._is_forced(edge):
                if forced_ok is None:
                    forced_ok = self._time_cannot_pass(loc, t, y)
                if not forced_ok:
                    continue
            if evaluate_condition(edge.guard, truth):
                return idx
        return None

    def _invariant_ok(self, loc: CompiledLocation, t: float, y: FloatArray) -> bool:
        return evaluate_condition(loc.invariant, self._after_truth(loc, t, y))

    def _jump(self, idx: int, t: float, y: FloatArray) -> tuple[str, FloatArray]:
        edge = self.m.edges[idx]
        try:
            y_new = self.ca.apply_reset(idx, t, y)
        except HybridAutomatonError as exc:
            raise _Stop(
                "solver_failure", t, f"edge {idx} ({edge.source} -> {edge.target}): reset failed: {exc}"
            ) from None
        if not np.all(np.isfinite(y_new)):
            raise _Stop(
                "non_finite", t, f"edge {idx} ({edge.source} -> {edge.target}): reset gave a non-finite state"
            )
        self.jumps.append(
            Jump(
                t=t,
                j=len(self.jumps) + 1,
                source=edge.source,
                target=edge.target,
                label=edge.label,
                edge=idx,
                state_before=self.m.state_dict(y),
                state_after=self.m.state_dict(y_new),
            )
        )
        return edge.target, y_new

    def _zeno(self) -> str | None:
        n = self.opt.zeno_jumps
        if len(self.jumps) >= n:
            span = self.jumps[-1].t - self.jumps[-n].t
            if span <= self.opt.zeno_window:
                return (
                    f"{n} jumps within {span:.3g} time units (zeno_window={self.opt.zeno_window:g}); "
                    f"the run accumulates jumps near t={self.jumps[-1].t:.12g}"
                )
        return None

    # -- continuous phase -----------------------------------------------------------------
    def _events(self, loc: CompiledLocation, t: float, y: FloatArray) -> list[_Event]:
        """The event functions of one flow segment starting at ``(t, y)``.

        An atom that starts on its boundary (``|s| <= event_tol``) would make the solver
        report a crossing at the very start. Such atoms get a hysteresis offset instead:
        a guard atom that already holds there is re-armed only once ``s`` has dropped below
        ``-event_tol``; one that is stationary on its boundary fires only once ``s`` exceeds
        ``+event_tol``; an invariant atom stationary on its boundary fails once ``s`` is below
        ``-event_tol``. Atoms moving away from their event side need no offset.
        """
        events: list[_Event] = []
        tol = self.opt.event_tol
        view = _PointView(self, loc, t, y)
        truth, slope, scope = view.truth_after, view.slope, view.scope
        seen: set[int] = set()
        for _, edge in loc.edges:
            if self._is_forced(edge):
                continue  # decided where the invariant fails, whose atoms are events below
            for atom in condition_atoms(edge.guard):
                if id(atom) in seen:
                    continue
                seen.add(id(atom))
                s = loc.atom_value(atom, t, y, scope)
                on_boundary = abs(s) <= tol
                if atom.kind in ("eq", "ne"):
                    # Leaving the boundary band, or crossing zero in either direction.
                    events.append(
                        _Event(atom, "guard", 1.0, -tol, absolute=True)
                        if on_boundary
                        else _Event(atom, "guard", 0.0)
                    )
                elif not on_boundary:
                    events.append(_Event(atom, "guard", 1.0))
                elif truth(atom):
                    # Has just crossed into its true side (or rests on it): watch for it to
                    # come back before arming it again.
                    events.append(_Event(atom, "rearm", -1.0, tol))
                elif slope(atom, s) < -tol:
                    events.append(_Event(atom, "guard", 1.0))
                else:
                    events.append(_Event(atom, "guard", 1.0, -tol))
        for atom in loc.invariant_atoms:
            s = loc.atom_value(atom, t, y, scope)
            on_boundary = abs(s) <= tol
            if atom.kind in ("eq", "ne"):
                events.append(
                    _Event(atom, "invariant", 1.0, -tol, absolute=True)
                    if on_boundary
                    else _Event(atom, "invariant", 0.0)
                )
            elif on_boundary and abs(slope(atom, s)) <= tol:
                events.append(_Event(atom, "invariant", -1.0, tol))
            else:
                events.append(_Event(atom, "invariant", -1.0))
        return events

    def _next_breakpoint(self, t: float, y: FloatArray) -> float:
        """The first breakpoint after ``t`` (or ``t_end``): where this flow segment must stop."""
        bps = self.m.breakpoints
        times = bps(t, y) if callable(bps) else bps
        eps = 1e-12 * max(1.0, abs(t))
        later = [float(b) for b in times if t + eps < b < self.opt.t_end]
        return min(later, default=self.opt.t_end)

    def _integrate(self, loc: CompiledLocation, t: float, y: FloatArray, j: int) -> tuple[float, FloatArray]:
        """Flow from ``(t, y)`` until the first event or ``t_end``; append the segment."""
        events = self._events(loc, t, y)
        max_step = loc.location.max_step or self.default_max_step
        fun = lambda tt, yy: self._rhs(loc, tt, yy)  # noqa: E731

        def make(ev: _Event) -> Callable[[float, FloatArray], float]:
            def g(tt: float, yy: FloatArray) -> float:
                value = loc.atom_value(ev.atom, tt, yy)
                return (abs(value) if ev.absolute else value) + ev.offset

            g.terminal = True  # type: ignore[attr-defined]
            g.direction = ev.direction  # type: ignore[attr-defined]
            return g

        fns = [make(ev) for ev in events]
        self.stats["solver_calls"] += 1
        kwargs: dict[str, Any] = {"rtol": self.opt.rtol, "atol": self.opt.atol, "max_step": max_step}
        if self.opt.first_step is not None:
            kwargs["first_step"] = self.opt.first_step
        sol = scipy.integrate.solve_ivp(
            fun,
            (t, self._next_breakpoint(t, y)),
            y,
            method=self.opt.method,
            events=fns or None,
            dense_output=True,
            **kwargs,
        )
        if sol.status == -1:
            self._append(j, loc.name, sol.t, sol.y.T, sol.sol)
            t_fail, y_fail = float(sol.t[-1]), np.array(sol.y[:, -1], dtype=float)
            blowup = self._blowup(loc, t_fail, y_fail)
            if blowup is not None:
                raise _Stop("non_finite", t_fail, f"location {loc.name!r}: {blowup} ({sol.message})")
            raise _Stop("solver_failure", t_fail, f"location {loc.name!r}: solve_ivp failed: {sol.message}")
        t_stop = float(sol.t[-1])
        y_stop = np.array(sol.y[:, -1], dtype=float)
        # Crossings that hid between two steps (an even number of sign changes).
        missed = self._scan_missed(sol, fns, events, t, t_stop)
        ts, ys = sol.t, sol.y.T
        if missed is not None:
            self.stats["missed_crossings_recovered"] += 1
            t_stop = missed
            y_stop = np.asarray(sol.sol(t_stop), dtype=float)
            keep = ts < t_stop
            ts = np.append(ts[keep], t_stop)
            ys = np.vstack([ys[keep], y_stop])
        self._append(j, loc.name, ts, ys, sol.sol)
        return t_stop, y_stop

    def _blowup(self, loc: CompiledLocation, t: float, y: FloatArray) -> str | None:
        """Describe a finite-time blow-up at a solver failure, or ``None``.

        The failure is a blow-up when the state evolves on a time scale
        ``(1 + |y|) / |dy/dt|`` (max norms) below 1e6 floating-point spacings of ``t``: no
        step the time axis can represent resolves it, so the state is escaping to infinity.
        """
        dy = self._rhs(loc, t, y)  # raises non_finite itself when dy is not finite
        rate = float(np.max(np.abs(dy))) if dy.size else 0.0
        scale = 1.0 + float(np.max(np.abs(y))) if y.size else 1.0
        if rate > 0 and scale / rate < 1e6 * np.spacing(max(1.0, abs(t))):
            return (
                f"the state escapes to infinity near t={t:.12g} (|state| = {scale - 1:.3g}, "
                f"|derivative| = {rate:.3g})"
            )
        return None

    def _scan_missed(
        self,
        sol: Any,
        fns: list[Callable[[float, FloatArray], float]],
        events: list[_Event],
        t0: float,
        t_stop: float,
    ) -> float | None:
        if not fns or sol.sol is None or len(sol.t) < 2:
            return None
        k = self.opt.dense_checks
        steps = [(a, b) for a, b in zip(sol.t[:-1], sol.t[1:], strict=True) if b > a]
        if not steps:
            return None
        # Every sample point once, point by point (so that event functions sharing work at one
        # state, e.g. through a plug-in's memo, evaluate it once).
        grid = np.unique(np.concatenate([np.linspace(a, b, k + 1) for a, b in steps]))
        states = sol.sol(grid)
        vals = np.array([[fn(float(tt), states[:, i]) for fn in fns] for i, tt in enumerate(grid)])
        for i in range(len(grid) - 1):
            earliest: float | None = None
            for e, (fn, ev) in enumerate(zip(fns, events, strict=True)):
                g0, g1 = vals[i, e], vals[i + 1, e]
                crosses = (
                    (g0 < 0 <= g1)
                    if ev.direction > 0
                    else (g0 > 0 >= g1)
                    if ev.direction < 0
                    else (g0 * g1 < 0)
                )
                if not crosses:
                    continue
                lo, hi = float(grid[i]), float(grid[i + 1])
                if lo <= t0 and abs(g0) <= self.opt.event_tol:
                    continue
                # The grid values come from a vectorised dense-output call; re-evaluated one
                # point at a time they can differ in the last bits, so a crossing that ends
                # exactly on zero may show no sign change: take the endpoint nearest zero.
                f_lo, f_hi = fn(lo, sol.sol(lo)), fn(hi, sol.sol(hi))
                if f_lo * f_hi > 0 or f_lo == 0 or f_hi == 0:
                    root = lo if abs(f_lo) < abs(f_hi) else hi
                else:
                    root = scipy.optimize.brentq(
                        lambda tt, fn=fn: fn(tt, sol.sol(tt)),
                        lo,
                        hi,
                        xtol=1e-14,
                        rtol=4 * np.finfo(float).eps,
                    )
                if root < t_stop - 1e-12 * max(1.0, abs(t_stop)) and (earliest is None or root < earliest):
                    earliest = float(root)
            if earliest is not None:
                return earliest
        return None

    def _append(self, j: int, location: str, ts: FloatArray, ys: FloatArray, dense: Any) -> None:
        self.stats["segments"] += 1
        ts = np.asarray(ts, dtype=float)
        ys = np.asarray(ys, dtype=float).reshape(len(ts), -1)
        if self.segments and self.segments[-1].j == j:
            prev = self.segments[-1]
            prev_dense = prev.dense
            t_split = prev.t_end

            def merged(tt: float, a: Any = prev_dense, b: Any = dense, ts_: float = t_split) -> FloatArray:
                return np.asarray((a if tt <= ts_ else b)(tt), dtype=float)

            was_point = len(prev.ts) == 1
            prev.ts = np.concatenate([prev.ts, ts[1:]])
            prev.ys = np.vstack([prev.ys, ys[1:]])
            prev.t_end = float(ts[-1])
            if was_point:
                prev.dense = dense
            else:
                prev.dense = merged if (prev_dense is not None and dense is not None) else None
            return
        self.segments.append(
            Segment(
                j=j, location=location, t_start=float(ts[0]), t_end=float(ts[-1]), ts=ts, ys=ys, dense=dense
            )
        )

    def _euler(self, loc: CompiledLocation, t: float, y: FloatArray, j: int) -> tuple[float, FloatArray]:
        """Fixed-step Euler until a guard holds or the invariant fails at a step's end."""
        dt = self.opt.euler_dt
        t_end = self.opt.t_end
        ts = [t]
        ys = [y.copy()]
        try:
            while t < t_end - 1e-12 * max(1.0, abs(t_end)):
                h = min(dt, t_end - t)
                y = y + h * self._rhs(loc, t, y)
                t = t + h
                if t_end - t <= 1e-12 * max(1.0, abs(t_end)):
                    t = float(t_end)  # no sliver step (and no endless loop) from rounding of t
                ts.append(t)
                ys.append(y.copy())
                if not np.all(np.isfinite(y)):
                    raise _Stop("non_finite", t, f"location {loc.name!r}: state is not finite at t={t:.12g}")
                scope = Scope(loc, t, y)
                holds = lambda a, s=scope: a.holds(loc.atom_value(a, s.t, s.y, s))  # noqa: E731
                if any(evaluate_condition(e.guard, holds) for _, e in loc.edges):
                    break
                if not evaluate_condition(loc.invariant, holds):
                    break
        finally:
            self._append(j, loc.name, np.array(ts), np.array(ys), None)
        return t, y

    def _euler_reenters(self, loc: CompiledLocation, t: float, y: FloatArray) -> bool:
        """Euler only: whether the flow from ``(t, y)`` re-enters the invariant soon.

        Euler checks guards once per step, so a jump may leave the state a little past the
        boundary (e.g. a bouncing ball slightly below the floor, moving up); that is a
        discretisation artefact, not blocking. A violated atom is tolerated when its signed
        function increases and, at that rate, returns to zero within
        ``_EULER_REENTRY_STEPS`` steps.
        """
        if self.opt.method != "Euler" or t >= self.opt.t_end:
            return False
        truth = self._after_truth(loc, t, y)
        dy = self._rhs(loc, t, y)
        h = 1e-7 * max(1.0, abs(t))

        def recovering(atom: Atom) -> bool:
            if truth(atom):
                return True
            if atom.kind not in ("ge", "gt"):
                return False
            s = loc.atom_value(atom, t, y)
            rate = (loc.atom_value(atom, t + h, y + h * dy) - s) / h
            return rate > 0 and -s <= _EULER_REENTRY_STEPS * self.opt.euler_dt * rate

        return evaluate_condition(loc.invariant, recovering)

    # -- main loop ------------------------------------------------------------------------
    def run(self) -> Trajectory:
        m, opt = self.m, self.opt
        t = opt.t0
        y = m.state_vector(m.initial_state)
        loc_name = m.initial_location
        started = _time.perf_counter()
        termination: Termination | None = None
        stalled = 0
        self._append(0, loc_name, np.array([t]), y.reshape(1, -1), None)
        try:
            while True:
                loc = self.ca.locations[loc_name]
                j = len(self.jumps)
                idx = self._enabled_edge(loc, t, y) if loc.edges else None
                if idx is not None:
                    if len(self.jumps) >= opt.max_jumps:
                        termination = Termination(
                            "max_jumps", t, loc_name, f"reached max_jumps={opt.max_jumps}"
                        )
                        break
                    loc_name, y = self._jump(idx, t, y)
                    self._append(len(self.jumps), loc_name, np.array([t]), y.reshape(1, -1), None)
                    zeno = self._zeno()
                    if zeno is not None:
                        termination = Termination("zeno", t, loc_name, zeno)
                        break
                    continue
                if loc.location.urgent:
                    termination = Termination(
                        "blocked", t, loc_name,
                        f"location {loc_name!r} is urgent (no time may pass) and no outgoing edge is "
                        f"enabled at t={t:.12g}",
                    )
                    break
                if not self._invariant_ok(loc, t, y) and not self._euler_reenters(loc, t, y):
                    failing = [a.text for a in loc.invariant_atoms if not self._after_truth(loc, t, y)(a)]
                    termination = Termination(
                        "blocked",
                        t,
                        loc_name,
                        f"invariant of location {loc_name!r} ({', '.join(failing) or 'false'}) is left at "
                        f"t={t:.12g} and no outgoing edge is enabled",
                    )
                    break
                if t >= opt.t_end:
                    termination = Termination("t_end", t, loc_name, f"reached t_end={opt.t_end:g}")
                    break
                t_before = t
                if opt.method == "Euler":
                    t, y = self._euler(loc, t, y, j)
                else:
                    t, y = self._integrate(loc, t, y, j)
                stalled = stalled + 1 if t - t_before <= 1e-12 * max(1.0, abs(t)) else 0
                if stalled > _MAX_STALLS:
                    raise _Stop(
                        "solver_failure",
                        t,
                        f"location {loc_name!r}: no progress at t={t:.12g}: events keep firing at the "
                        "same instant without enabling an edge",
                    )
                if not np.all(np.isfinite(y)):
                    raise _Stop("non_finite", t, f"location {loc_name!r}: state is not finite at t={t:.12g}")
                if self.progress is not None:
                    self.progress(t)
        except _Stop as stop:
            termination = Termination(
                stop.cause, stop.t, self.segments[-1].location if self.segments else loc_name, stop.message
            )
        assert termination is not None
        self.stats["wall_time_s"] = _time.perf_counter() - started
        self.stats["jumps"] = len(self.jumps)
        return Trajectory(
            automaton=m.name,
            variables=m.variables,
            segments=self.segments,
            jumps=self.jumps,
            termination=termination,
            options=opt.to_dict(),
            stats=dict(self.stats),
        )


def simulate(
    automaton: HybridAutomaton,
    options: SimulationOptions | None = None,
    *,
    progress: Callable[[float], None] | None = None,
    **overrides: Any,
) -> Trajectory:
    """Simulate ``automaton`` from its initial condition and return the :class:`Trajectory`.

    ``overrides`` replace fields of ``options`` (e.g. ``simulate(m, t_end=5, rtol=1e-10)``).
    ``progress(t)`` is called after each flow segment.

    >>> from hybrid_automata.model import HybridAutomaton, location_from_text
    >>> m = HybridAutomaton("decay", ("x",), (location_from_text("a", {"x": "-x"}),), (), "a", {"x": 1.0})
    >>> round(simulate(m, t_end=1.0, rtol=1e-10, atol=1e-12).final_state["x"], 8)
    0.36787944
    """
    opt = options or SimulationOptions()
    if overrides:
        opt = opt.with_changes(**overrides)
    return _Runner(automaton, opt, progress).run()
