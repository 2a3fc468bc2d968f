"""Crossings hidden inside one solver step: a scan of the dense output.

``solve_ivp`` looks for sign changes of the event functions between its steps' end points,
so two crossings inside one step (an even number of sign changes) are invisible to it. After
each ``solve_ivp`` call the dense output is sampled at ``dense_checks + 1`` equally spaced
points of every accepted step, all event functions are evaluated on that grid, and the
earliest sign change in an event's direction before the solver's own stop is located by
Brent's method on the dense output.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import scipy.optimize

from .dense_output import rk_arrays, step_spans, successive_powers
from .events import SegmentEvent
from .step_bounds import short_segment_steps
from .stepping import point_evaluator

__all__ = ["first_hidden_crossing"]


def _sign_changes(g: np.ndarray, direction: float) -> np.ndarray:
    """Indices ``i`` where ``g`` changes sign between samples ``i`` and ``i + 1``."""
    a, b = g[:-1], g[1:]
    if direction > 0:
        hit = (a < 0) & (b >= 0)
    elif direction < 0:
        hit = (a > 0) & (b <= 0)
    else:
        hit = a * b < 0
    return np.flatnonzero(hit)


def first_hidden_crossing(
    sol: Any,
    events: Sequence[SegmentEvent],
    t0: float,
    t_stop: float,
    dense_checks: int,
    stopped_by: Sequence[SegmentEvent] = (),
) -> tuple[float, SegmentEvent] | None:
    """The earliest crossing before ``t_stop`` that the solver's step-end test missed.

    A sign change whose left sample is ``t0`` with the value within the event's start band
    (``event.band0``) is the start, not a crossing; one of an event of ``stopped_by`` (the
    events whose roots end the segment at ``t_stop``: the solver's stop and those that cross
    at the same instant, such as an invariant sharing the guard's surface) in the last sample
    interval is that root. Returns ``(time, event)`` or ``None``.
    """
    if not events or sol.sol is None or len(sol.t) < 2:
        return None
    steps, events = steps_to_scan(events, sol)
    if not events or (steps is not None and not steps.any()):
        return None  # (no event is looked at on any step)
    sampled = sample_steps(sol, dense_checks, steps)
    if sampled is None:
        return None
    grid, states = sampled
    if not np.isfinite(states).all():
        return None  # the caller's finiteness checks report it
    # Between two sampled steps that are not adjacent there is no sample interval.
    gaps = None if steps is None else np.arange(dense_checks, len(grid) - 1, dense_checks + 1)
    best: tuple[float, SegmentEvent] | None = None
    for ev in events:
        # A stopping event's own root is the last sample: its values before it suffice.
        g = ev.on_grid(grid, states, len(grid) - 1 if any(ev is s for s in stopped_by) else None)
        if not np.isfinite(g).all():
            continue
        changes = _sign_changes(g, ev.direction)
        if gaps is not None and len(changes):
            changes = np.setdiff1d(changes, gaps, assume_unique=True)
        if grid[0] <= t0 and ev.direction and abs(g[0]) <= ev.band0 and g[0] * ev.direction >= 0:
            root = _return_to_start_side(ev, sol, grid, g, gaps)
            if root is not None and root < t_stop - 1e-12 * max(1.0, abs(t_stop)):
                if best is None or root < best[0]:
                    best = (root, ev)
                continue
        for i in changes:
            lo, hi = float(grid[i]), float(grid[i + 1])
            if best is not None and lo >= best[0]:
                break
            if lo <= t0 and abs(g[i]) <= ev.band0:
                continue
            root = _locate(ev, sol, lo, hi)
            if root is None:
                continue
            if root < t_stop - 1e-12 * max(1.0, abs(t_stop)) and (best is None or root < best[0]):
                best = (root, ev)
            break
    return best


def _return_to_start_side(
    ev: SegmentEvent, sol: Any, grid: np.ndarray, g: np.ndarray, gaps: np.ndarray | None
) -> float | None:
    """A crossing hidden next to the start, of an event that starts within its band on the
    side it fires on (``g(t0) <= 0`` for an invariant, ``>= 0`` for an edge).

    The segment began on the condition's boundary, rounded to the wrong side, and the
    discrete phase let it start because the state moves off that boundary. A departure and
    return inside one sample interval shows no sign change. It shows as a sample that has
    clearly left the start value on the firing side (beyond ``g(t0)`` by the band) before
    any sample on the other side. The crossing is located on that sample interval
    ``[t_(j-1), t_j]``: on the event itself, from a point on the other side found by halving
    towards ``t_(j-1)`` (where the excursion starts); failing that, where the event clearly
    left its start value (the hysteresis of :mod:`hybrid_automata.events`). ``None`` when no
    sample clearly left, or the run of samples next to the start meets a gap between
    scanned steps first."""
    d = ev.direction
    level = (min(g[0], 0.0) - ev.band0) if d < 0 else (max(g[0], 0.0) + ev.band0)
    head = g[1:] * d
    departed = head < 0
    stop = np.flatnonzero(departed | (head > level * d))
    if not len(stop) or departed[stop[0]]:
        return None
    j = int(stop[0]) + 1
    if gaps is not None and len(gaps) and gaps[0] < j:
        return None
    lo, hi = float(grid[j - 1]), float(grid[j])
    at = _step_point(sol, lo, hi)
    width, resolution = hi - lo, 1e-12 * max(1.0, abs(lo))
    while width > resolution:
        width *= 0.5
        value = ev(lo + width, np.asarray(at(lo + width), dtype=float))
        if not math.isfinite(value):
            return None
        if value * d < 0:
            found = _locate(ev, sol, lo + width, hi)
            if found is not None:
                return found
            break
    return _locate(ev, sol, lo, hi, level)


def steps_to_scan(
    events: Sequence[SegmentEvent], sol: Any
) -> tuple[np.ndarray | None, Sequence[SegmentEvent]]:
    """The skip rule: a bool mask of the solver's steps that need scanning (``None``: all),
    and the events that need looking at on them.

    A step needs no scan for an event that provably cannot change sign twice in it: the
    solver's own test between the step's ends sees a single change. Affine atoms are decided
    per step (:meth:`~hybrid_automata.affine_slots.AffineSlots.step_signs`): a slot keeps its
    sign, or moves monotonically (at most one zero). The event's tree
    (:attr:`SegmentEvent.decided_by`) is a ``min``/``max`` of slots, so its sign is a function
    of the slots' signs (a conjunction is negative once one atom is): it is decided when
    the kept signs decide it, and changes at most once when exactly one slot it reads is
    undecided and that one moves. For an edge whose event also holds a target-invariant term,
    only a guard decided false counts. An event decided on every step that is scanned is not
    looked at. Events with an offset or a gate (after a stalled segment), or with no tree,
    make every step scanned. A segment of at most :data:`SKIP_MIN_STEPS` steps gets the same
    rule in scalar code instead (:func:`~hybrid_automata.step_bounds.short_segment_steps`,
    which splits undecided steps and needs the whole segment decided), or is scanned whole:
    there the array work of this one would cost more than it saves."""
    n_steps = len(sol.t) - 1
    if n_steps <= SKIP_MIN_STEPS:
        if short_segment_steps(events, sol):
            return np.zeros(n_steps, dtype=bool), []
        return None, events
    for ev in events:
        if ev.slots is None or ev.decided_by is None or ev.offset or ev.gate > -math.inf:
            return None, events
        if not ev.slots.affine.any:
            return None, events
    spans = step_spans(sol.sol)
    if spans is None or len(spans.t_old) != n_steps:
        return None, events
    undecided: list[np.ndarray] = []
    for ev in events:
        assert ev.slots is not None and ev.decided_by is not None
        found = ev.slots.affine.step_signs(spans)
        if found is None:
            return None, events
        slot_signs, moving = found
        sign = ev.decided_by.signs(slot_signs)
        if ev.negative_only:
            undecided.append(sign >= 0)
            continue
        open_ = sign == 0
        read = ev.decided_by.slot_indices
        if read:
            unknown = slot_signs[list(read)] == 0  # (k, m)
            single_mover = (unknown.sum(axis=0) == 1) & (unknown & moving[list(read)]).any(axis=0)
            open_ &= ~single_mover
        undecided.append(open_)
    need = np.logical_or.reduce(undecided) if undecided else np.zeros(n_steps, dtype=bool)
    return need, [ev for ev, u in zip(events, undecided, strict=True) if u[need].any()]


#: Segments of at most this many solver steps get the scalar rule of
#: :mod:`hybrid_automata.step_bounds` instead of the vectorised one: there the array bounds
#: cost more than the vectorised scan they save (``python benchmarks/bench_engine.py``: with
#: the vectorised rule on every segment the ball and the thermostat, 3 to 8 steps a segment,
#: ran 5-15 % slower; the N-chain's 12-step segments ran up to 7 % faster).
SKIP_MIN_STEPS = 10


def sample_steps(sol: Any, k: int, steps: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    """``k + 1`` equally spaced samples of every step (shared end points once): the times
    (n,) and the states (n_vars, n). RK23/RK45 steps are evaluated together in one array
    expression (the interpolant's formula, ``y_old + h Q [x, x^2, ...]``); other methods
    through the dense output. With ``steps`` (a bool mask over the steps), only those steps,
    each with all its ``k + 1`` samples (a step's end repeats as the next one's start)."""
    ts = np.asarray(sol.t, dtype=float)
    if steps is not None:
        return _sample_some(sol, k, np.flatnonzero(steps))
    a, b = ts[:-1], ts[1:]
    if len(a) == 0 or not (b > a).all():
        spans = [(lo, hi) for lo, hi in itertools.pairwise(ts) if hi > lo]
        if not spans:
            return None
        grid = np.unique(np.concatenate([np.linspace(lo, hi, k + 1) for lo, hi in spans]))
        return grid, np.asarray(sol.sol(grid), dtype=float)
    frac = _fractions(k)
    times = a[:, None] + (b - a)[:, None] * frac[None, :]
    times[:, -1] = b  # exact step ends
    grid = np.concatenate([times[:, :-1].ravel(), b[-1:]])
    # Per step rather than per point (dense_output.solution_values): the samples of a step share
    # its Q, so one batched product serves them all (gathering Q per point cost 8 % at N = 128).
    ends = np.asarray(sol.y, dtype=float)
    states = _step_states(sol.sol, np.arange(len(a)), times, a, b, k, ends)
    if states is None:
        return grid, np.asarray(sol.sol(grid), dtype=float)
    n_vars = states.shape[1]
    inner = states[:, :, :-1].transpose(1, 0, 2).reshape(n_vars, -1)
    flat = np.concatenate([inner, states[-1, :, -1:]], axis=1)
    return grid, flat


def _step_states(
    dense: Any, which: np.ndarray, times: np.ndarray, a: np.ndarray, b: np.ndarray, k: int, ends: np.ndarray
) -> np.ndarray | None:
    """States (m, n_vars, k + 1) of the solver steps ``which`` of an ``OdeSolution`` at
    ``times`` (their ``k + 1`` samples, from ``a`` to ``b``), all steps in one array expression
    for RK23/RK45 and DOP853 (``None`` for other methods, or when the steps do not match the
    solution's points). The step ends are the solver's own points ``ends`` (n_vars, steps +
    1), bit for bit: the event functions were evaluated there already."""
    interps = getattr(dense, "interpolants", None)
    if not interps or len(interps) != ends.shape[1] - 1:
        return None
    chosen = interps if len(which) == len(interps) else [interps[j] for j in which.tolist()]
    kind = type(interps[0]).__name__
    if not all(type(i).__name__ == kind for i in chosen):
        return None
    stack = rk_arrays(chosen) if kind == "RkDenseOutput" else None
    if stack is not None:
        states = _rk_states(stack[1:], times, a, b, k)
    elif kind == "Dop853DenseOutput":
        states = _dop853_states(chosen, times)
    else:
        return None
    states[:, :, 0] = ends[:, which].T
    states[:, :, -1] = ends[:, which + 1].T
    return states


@functools.cache
def _fractions(k: int) -> np.ndarray:
    """``k + 1`` equally spaced fractions of a step, 0 to 1 (read-only)."""
    frac = np.linspace(0.0, 1.0, k + 1)
    frac.flags.writeable = False
    return frac


@functools.cache
def _powers(k: int, order: int) -> np.ndarray:
    """``[x, x^2, ..., x^order]`` at :func:`_fractions`, shape (order, k + 1) (read-only)."""
    out = successive_powers(_fractions(k), order, 0)
    out.flags.writeable = False
    return out


def _rk_states(
    parts: tuple[np.ndarray, ...], times: np.ndarray, a: np.ndarray, b: np.ndarray, k: int
) -> np.ndarray:
    """States (m, n_vars, k + 1) of RK steps (``h``, ``Q``, ``y_old`` stacked over them) at
    ``times`` (their ``k + 1`` samples, from ``a`` to ``b``): ``y_old + h Q [x, x^2, ...]``.
    The samples sit at the same fractions of every full step, so the powers are one constant
    matrix; a step cut short (at the root that ends the segment) spans part of its
    interpolant and gets its own powers (``x, x^2, ...`` by repeated products, as the
    interpolant), all steps in one batched product."""
    h, Q, y_old = parts
    order = Q.shape[2]
    full = b - a == h
    if full.all():
        powers = _powers(k, order)  # (order, k + 1)
    else:
        x = (times - a[:, None]) / h[:, None]
        x[full] = _fractions(k)
        powers = successive_powers(x, order, 1)  # (m, order, k + 1)
    states = np.matmul(Q, powers)
    states *= h[:, None, None]
    states += y_old[:, :, None]
    return states


def _dop853_states(interps: list[Any], times: np.ndarray) -> np.ndarray:
    """States (m, n_vars, k + 1) of DOP853 steps at ``times`` (shape (m, k + 1)): SciPy's
    interpolant (``F`` folded in reverse with factors ``x`` and ``1 - x``, plus ``y_old``)
    with the same operations in the same order, over all steps at once."""
    t_old = np.array([i.t_old for i in interps])
    h = np.array([i.h for i in interps])
    F = np.array([i.F for i in interps])  # (m, 7, n_vars)
    x = ((times - t_old[:, None]) / h[:, None])[:, :, None]
    y = np.zeros((len(interps), times.shape[1], F.shape[2]))
    for i in range(F.shape[1]):
        y += F[:, F.shape[1] - 1 - i, None, :]
        y *= x if i % 2 == 0 else 1 - x
    y += np.array([i.y_old for i in interps])[:, None, :]
    return y.transpose(0, 2, 1)


def _sample_some(sol: Any, k: int, which: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``k + 1`` samples of each step in ``which`` (indices into the steps), the solver's own
    end points kept bit for bit."""
    ts = np.asarray(sol.t, dtype=float)
    a, b = ts[which], ts[which + 1]
    times = a[:, None] + (b - a)[:, None] * _fractions(k)[None, :]
    times[:, -1] = b
    grid = times.ravel()
    ends = np.asarray(sol.y, dtype=float)
    states = _step_states(sol.sol, which, times, a, b, k, ends)
    if states is None:
        states = np.asarray(sol.sol(grid), dtype=float).reshape(-1, len(which), k + 1).transpose(1, 0, 2)
        states[:, :, 0] = ends[:, which].T
        states[:, :, -1] = ends[:, which + 1].T
    return grid, states.transpose(1, 0, 2).reshape(states.shape[1], -1)


def _step_point(sol: Any, lo: float, hi: float) -> Any:
    """The point evaluator of the solver step that holds ``[lo, hi]``."""
    dense = sol.sol
    mid = 0.5 * (lo + hi)
    i = min(max(int(np.searchsorted(dense.ts, mid, side="right")) - 1, 0), len(dense.interpolants) - 1)
    return point_evaluator(dense.interpolants[i])


def _locate(ev: SegmentEvent, sol: Any, lo: float, hi: float, level: float = 0.0) -> float | None:
    """Brent's method on the dense output for ``ev = level`` (``[lo, hi]`` within one solver
    step); the endpoint nearest the level when the per-point values (which may differ from
    the vectorised ones in the last bits) show no sign change."""
    at = _step_point(sol, lo, hi)

    def g(tt: float) -> float:
        return ev(tt, np.asarray(at(tt), dtype=float)) - level

    f_lo, f_hi = g(lo), g(hi)
    if not (math.isfinite(f_lo) and math.isfinite(f_hi)):
        return None
    if f_lo * f_hi > 0 or f_lo == 0 or f_hi == 0:
        return lo if abs(f_lo) < abs(f_hi) else hi
    try:
        root = float(scipy.optimize.brentq(g, lo, hi, xtol=1e-14, rtol=4 * np.finfo(float).eps))
    except (ValueError, RuntimeError):  # a non-finite value inside the bracket
        return None
    return root if math.isfinite(root) else None
