"""Event-accurate simulation of hybrid automata with ``scipy.integrate.solve_ivp``.

Semantics (see ``docs/semantics.md``):

* **Flow.** In each location the flow is integrated by ``solve_ivp`` (``method``, ``rtol``,
  ``atol``, ``max_step``; dense output). The solver stops only where a crossing can change
  an edge's enabledness or the invariant: one terminal event per outgoing edge (its guard's
  robustness rises through zero) and one for the invariant (its robustness falls through
  zero), see :mod:`hybrid_automata.events`. Between the solver's steps the dense output is
  also scanned (``dense_checks`` points a step) so that two crossings inside one step are not
  missed (:mod:`hybrid_automata.crossing_scan`).
* **Urgency and priority.** At every point where the run may jump (the start, after each
  event, after each jump), the outgoing edges are examined in order of ascending
  ``priority``, then declaration order; the first that is *enabled* fires at once. An edge is
  enabled when its guard holds at the instant and, with ``target_invariant="check"``, the
  target's invariant holds at the reset state. At an instant, non-strict atoms are closed
  (they hold on their scale-aware boundary band), strict atoms hold when they hold just
  after, and a surface that a jump at this instant relied on is judged just after (a wall is
  crossed once); see :mod:`hybrid_automata.boundary`.
* **Invariants.** When the invariant does not hold just after the current point and no
  edge is enabled, the run ends with cause ``blocked`` at that exact time.
* **Resets** assign the listed variables from the state before the jump; others keep
  their value.
* **Termination** (:data:`~hybrid_automata.trajectory.CAUSES`): ``t_end``; ``zeno`` when
  ``zeno_jumps`` jumps fall within ``zeno_window`` time units (this includes zero-time
  cycles); ``max_jumps``; ``blocked``; ``solver_failure`` (the integrator or a plug-in
  callable failed); ``non_finite`` (the state, its derivative or a condition stopped being
  finite or defined); ``memory_limit`` (the recorded trajectory passed ``max_memory_mb``).

``method="Euler"`` selects the fixed-step explicit Euler method with step ``euler_dt`` and
guards checked once per step (no crossing localisation), as used by many published
simulations; it is there for comparison.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from typing import Any

import numpy as np

from .boundary import BoundaryError
from .crossing_scan import first_hidden_crossing
from .discrete import DiscretePhase, RunStop
from .euler import euler_segment
from .flow_calls import FlowCalls
from .model import FloatArray, HybridAutomaton
from .options import SOLVE_IVP_METHODS, SimulationOptions
from .recording import TrajectoryRecorder
from .runtime import CompiledAutomaton, CompiledLocation
from .segment_events import TIME_RESOLUTION, segment_events
from .solver_restart import SolverPool
from .stepping import integrate_flow
from .trajectory import Jump, Segment, Termination, Trajectory
from .zeno import zeno_burst, zeno_limit

__all__ = ["SOLVE_IVP_METHODS", "SimulationOptions", "simulate"]

#: Flow segments in a row that may end without advancing time before the run is stopped.
_MAX_STALLS = 50

#: With ``record`` other than ``dense``, one ``solve_ivp`` call takes about this many steps.
_CHUNK_STEPS = 2000


class _Runner:
    def __init__(
        self,
        automaton: HybridAutomaton,
        options: SimulationOptions,
        progress: Callable[[float], None] | None,
        compiled: CompiledAutomaton | None = None,
    ) -> None:
        self.m = automaton
        self.opt = options
        # Hook for networks: an automaton that composes its locations on the fly supplies its
        # own compiled form (locations built on first access, see hybrid_automata.network).
        compile_lazily = getattr(automaton, "compile_for_simulation", None)
        if compile_lazily:
            self.ca: CompiledAutomaton = compile_lazily()
        elif compiled is not None and compiled.automaton is automaton:
            self.ca = compiled
        else:
            self.ca = CompiledAutomaton(automaton)
        self.progress = progress
        self.stats: dict[str, float] = {
            "segments": 0,
            "rhs_evaluations": 0,
            "solver_calls": 0,
            "missed_crossings_recovered": 0,
        }
        self.recorder = TrajectoryRecorder(automaton, options, self.stats)
        self.segments: list[Segment] = self.recorder.segments
        self.jumps: list[Jump] = self.recorder.jumps
        span = options.t_end - options.t0
        self.default_max_step = (
            options.max_step if options.max_step is not None else (span / 100 if span > 0 else math.inf)
        )
        self.flows = FlowCalls(automaton.variables, progress, options.t0)
        self.discrete = DiscretePhase(automaton, self.ca, options, self.flows.rhs)
        #: Flow segments in a row that ended without advancing time.
        self.stalled = 0
        self._last_stop = ""
        self._chunk_span = span / 1000 if span > 0 else math.inf
        self._solvers = SolverPool()

    def _zeno(self) -> str | None:
        return zeno_burst(self.jumps, self.opt)

    def _zeno_limit(self, t: float) -> str | None:
        return zeno_limit(self.jumps, self.opt, t)

    # -- continuous phase -----------------------------------------------------------------
    def _next_breakpoint(self, t: float, y: FloatArray) -> float:
        """The first breakpoint after ``t`` (or ``t_end``): where this flow segment must stop."""
        bps = self.m.breakpoints
        times = bps(t, y) if callable(bps) else bps
        eps = 1e-12 * max(1.0, abs(t))
        later = [float(b) for b in times if t + eps < b < self.opt.t_end]
        return min(later, default=self.opt.t_end)

    def _integrate(self, loc: CompiledLocation, t: float, y: FloatArray, j: int) -> tuple[float, FloatArray]:
        """Flow from ``(t, y)`` until the first event or ``t_end``; append the segment."""
        events = segment_events(self.discrete, loc, t, y, self.stalled)
        max_step = loc.location.max_step or self.default_max_step
        fun = self.flows.solver_rhs(loc)
        self.stats["solver_calls"] += 1
        t_bound = self._next_breakpoint(t, y)
        if self.opt.record != "dense":  # bounded memory: at most ~_CHUNK_STEPS steps a call
            t_bound = min(t_bound, t + self._chunk_span)
        slots = self.discrete.slots(loc)
        slots.following = True
        try:
            sol = integrate_flow(
                fun,
                t,
                y,
                t_bound,
                method=self.opt.method,
                events=events,
                rtol=self.opt.rtol,
                atol=self.opt.atol,
                max_step=max_step,
                first_step=self.opt.first_step,
                float_fun=True,
                pool=self._solvers,
            )
            if sol.status == -1:
                self.recorder.append(j, loc.name, sol.t, sol.y.T, sol.sol)
                t_fail, y_fail = float(sol.t[-1]), np.array(sol.y[:, -1], dtype=float)
                blowup = self._blowup(loc, t_fail, y_fail)
                if blowup is not None:
                    raise RunStop("non_finite", t_fail, f"location {loc.name!r}: {blowup} ({sol.message})")
                raise RunStop(
                    "solver_failure", t_fail, f"location {loc.name!r}: the solver failed: {sol.message}"
                )
            t_stop = float(sol.t[-1])
            y_stop = np.array(sol.y[:, -1], dtype=float)
            if len(sol.t) > 1 and t_stop > t:
                self._chunk_span = _CHUNK_STEPS * (t_stop - t) / (len(sol.t) - 1)
            self._last_stop = ", ".join(events[k].what for k in sol.fired)
            slots.trajectory = sol.sol
            stopped_by = [events[k] for k in sol.fired]  # every root at t_stop
            hidden = first_hidden_crossing(sol, events, t, t_stop, self.opt.dense_checks, stopped_by)
        except BoundaryError as exc:
            raise RunStop("non_finite", t, str(exc)) from None
        finally:
            slots.following = False
            slots.trajectory = None
        ts, ys = sol.t, sol.y.T
        if hidden is not None:
            self.stats["missed_crossings_recovered"] += 1
            t_stop, ev = hidden
            self._last_stop = ev.what
            y_stop = np.asarray(sol.sol(t_stop), dtype=float)
            keep = ts < t_stop
            ts = np.append(ts[keep], t_stop)
            ys = np.vstack([ys[keep], y_stop])
        self.recorder.append(j, loc.name, ts, ys, sol.sol)
        return t_stop, y_stop

    def _blowup(self, loc: CompiledLocation, t: float, y: FloatArray) -> str | None:
        """Describe a finite-time blow-up at a solver failure, or ``None``.

        The failure is a blow-up when the state evolves on a time scale
        ``(1 + |y|) / |dy/dt|`` (max norms) below 1e6 floating-point spacings of ``t``: no
        step the time axis can represent resolves it, so the state is escaping to infinity.
        """
        dy = self.flows.rhs(loc, t, y)  # raises non_finite itself when dy is not finite
        rate = float(np.max(np.abs(dy))) if dy.size else 0.0
        scale = 1.0 + float(np.max(np.abs(y))) if y.size else 1.0
        if rate > 0 and scale / rate < 1e6 * np.spacing(max(1.0, abs(t))):
            return (
                f"the state escapes to infinity near t={t:.12g} (|state| = {scale - 1:.3g}, "
                f"|derivative| = {rate:.3g})"
            )
        return None

    # -- main loop ------------------------------------------------------------------------
    def _stall_message(self, loc_name: str, t: float) -> str:
        what = self._last_stop or "an event"
        return (
            f"location {loc_name!r}: no progress at t={t:.12g}: {what} keeps stopping the integrator "
            "at the same instant without enabling an edge; try a larger simulation.event_tol "
            f"(now {self.opt.event_tol:g}) or check that condition for discontinuities"
        )

    def run(self) -> Trajectory:
        m, opt = self.m, self.opt
        t = opt.t0
        y = m.state_vector(m.initial_state)
        loc_name = m.initial_location
        started = _time.perf_counter()
        termination: Termination | None = None
        self.recorder.append(0, loc_name, np.array([t]), y.reshape(1, -1), None)
        try:
            while True:
                loc = self.ca.locations[loc_name]
                j = len(self.jumps)
                try:
                    enabled = self.discrete.enabled_edge(loc, t, y) if loc.edges else None
                    can_flow = enabled is not None or self.discrete.can_flow(loc, t, y)
                except BoundaryError as exc:
                    raise RunStop("non_finite", t, str(exc)) from None
                if enabled is not None:
                    if len(self.jumps) >= opt.max_jumps:
                        termination = Termination(
                            "max_jumps", t, loc_name, f"reached max_jumps={opt.max_jumps}"
                        )
                        break
                    idx, y_new = enabled
                    loc_name = self.recorder.jump(idx, t, y, y_new)
                    y = y_new
                    self.recorder.append(len(self.jumps), loc_name, np.array([t]), y.reshape(1, -1), None)
                    zeno = self._zeno()
                    if zeno is not None:
                        termination = Termination("zeno", t, loc_name, zeno)
                        break
                    continue
                if t >= opt.t_end:  # (before the blocking tests: the run is over, time need not pass)
                    termination = Termination("t_end", t, loc_name, f"reached t_end={opt.t_end:g}")
                    break
                if loc.location.urgent:  # no time may pass and no edge is enabled
                    termination = Termination(
                        "blocked", t, loc_name,
                        f"location {loc_name!r} is urgent (no time may pass) and no outgoing edge is "
                        f"enabled at t={t:.12g}",
                    )
                    break
                if not can_flow and not self.discrete.euler_reenters(loc, t, y):
                    view = self.discrete.view(loc, t, y)
                    failing = [a.text for a in loc.invariant_atoms if not view.holds_after(a)]
                    zeno = self._zeno_limit(t)
                    if zeno is not None:
                        termination = Termination("zeno", t, loc_name, zeno)
                        break
                    termination = Termination(
                        "blocked",
                        t,
                        loc_name,
                        f"invariant of location {loc_name!r} ({', '.join(failing) or 'false'}) is left at "
                        f"t={t:.12g} and no outgoing edge is enabled",
                    )
                    break
                t_before = t
                if opt.method == "Euler":
                    try:
                        t, y, ts, ys = euler_segment(loc, t, y, self.opt, self.flows.rhs, self.discrete)
                    except RunStop as stop:
                        if stop.points is not None:
                            self.recorder.append(j, loc.name, *stop.points, None)
                        raise
                    self.recorder.append(j, loc.name, ts, ys, None)
                else:
                    t, y = self._integrate(loc, t, y, j)
                if t - t_before > TIME_RESOLUTION * max(1.0, abs(t)):
                    self.stalled = 0
                    self.discrete.spent.clear()
                else:
                    self.stalled += 1
                if self.stalled > _MAX_STALLS:
                    raise RunStop("solver_failure", t, self._stall_message(loc_name, t))
                if not math.isfinite(y.dot(y)) and not np.isfinite(y).all():  # (dot: cheap, may overflow)
                    raise RunStop("non_finite", t, f"location {loc_name!r}: state not finite at t={t:.12g}")
                if self.progress is not None:
                    self.progress(t)
        except RunStop as stop:
            termination = Termination(
                stop.cause, stop.t, self.segments[-1].location if self.segments else loc_name, stop.message
            )
        assert termination is not None
        self.stats["rhs_evaluations"] = self.flows.evaluations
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
    compiled: CompiledAutomaton | None = None,
    **overrides: Any,
) -> Trajectory:
    """Simulate ``automaton`` from its initial condition and return the :class:`Trajectory`.

    ``overrides`` replace fields of ``options`` (e.g. ``simulate(m, t_end=5, rtol=1e-10)``).
    ``progress(t)`` is called after each flow segment. ``compiled``, a
    :class:`~hybrid_automata.runtime.CompiledAutomaton` of this same ``automaton`` object, is
    reused instead of compiling again (a campaign evaluates signals with it afterwards).

    >>> from hybrid_automata.model import HybridAutomaton, location_from_text
    >>> m = HybridAutomaton("decay", ("x",), (location_from_text("a", {"x": "-x"}),), (), "a", {"x": 1.0})
    >>> round(simulate(m, t_end=1.0, rtol=1e-10, atol=1e-12).final_state["x"], 8)
    0.36787944
    """
    opt = options or SimulationOptions()
    if overrides:
        opt = opt.with_changes(**overrides)
    return _Runner(automaton, opt, progress, compiled).run()
