"""The scan's skip rule for short segments of RK23/RK45 steps, in scalar code.

Over an RK step the dense output is ``y(x) = y_old + h Q [x, x^2, ..., x^K]`` with
``x = (t - t_old) / h`` in [0, 1], so an affine atom ``s = c . y + e t + d`` is the
polynomial ``s(x) = s_old + sum_k a_k x^k`` with ``a_1 = h (c . Q_1 + e)`` and
``a_k = h c . Q_k``. Over ``[0, X]`` (``X`` = 1 for a full step, less for the step cut at
the segment's stop), with ``beta`` a bound of the atom's band on the step:

* an atom farther from zero than ``B + beta``, ``B = sum_v |c_v| h sum_k |Q_vk| + |e| h``
  bounding how far it moves, keeps its sign and never rests;
* an atom whose slope in ``x`` stays above ``h beta`` in size *moves*: it is strictly
  monotone and never rests, so its resting-aware value is ``s`` itself. First the crude
  bound ``|a_1| - sum_(k >= 2) k |a_k| X^(k-1)``; else
* the polynomial's Bernstein coefficients bound its value and (their differences) its
  slope; a step they do not decide is halved by de Casteljau's algorithm, up to
  :data:`DEPTH` times. Where an atom may rest, resting moves its value by up to ``beta``:
  up for a ``>=`` atom, down for a ``>`` one (docs/semantics.md).

The band's bound is ``event_tol (1 + sum_v |c_v| (1 + |y_v|) + |e| (1 + |t|))`` with
``|y_v| <= |y_old_v| + h sum_k |Q_vk|``; rounding is covered by :data:`_ULPS` ulps of the
terms. An event's robustness tree (``min``/``max`` of slots) then gets bounds and, where it
is provably monotone, a direction (:func:`tree_span`), piece by piece. A step before the
last cannot hide a crossing of the event when the event changes sign at most once on it
(the solver's end-point test saw that change): the pieces where its bounds reach zero are
consecutive and monotone one way. On the last step, whose end the solver evaluated past the
stop, the event must keep its sign.

The vectorised rule of :func:`~hybrid_automata.crossing_scan.steps_to_scan` needs array
work that costs about as much as the scan it saves on the 3-10 steps of the ball's and the
thermostat's segments; this one is a few dozen float operations per atom and step, in code
generated per shape of the atoms (:func:`_polys_function`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np

from .events import Robustness, SegmentEvent, SlotValues

__all__ = ["DEPTH", "UNKNOWN", "SlotSpan", "short_segment_steps", "tree_span"]

_EPS = float(np.finfo(float).eps)
_INF = math.inf

#: Relative time resolution of the scan: a crossing this close to the segment's stop is the
#: stop (``crossing_scan.first_hidden_crossing`` ignores it).
_STOP_RESOLUTION = 1e-12

#: A step not decided whole is halved up to this many times (into ``2**DEPTH`` pieces).
DEPTH = 3

#: The rounding margin, in ulps of the terms: the interpolant's value (``K + 2`` roundings
#: of ``|y_old| + h |Q|``), the atom's compiled value and the polynomial here (a few each).
_ULPS = 64


class SlotSpan(NamedTuple):
    """What one slot's resting-aware value does on a piece of a step: it stays within
    ``[lo, hi]``; ``direction`` is +1 (-1) where it provably increases (decreases) strictly
    and never rests, else 0."""

    lo: float
    hi: float
    direction: int


#: A slot nothing is known of (not affine, or a value that is not finite).
UNKNOWN = SlotSpan(-_INF, _INF, 0)


class _Near(NamedTuple):
    """A slot within reach of zero on a step: its Bernstein coefficients on each piece."""

    pieces: list[list[float]]  # at the current depth, in time order
    length: float  # of each piece, in x
    beta: float
    slack: float
    kind: str


def _slot_polys(
    slots: SlotValues, interp: Any, X: float
) -> tuple[list[SlotSpan | _Near], float, list[float]] | None:
    """Per slot on ``[0, X]`` of the RK step ``interp``: the :class:`SlotSpan` of a slot
    that keeps its sign by the crude bound ``|s - s0| <= sum_v |c_v| h sum_k |Q_vk| + |e| h``
    (or of one nothing is known of), or that is monotone by the crude slope bound, else its
    Bernstein form (:class:`_Near`); the largest rounding margin of the slots' values; and
    their values at ``X`` (``nan`` where not affine). ``None`` when no slot is affine or the
    step is empty. The arithmetic is generated code (:func:`_polys_function`), one function
    per shape of the slots' affine forms."""
    shape = slots.affine_slot_shape()
    h = float(interp.h)
    if shape is None or not h > 0 or not X > 0:
        return None
    structure, values, kinds = shape
    Q = interp.Q.tolist()
    found: tuple[list[SlotSpan | _Near], float, list[float]] = _polys_function(structure, len(Q[0]))(
        h, float(interp.t_old), X, Q, interp.y_old.tolist(), slots.event_tol * (1.0 + 1e-9), values, kinds
    )
    return found


def _near(
    s0: float, s1: float, a: list[float], X: float, h: float, beta: float, slack: float, kind: str
) -> SlotSpan | _Near:
    """A slot within reach of zero: monotone by the crude slope bound ``|s'| >= |a_1| -
    sum_(k >= 2) k |a_k| X^(k-1)`` (its range is then its ends'), else its Bernstein form."""
    turn, xk = 0.0, 1.0
    for k in range(1, len(a)):
        xk *= X
        turn += (k + 1) * abs(a[k]) * xk
    if abs(a[0]) - turn > h * beta + 2 * len(a) * slack / X:
        return SlotSpan(min(s0, s1) - slack, max(s0, s1) + slack, 1 if a[0] > 0 else -1)
    return _Near([_bernstein(s0, a, X)], X, beta, slack, kind)


#: Generated span functions by the slots' affine structure and the interpolant's order.
_POLYS: dict[tuple[Any, int], Callable[..., Any]] = {}


def _polys_function(structure: tuple[Any, ...], K: int) -> Callable[..., Any]:
    """The straight-line code of :func:`_slot_polys` for slots of the affine ``structure``
    (:meth:`~hybrid_automata.slot_values.SlotValues.affine_slot_shape`) and interpolants with
    ``K`` columns of ``Q``. Per step: each variable's travel ``h sum_k |Q_vk|`` once; per
    slot its value at the step's start ``s0 = c . y_old + e t_old + d``, the crude bound
    ``B``, the band bound ``beta``, the rounding margin (256 ulps of the terms ``sum |c_v|
    |y_v| + |e| |t|``, twice for the constant ``|d| <= |s| + terms``, of ``|s0|`` and of
    ``B``: the value here and the atom's compiled value both lie within it of the exact
    one), its power coefficients ``a_k`` and its value at ``X``."""
    key = (structure, K)
    fn = _POLYS.get(key)
    if fn is not None:
        return fn
    used = sorted({v for r in structure if r is not None for v in r[0]})
    names: list[str] = []
    body: list[str] = []
    for i, r in enumerate(structure):
        if r is None:
            body += ["    out.append(UNKNOWN)", "    ends.append(nan)"]
            continue
        variables, reads_t = r
        for v in variables:
            names += [f"c{i}_{v}", f"m{i}_{v}"]
        if reads_t:
            names.append(f"e{i}")
        names.append(f"d{i}")
        e = f"e{i}" if reads_t else None
        s0 = " + ".join(
            [f"c{i}_{v} * y_old[{v}]" for v in variables] + ([f"{e} * t_old"] if e else []) + [f"d{i}"]
        )
        size = " + ".join([f"m{i}_{v} * ay{v}" for v in variables] + ([f"abs({e}) * t_big"] if e else []))
        reach = " + ".join([f"m{i}_{v} * tr{v}" for v in variables] + ([f"abs({e}) * h"] if e else []))
        ones = " + ".join(["1.0"] + [f"m{i}_{v}" for v in variables] + ([f"abs({e})"] if e else []))
        poly = [
            " + ".join([f"c{i}_{v} * q{v}[{k}]" for v in variables] + ([e] if e and k == 0 else []))
            for k in range(K)
        ]
        end = " + ".join(f"a[{k}] * X{k + 1}" for k in range(K))
        body += [
            f"    s0 = {s0}",
            f"    ts = {size or '0.0'}",
            f"    B = {reach or '0.0'}",
            f"    beta = tol * ({ones} + ts)",
            f"    slack = {_ULPS * _EPS!r} * (2.0 * ts + abs(s0) + B)",
            "    if slack > margin: margin = slack",
            f"    a = [{', '.join(f'h * ({p or 0.0})' for p in poly)}]",
            f"    s1 = s0 + {end}",
            "    ends.append(s1)",
            "    if not isfinite(B + slack + s0): out.append(UNKNOWN)",
            "    elif abs(s0) > B + beta + slack: out.append(Span(s0 - B - slack, s0 + B + slack, 0))",
            f"    else: out.append(near(s0, s1, a, X, h, beta, slack, kinds[{i}]))",
        ]
    head = [
        "def polys(h, t_old, X, Q, y_old, tol, values, kinds):",
        f"    {', '.join(names)}{',' if len(names) == 1 else ''} = values",
        "    t_big = max(abs(t_old), abs(t_old + h))",
        "    margin = 0.0",
        "    out = []",
        "    ends = []",
    ]
    head += [f"    X{k} = X{k - 1} * X" if k > 1 else "    X1 = X" for k in range(1, K + 1)]
    for v in used:
        qs = " + ".join(f"abs(q{v}[{k}])" for k in range(K))
        head += [f"    q{v} = Q[{v}]", f"    tr{v} = h * ({qs})", f"    ay{v} = abs(y_old[{v}]) + tr{v}"]
    source = "\n".join([*head, *body, "    return out, margin, ends"])
    namespace: dict[str, Any] = {
        "isfinite": math.isfinite, "nan": math.nan, "UNKNOWN": UNKNOWN, "Span": SlotSpan, "near": _near,
    }
    exec(compile(source, "<step bounds>", "exec"), namespace)
    fn = namespace["polys"]
    if len(_POLYS) >= 1024:
        _POLYS.clear()
    _POLYS[key] = fn
    return fn


def _bernstein_weights(n: int) -> list[list[float]]:
    """``W[j][i] = C(j, i) / C(n, i)``: the Bernstein coefficients of a degree-``n``
    polynomial on [0, 1] are ``b_j = sum_(i <= j) W[j][i] d_i`` from its power coefficients."""
    return [[math.comb(j, i) / math.comb(n, i) for i in range(j + 1)] for j in range(n + 1)]


_WEIGHTS = [_bernstein_weights(n) for n in range(9)]


def _bernstein(s0: float, a: list[float], X: float) -> list[float]:
    """The Bernstein coefficients on ``[0, X]`` of ``s0 + sum_k a[k-1] x^k`` (written out
    for degree 4, RK45's interpolant, and 3, RK23's)."""
    if len(a) == 4:
        d1, d2, d3, d4 = a[0] * X, a[1] * X * X, a[2] * X**3, a[3] * X**4
        return [
            s0, s0 + d1 / 4, s0 + d1 / 2 + d2 / 6, s0 + 0.75 * d1 + d2 / 2 + d3 / 4, s0 + d1 + d2 + d3 + d4
        ]
    if len(a) == 3:
        d1, d2, d3 = a[0] * X, a[1] * X * X, a[2] * X**3
        return [s0, s0 + d1 / 3, s0 + 2 * d1 / 3 + d2 / 3, s0 + d1 + d2 + d3]
    d = [s0]
    xk = 1.0
    for ak in a:
        xk *= X
        d.append(ak * xk)
    return [sum(w * di for w, di in zip(row, d, strict=False)) for row in _WEIGHTS[len(a)]]


def _halves(b: list[float]) -> tuple[list[float], list[float]]:
    """de Casteljau's split of Bernstein coefficients at the middle of their interval."""
    left, right = [b[0]], [b[-1]]
    while len(b) > 1:
        b = [(p + q) * 0.5 for p, q in itertools.pairwise(b)]
        left.append(b[0])
        right.append(b[-1])
    return left, right[::-1]


def _near_span(b: list[float], length: float, h: float, beta: float, slack: float, kind: str) -> SlotSpan:
    """A near slot's :class:`SlotSpan` on one piece, from its Bernstein coefficients ``b``
    there: the value lies within them, and its slope in ``x`` within ``n`` times their
    differences over the piece's length ``length``."""
    lo, hi = min(b) - slack, max(b) + slack
    n = len(b) - 1
    diffs = [q - p for p, q in itertools.pairwise(b)]
    need = h * beta + 2 * n * slack / length
    scale = n / length
    if min(diffs) * scale > need:
        return SlotSpan(lo, hi, 1)
    if max(diffs) * scale < -need:
        return SlotSpan(lo, hi, -1)
    if lo > beta or hi < -beta:  # farther from zero than its band: it cannot rest
        return SlotSpan(lo, hi, 0)
    # Resting moves a ">=" atom's value up by its band, a ">" atom's down.
    return SlotSpan(lo if kind == "ge" else lo - beta, hi if kind == "gt" else hi + beta, 0)


def _pieces(polys: list[SlotSpan | _Near], h: float) -> list[list[SlotSpan]]:
    """The slots' spans on each piece of the current depth."""
    if not any(isinstance(p, _Near) for p in polys):
        return [polys]  # type: ignore[list-item]  # (all spans)
    count = max((len(p.pieces) for p in polys if isinstance(p, _Near)), default=1)
    out: list[list[SlotSpan]] = [[] for _ in range(count)]
    for p in polys:
        for j in range(count):
            out[j].append(p if isinstance(p, SlotSpan) else _near_span(p.pieces[j], p.length, h, *p[2:]))
    return out


def _split(polys: list[SlotSpan | _Near]) -> list[SlotSpan | _Near]:
    """Every near slot's pieces halved."""
    out: list[SlotSpan | _Near] = []
    for p in polys:
        if isinstance(p, _Near):
            pieces = [half for b in p.pieces for half in _halves(b)]
            p = _Near(pieces, p.length / 2, p.beta, p.slack, p.kind)
        out.append(p)
    return out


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
    kids = [tree_span(k, spans) for k in node[1]]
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
    if slots is None or slots.affine_slot_shape() is None:
        return False
    ts = sol.t.tolist()
    t_stop = ts[-1]
    last = interps[-1]
    t_end = t_stop - _STOP_RESOLUTION * max(1.0, abs(t_stop))
    if t_end > last.t_old and not _step_decided(events, slots, last, t_end, last=True):
        return False  # (else the whole step is within the resolution of the stop)
    return all(_step_decided(events, slots, interps[j], ts[j + 1]) for j in range(n_steps - 1))


def _step_decided(
    events: Sequence[SegmentEvent], slots: SlotValues, interp: Any, t_end: float, last: bool = False
) -> bool:
    """Whether no event can hide a crossing on ``[t_old, t_end]`` of the step ``interp``.
    On the segment's ``last`` step, an event must keep its sign there: the solver compared
    its values at the ends of the whole step, past the stop, so a single change before the
    stop may be one of two it did not see."""
    h, t_old = float(interp.h), float(interp.t_old)
    X = 1.0 if t_end >= interp.t_max else min(1.0, (t_end - t_old) / h * (1 + 1e-12))
    found = _slot_polys(slots, interp, X)
    if found is None:
        return False
    polys, margin, end = found
    levels = [_pieces(polys, h)]
    for ev in events:
        assert ev.decided_by is not None
        node = ev.decided_by.node
        depth = 0
        while True:
            spans = [p[node[1]] if node[0] == "slot" else tree_span(node, p) for p in levels[depth]]
            if ev.negative_only:
                ok = _guard_negative(spans, ev.decided_by, end, margin)
            elif last:
                ok = all(p.lo > 0 for p in spans) or all(p.hi < 0 for p in spans)
            else:
                ok = _changes_at_most_once(spans)
            if ok:
                break
            if depth == DEPTH or not any(isinstance(p, _Near) for p in polys):
                return False
            depth += 1
            if depth == len(levels):
                polys = _split(polys)
                levels.append(_pieces(polys, h))
    return True
