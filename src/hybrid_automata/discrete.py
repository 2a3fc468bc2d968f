"""The discrete semantics of one run: truth of atoms at an instant, enabled edges (guard and
target invariant), spent surfaces, and the run's typed stops (see docs/semantics.md)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .boundary import AtomScales, PointView, surface_key
from .condition_tree import evaluate_condition_decided_first
from .errors import HybridAutomatonError
from .expressions import condition_atoms, evaluate_condition
from .model import Edge, FloatArray, HybridAutomaton
from .options import SimulationOptions
from .runtime import CompiledAutomaton, CompiledLocation
from .slot_values import SlotValues

__all__ = ["DiscretePhase", "RunStop"]

#: Euler: an invariant violated by a jump's overshoot is tolerated while the flow brings it
#: back within this many steps (see :meth:`DiscretePhase.euler_reenters`).
EULER_REENTRY_STEPS = 10

#: How many point views :meth:`DiscretePhase.view` keeps per location (a jump asks for
#: several at the same instant: before and after it, with and without spent surfaces).
_VIEWS = 4


class RunStop(Exception):
    """Raised from inside the integrator to end the run with a cause."""

    def __init__(self, cause: str, t: float, message: str) -> None:
        super().__init__(message)
        self.cause = cause
        self.t = float(t)
        self.message = message
        #: ``(ts, ys)`` of a piece of flow that ended with this stop, when the raiser has one.
        self.points: tuple[FloatArray, FloatArray] | None = None



def _leaving(view: PointView, atom: Any) -> bool:
    """Whether ``atom`` (``>=``/``>``, on its band) held just before this instant and is about
    to fail along the source's flow: a side condition of the guard, such as ``x2 <= 1`` of a
    wall ``x1 == 1`` reached at the corner (1, 1). The jump did not cross its surface, so it is
    not spent: an edge through that surface (``x2 == 1``) may follow at the same instant."""
    return atom.kind in ("ge", "gt") and view.moving(atom) < 0


class DiscretePhase:
    """Truth at an instant for one run of ``automaton``.

    ``rhs(loc, t, y)`` is the run's flow (counted, with typed failures); ``spent`` holds the
    surfaces that jumps at the current instant relied on (the runner clears it when time
    advances).
    """

    def __init__(
        self,
        automaton: HybridAutomaton,
        compiled: CompiledAutomaton,
        options: SimulationOptions,
        rhs: Callable[[CompiledLocation, float, FloatArray], FloatArray],
    ) -> None:
        self.m = automaton
        self.ca = compiled
        self.opt = options
        self.rhs = rhs
        self.scales = AtomScales(dict(automaton.parameters))
        self.spent: set[str] = set()
        self._slots: dict[str, SlotValues] = {}
        self._views: dict[str, dict[tuple[float, bytes, frozenset[str]], PointView]] = {}
        #: Robustness trees of conditions that do not depend on the point, by (id of the
        #: location's SlotValues, id of the condition) (see hybrid_automata.segment_events).
        self.robustness: dict[tuple[int, int], Any] = {}

    def view(
        self, loc: CompiledLocation, t: float, y: FloatArray, spent: set[str] | None = None
    ) -> PointView:
        """The point view of ``loc`` at ``(t, y)``: the last :data:`_VIEWS` per location are
        reused, and a new one at the point of one of them (other spent surfaces) shares its
        values, bands and slopes."""
        frozen = frozenset(spent) if spent else frozenset()
        yb = y.tobytes()
        key = (t, yb, frozen)
        recent = self._views.get(loc.name)
        if recent is None:
            recent = self._views[loc.name] = {}
        else:
            found = recent.get(key)
            if found is not None:
                return found
        view = PointView(
            loc, t, y, event_tol=self.opt.event_tol, scales=self.scales, rhs=self.rhs, spent=frozen
        )
        for (t_k, y_k, _), other in recent.items():
            if t_k == t and y_k == yb:
                view.share_point(other)
                break
        if len(recent) >= _VIEWS:
            del recent[next(iter(recent))]
        recent[key] = view
        return view

    def slots(self, loc: CompiledLocation) -> SlotValues:
        """Resting-aware values of all atoms of ``loc`` (its guards and invariant)."""
        sv = self._slots.get(loc.name)
        if sv is None:
            atoms = [a for _, e in loc.edges for a in condition_atoms(e.guard)] + list(loc.invariant_atoms)

            def probe(
                t: float, y: FloatArray, tangent: FloatArray | None, loc: CompiledLocation = loc
            ) -> PointView:
                if tangent is None:
                    return self.view(loc, t, y)
                return PointView(
                    loc, t, y, event_tol=self.opt.event_tol, scales=self.scales, rhs=self.rhs, tangent=tangent
                )

            sv = SlotValues(loc, atoms, probe, self.opt.event_tol)
            self._slots[loc.name] = sv
        return sv

    def reset(self, idx: int, t: float, y: FloatArray) -> FloatArray:
        edge = self.m.edges[idx]
        try:
            y_new = self.ca.apply_reset(idx, t, y)
        except HybridAutomatonError as exc:
            raise RunStop(
                "solver_failure", t, f"edge {idx} ({edge.source} -> {edge.target}): reset failed: {exc}"
            ) from None
        except (ArithmeticError, ValueError, TypeError) as exc:
            raise RunStop(
                "non_finite", t, f"edge {idx} ({edge.source} -> {edge.target}): reset is undefined: {exc}"
            ) from None
        if not math.isfinite(y_new.dot(y_new)) and not np.isfinite(y_new).all():  # dot: cheap, may overflow
            raise RunStop(
                "non_finite", t, f"edge {idx} ({edge.source} -> {edge.target}): reset gave a non-finite state"
            )
        return y_new

    def enabled_edge(self, loc: CompiledLocation, t: float, y: FloatArray) -> tuple[int, FloatArray] | None:
        """The edge that fires at ``(t, y)`` and the state after its reset, or ``None``.

        Spends the surfaces the jump relies on: the guard's atoms on their boundary, and the
        target invariant's atoms on their boundary that the target's flow moves into.
        """
        view = self.view(loc, t, y, self.spent)
        forced_ok: bool | None = None
        for idx, edge in loc.edges:
            if self.is_forced(edge):
                if forced_ok is None:
                    forced_ok = self.time_cannot_pass(loc, t, y)
                if not forced_ok:
                    continue
            if not evaluate_condition_decided_first(edge.guard, view.clearly, view.holds_now):
                continue
            y_new = self.reset(idx, t, y)
            target = self.ca.locations[edge.target]
            tview = self.view(target, t, y_new, self.spent)
            if (
                self.opt.target_invariant == "check"
                and not evaluate_condition_decided_first(target.invariant, tview.clearly, tview.holds_now)
                and not self.euler_reenters(target, t, y_new)
            ):
                continue
            spent = {
                surface_key(a)
                for a in condition_atoms(edge.guard)
                if view.on_boundary(a) and not _leaving(view, a)
            }
            spent |= {
                surface_key(a)
                for a in target.invariant_atoms
                if tview.on_boundary(a) and (a.kind in ("eq", "ne") or tview.moving(a) > 0)
            }
            self.spent |= spent
            return idx, y_new
        return None

    def is_forced(self, edge: Edge) -> bool:
        """Whether ``edge`` is a "may" transition, fired only when time cannot pass."""
        return (edge.urgency or self.opt.transitions) == "forced"

    def time_cannot_pass(self, loc: CompiledLocation, t: float, y: FloatArray) -> bool:
        """An urgent location, or an invariant about to be violated: forced edges may fire."""
        return loc.location.urgent or not self.can_flow(loc, t, y)

    def can_flow(self, loc: CompiledLocation, t: float, y: FloatArray) -> bool:
        """Whether the invariant holds at ``(t, y)`` and just after along the flow."""
        view = self.view(loc, t, y)
        return evaluate_condition_decided_first(loc.invariant, view.clearly, view.holds_after)

    def euler_reenters(self, loc: CompiledLocation, t: float, y: FloatArray) -> bool:
        """Euler only: whether the flow from ``(t, y)`` re-enters the invariant soon.

        Euler checks guards once per step, so a jump may leave the state a little past the
        boundary (e.g. a bouncing ball slightly below the floor, moving up); that is a
        discretisation artefact, not blocking. A violated atom is tolerated when its signed
        function increases and, at that rate, returns to zero within
        ``EULER_REENTRY_STEPS`` steps.
        """
        if self.opt.method != "Euler" or t >= self.opt.t_end:
            return False
        view = self.view(loc, t, y)

        def recovering(atom: Any) -> bool:
            if view.holds_after(atom):
                return True
            if atom.kind not in ("ge", "gt"):
                return False
            rate = view.slope(atom)
            return rate > 0 and -view.value(atom) <= EULER_REENTRY_STEPS * self.opt.euler_dt * rate

        return evaluate_condition(loc.invariant, recovering)
