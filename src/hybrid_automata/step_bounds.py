"""The scan's skip rule for short segments of RK23/RK45 steps, in scalar code.

From the per-step bounds of the affine atoms (:mod:`hybrid_automata.affine_steps`), an
event's robustness tree (``min``/``max`` of slots) gets bounds and, where it is provably
monotone, a direction (:func:`tree_span`), piece by piece. A step before the last cannot
hide a crossing of the event when the event changes sign at most once on it (the solver's
end-point test saw that change): the pieces where its bounds reach zero are consecutive and
monotone one way. On the last step, whose end the solver evaluated past the stop, the event
must keep its sign. A step is looked at whole first, then halved up to :data:`DEPTH` times.

The vectorised rule of :func:`~hybrid_automata.crossing_scan.steps_to_scan` needs array
work that costs about as much as the scan it saves on the 3-10 steps of the ball's and the
thermostat's segments; this one is a few dozen float operations per atom and step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, cast

from .affine_steps import UNKNOWN, NearSlot, SlotSpan, pieces, split, step_polys
from .events import Robustness, SegmentEvent, SlotValues

__all__ = ["DEPTH", "short_segment_steps", "tree_span"]

_INF = math.inf

#: Relative time resolution of the scan: a crossing this close to the segment's stop is the
#: stop (``crossing_scan.first_hidden_crossing`` ignores it).
_STOP_RESOLUTION = 1e-12

#: A step not decided whole is halved up to this many times (into ``2**DEPTH`` pieces).
DEPTH = 3


def tree_span(node: tuple[Any, ...], spans: Sequence[SlotSpan]) -> SlotSpan:
    """Bounds of a robustness tree on a piece, and its direction where it is provably
    monotone: a ``min``/``max`` is monotone when one child lies below (above) all the others
    throughout, or when all its children are monotone in one direction (constants fit
    either)."""
    tag = node[0]
    if tag == "slot":
        return spans[int(node[1])]
    if tag == "const":
        c = float(node[1])
        return SlotSpan(c, c, 2)  # 2: constant, monotone both ways
    if tag not in ("min", "max"):  # band/absm: the sign is not a function of the bounds
        return UNKNOWN
    kids = [spans[k[1]] if k[0] == "slot" else tree_span(k, spans) for k in node[1]]
    if tag == "min":
        lo, hi = min(k.lo for k in kids), min(k.hi for k in kids)
    else:
        lo, hi = max(k.lo for k in kids), max(k.hi for k in kids)
    directions = {k.direction for k in kids} - {2}
    if not directions:
        return SlotSpan(lo, hi, 2)
    if len(directions) == 1 and 0 not in directions:
        return SlotSpan(lo, hi, directions.pop())
    for j, k in enumerate(kids):  # a child below (above) all the others is the min (max)
        others = kids[:j] + kids[j + 1:]
        if (tag == "min" and k.hi < min(o.lo for o in others)) or (
            tag == "max" and k.lo > max(o.hi for o in others)
        ):
            return SlotSpan(lo, hi, k.direction)
    return SlotSpan(lo, hi, 0)


def _changes_at_most_once(pieces: Sequence[SlotSpan]) -> bool:
    """Whether a function with these bounds and directions on consecutive pieces changes
    sign at most once: the pieces that reach zero are consecutive and monotone one way."""
    run: int | None = None  # direction of the run of pieces reaching zero
    ended = False
    for p in pieces:
        if p.lo > 0 or p.hi < 0:
            ended = ended or run is not None
            continue
        if ended or p.direction == 0:
            return False
        if p.direction != 2:
            if run not in (None, 2, p.direction):
                return False
            run = p.direction
        elif run is None:
            run = 2
    return True


def _guard_negative(
    pieces: Sequence[SlotSpan], guard: Robustness, end: Sequence[float], margin: float
) -> bool:
    """Whether a guard with these bounds on consecutive pieces is negative on all of them:
    each piece below zero, or the last one increasing and below ``-margin`` at its end
    (where its maximum is); ``end`` holds the slots' values there (``nan`` where unknown)."""
    *head, last = pieces
    if any(not p.hi < 0 for p in head):
        return False
    if last.hi < 0:
        return True
    if last.direction != 1 or not all(math.isfinite(end[i]) for i in guard.slot_indices or ()):
        return False
    return bool(guard.compiled(end) < -margin)


def short_segment_steps(events: Sequence[SegmentEvent], sol: Any) -> bool:
    """Whether no step of a segment of RK23/RK45 steps can hide a crossing of ``events``.
    ``False`` as soon as one step is not decided (the scan of one step costs about as much
    as the scan of the segment), or when the rule does not apply: an event without a tree,
    with an offset or a gate; another method; no affine atom. The last step, where the
    segment's root is, is looked at first: it is the one most often undecided.

    For an edge whose event also holds the target-invariant term (``negative_only``: the
    term is not bounded here), the guard must be negative instead. On the segment's last
    step, everything is asked only up to one time resolution before the stop
    (``1e-12 max(1, |t|)``): the scan ignores a crossing that close to the stop.
    """
    interps = getattr(sol.sol, "interpolants", None)
    n_steps = len(sol.t) - 1
    if not interps or len(interps) != n_steps:
        return False
    if not all(type(i).__name__ == "RkDenseOutput" for i in interps):
        return False
    slots: SlotValues | None = None
    for ev in events:
        if ev.slots is None or ev.decided_by is None or ev.offset or ev.gate > -_INF:
            return False
        if slots is None:
            slots = ev.slots
        elif ev.slots is not slots:
            return False
    if slots is None:
        return False
    polys_of = step_polys(slots, int(interps[0].Q.shape[1]))
    if polys_of is None:
        return False
    whole = _whole_step_rule(events)
    ts = sol.t.tolist()
    t_stop = ts[-1]
    last = interps[-1]
    t_end = t_stop - _STOP_RESOLUTION * max(1.0, abs(t_stop))
    if t_end > last.t_old and not _step_decided(events, polys_of, whole, last, t_end, last=True):
        return False  # (else the whole step is within the resolution of the stop)
    return all(_step_decided(events, polys_of, whole, interps[j], ts[j + 1]) for j in range(n_steps - 1))


#: ``rule(spans, end, margin, last)``: :func:`_decided` for all of a segment's events.
WholeStepRule = Callable[[list[SlotSpan], list[float], float, bool], bool]


def _whole_step_rule(events: Sequence[SegmentEvent]) -> WholeStepRule:
    """:func:`_decided` for every event of a segment on a step taken whole, with the events'
    trees read once per segment. A one-piece :func:`_changes_at_most_once` is a span that
    keeps its sign or has a direction."""
    checks = []
    for ev in events:
        assert ev.decided_by is not None
        node = ev.decided_by.node
        checks.append((int(node[1]) if node[0] == "slot" else -1, node, ev.negative_only, ev.decided_by))

    def rule(spans: list[SlotSpan], end: list[float], margin: float, last: bool) -> bool:
        for slot, node, negative_only, guard in checks:
            span = spans[slot] if slot >= 0 else tree_span(node, spans)
            if negative_only:
                if not _guard_negative((span,), guard, end, margin):
                    return False
            elif not (span.lo > 0 or span.hi < 0 or (not last and span.direction != 0)):
                return False
        return True

    return rule


def _step_decided(
    events: Sequence[SegmentEvent],
    polys_of: Callable[[Any, float], Any],
    whole: WholeStepRule,
    interp: Any,
    t_end: float,
    last: bool = False,
) -> bool:
    """Whether no event can hide a crossing on ``[t_old, t_end]`` of the step ``interp``
    (``polys_of``: the segment's :func:`~hybrid_automata.affine_steps.step_polys`, ``whole``
    its :func:`_whole_step_rule`). On the segment's ``last`` step, an event must keep its
    sign there: the solver compared its values at the ends of the whole step, past the
    stop, so a single change before the stop may be one of two it did not see."""
    h, t_old = float(interp.h), float(interp.t_old)
    X = 1.0 if t_end >= interp.t_max else min(1.0, (t_end - t_old) / h * (1 + 1e-12))
    found = polys_of(interp, X)
    if found is None:
        return False
    polys, margin, end, some_near = found
    if not some_near:  # (the usual step: no halving can help)
        return whole(cast(list[SlotSpan], polys), end, margin, last)
    levels = [pieces(polys, h)]
    for ev in events:
        assert ev.decided_by is not None
        node = ev.decided_by.node
        depth = 0
        while True:
            spans = [p[node[1]] if node[0] == "slot" else tree_span(node, p) for p in levels[depth]]
            if _spans_decide(ev, spans, end, margin, last):
                break
            if depth == DEPTH or not any(isinstance(p, NearSlot) for p in polys):
                return False
            depth += 1
            if depth == len(levels):
                polys = split(polys)
                levels.append(pieces(polys, h))
    return True


def _spans_decide(
    ev: SegmentEvent, spans: Sequence[SlotSpan], end: Sequence[float], margin: float, last: bool
) -> bool:
    """Whether the event's spans on consecutive pieces of a step decide it (see
    :func:`_step_decided`)."""
    assert ev.decided_by is not None
    if ev.negative_only:
        return _guard_negative(spans, ev.decided_by, end, margin)
    if last:
        return all(p.lo > 0 for p in spans) or all(p.hi < 0 for p in spans)
    return _changes_at_most_once(spans)
