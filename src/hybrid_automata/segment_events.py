"""The event functions of one flow segment (the rules are in :mod:`hybrid_automata.events`)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .boundary import BoundaryError, PointView
from .discrete import DiscretePhase, RunStop
from .events import Robustness, SegmentEvent, SlotValues, build_robustness, edge_offset, invariant_offset
from .expressions import Condition, condition_atoms, evaluate_condition
from .model import FloatArray
from .runtime import CompiledLocation

__all__ = ["TIME_RESOLUTION", "segment_events"]

#: Relative time resolution: segments shorter than this make no progress.
TIME_RESOLUTION = 1e-12

Scalar = Callable[[float, FloatArray], float]
#: ``(ts, ys, n)``: the values at the first ``n`` grid points.
Grid = Callable[[np.ndarray, np.ndarray, int], np.ndarray]


def _condition_band(cond: Condition, view: PointView) -> float:
    return max((view.band(a) for a in condition_atoms(cond)), default=view.event_tol)


def _robustness(phase: DiscretePhase, cond: Condition, slots: SlotValues, view: PointView) -> Robustness:
    """``build_robustness(cond, slots, view)``, kept per location and condition when
    ``cond`` has no ``==``/``!=`` atom: its tree then does not depend on the point."""
    key = (id(slots), id(cond))
    rob = phase.robustness.get(key)
    if rob is None:
        rob = build_robustness(cond, slots, view)
        if all(a.kind in ("ge", "gt") for a in condition_atoms(cond)):
            phase.robustness[key] = rob
    return rob


def _scalar(rob: Robustness, slots: SlotValues) -> Scalar:
    return slots.value_function(rob.source, rob.compiled)


def _grid(rob: Robustness, slots: SlotValues) -> Grid:
    """``rho`` over the first ``n`` grid points, for a tree that reads some slot (compiled on
    the first call: most segments are never scanned)."""
    psi = slots.grid

    def g(ts: np.ndarray, ys: np.ndarray, n: int) -> np.ndarray:
        return rob.compiled_grid(psi(ts, ys))[:n]

    return g


def _raw(slots: SlotValues, i: int) -> Scalar:
    def g(t: float, y: FloatArray) -> float:
        return slots.raw(t, y)[i]

    return g


def _raw_grid(slots: SlotValues, i: int) -> Grid:
    def g(ts: np.ndarray, ys: np.ndarray, n: int) -> np.ndarray:
        return slots.raw_grid(ts, ys)[i, :n]

    return g


def _guarded(rob: Robustness, slots: SlotValues, term: Scalar) -> Scalar:
    """``min(rho_guard, term)``; while the guard is false the minimum has the guard's sign,
    so the (possibly costly) target term is evaluated only where the guard holds."""

    constant = rob.constant
    if constant is not None:

        def constant_guard(t: float, y: FloatArray) -> float:
            return constant if constant < 0 else min(constant, term(t, y))

        return constant_guard
    rho = slots.value_function(rob.source, rob.compiled)

    def guard(t: float, y: FloatArray) -> float:
        value = rho(t, y)
        return value if value < 0 else min(value, term(t, y))

    return guard


def _guarded_grid(rob: Robustness, slots: SlotValues, term: Scalar) -> Grid:
    """The grid version of :func:`_guarded`: the target term only where the guard holds (the
    guard's grid form compiled on the first call)."""

    constant = rob.constant
    psi = slots.grid

    def g(ts: np.ndarray, ys: np.ndarray, n: int) -> np.ndarray:
        # a fresh array either way: the target term is put in below
        if constant is not None:
            values = np.full(n, constant)
        else:
            values = np.array(rob.compiled_grid(psi(ts, ys))[:n], dtype=float)
        for j in np.flatnonzero(values >= 0):
            values[j] = min(values[j], term(float(ts[j]), np.ascontiguousarray(ys[:, j])))
        return values

    return g


def target_term(phase: DiscretePhase, idx: int, t: float, y: FloatArray) -> tuple[Scalar, float] | None:
    """The robustness of edge ``idx``'s target invariant at the reset state, as a function of
    the source state, and its band; ``None`` when that invariant clearly holds at ``(t, y)``."""
    edge = phase.m.edges[idx]
    target = phase.ca.locations[edge.target]
    if not target.invariant_atoms:
        return None
    try:
        y_r = phase.reset(idx, t, y)
        tview = phase.view(target, t, y_r)
        clearly = evaluate_condition(
            target.invariant, lambda a: abs(tview.value(a)) > tview.band(a) and tview.holds_now(a)
        )
    except (RunStop, BoundaryError):
        return None
    if clearly:
        return None
    tslots = phase.slots(target)
    trob = _robustness(phase, target.invariant, tslots, tview)
    if trob.constant is not None:
        return None

    recent: dict[tuple[float, bytes], float] = {}

    def term(tt: float, yy: FloatArray) -> float:
        key = (tt, yy.tobytes())
        value = recent.get(key)
        if value is None:
            value = trob.scalar(tslots.off_solution(tt, phase.reset(idx, tt, yy)))
            if len(recent) >= 8:
                del recent[next(iter(recent))]
            recent[key] = value
        return value

    return term, _condition_band(target.invariant, tview)


def segment_events(
    phase: DiscretePhase, loc: CompiledLocation, t: float, y: FloatArray, stalled: int = 0
) -> list[SegmentEvent]:
    """The event functions of a flow segment of ``loc`` starting at ``(t, y)``.

    ``stalled`` counts the segments in a row that made no progress: after one, every event is
    offset by its band (x10 per further stall) and gated until a few time resolutions past
    ``t`` (see :class:`~hybrid_automata.events.SegmentEvent`).
    """
    slots = phase.slots(loc)
    view = phase.view(loc, t, y)
    events: list[SegmentEvent] = []

    def add_surfaces(rob: Robustness, role: str, band: float) -> None:
        for i in rob.surfaces:
            ev = SegmentEvent(role, 0.0, _raw(slots, i), _raw_grid(slots, i), slots.atoms[i].text, band0=band)
            ev.slots, ev.decided_by = slots, Robustness(("slot", i))
            events.append(ev)

    for idx, edge in loc.edges:
        if phase.is_forced(edge):
            continue  # decided where the invariant ends, whose event is below
        rob = _robustness(phase, edge.guard, slots, view)
        band = _condition_band(edge.guard, view)
        add_surfaces(rob, "surface", band)
        term = target_term(phase, idx, t, y) if phase.opt.target_invariant == "check" else None
        if rob.constant is not None and (term is None or rob.constant == -math.inf):
            continue
        what = f"edge {idx} ({edge.source} -> {edge.target})"
        if term is None:
            ev = SegmentEvent("edge", 1.0, _scalar(rob, slots), _grid(rob, slots), what, band, edge=idx)
        else:
            ev = SegmentEvent(
                "edge",
                1.0,
                _guarded(rob, slots, term[0]),
                _guarded_grid(rob, slots, term[0]),
                what,
                max(band, term[1]),
            )
            ev.edge = idx
            ev.negative_only = True
        ev.slots, ev.decided_by = slots, rob
        events.append(ev)
    rob = _robustness(phase, loc.invariant, slots, view)
    band = _condition_band(loc.invariant, view)
    add_surfaces(rob, "invariant", band)
    if rob.constant is None:
        ev = SegmentEvent(
            "invariant", -1.0, _scalar(rob, slots), _grid(rob, slots), f"invariant of {loc.name!r}", band
        )
        ev.slots, ev.decided_by = slots, rob
        events.append(ev)
    if stalled:
        widen = 10.0 ** min(stalled - 1, 6)
        gate = t + TIME_RESOLUTION * max(1.0, abs(t)) * 4.0**stalled
        for ev in events:
            if ev.role == "edge":
                ev.offset = edge_offset(ev(t, y), ev.band0 * widen)
            elif ev.role == "invariant" and ev.direction:
                ev.offset = invariant_offset(ev(t, y), ev.band0 * widen)
            ev.gate = gate
    return events
