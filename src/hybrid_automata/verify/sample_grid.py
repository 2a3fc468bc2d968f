"""The checked points of one run: :class:`SampleGrid`.

Every checked point in hybrid-time order: on each flow segment the integrator's points,
``points`` uniformly spaced points and (with ``max_dt``) points at most ``max_dt`` apart; at
each jump instant both sides of the jump: the source location at ``state_before`` and the
target at ``state_after``. Times are therefore non-decreasing and a jump instant appears (at
least) twice, pre-jump sample first. The grid of all segments is built at once, and the
dense outputs of all RK segments are evaluated in one array expression (per segment, or per
point, only where a segment's dense output is of another kind or does not take arrays).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..dense_output import many_segments_flat, many_segments_values
from ..model import FloatArray
from ..trajectory import Segment, Trajectory

__all__ = ["IntArray", "SampleGrid"]

IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class SampleGrid:
    """Checked points in hybrid-time order: ``t`` (s), ``y`` (states, shape ``(n, nvars)``),
    hybrid index ``j``, segment index ``seg`` (``-1`` for a jump side), location index
    ``loc`` into ``locations``."""

    t: FloatArray
    y: FloatArray
    j: IntArray
    seg: IntArray
    loc: IntArray
    locations: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.t)

    def location(self, i: int) -> str:
        return self.locations[int(self.loc[i])]

    @classmethod
    def build(cls, traj: Trajectory, points: int = 100, max_dt: float | None = None) -> SampleGrid:
        names = tuple(dict.fromkeys(s.location for s in traj.segments))
        index = {n: k for k, n in enumerate(names)}
        for jp in traj.jumps:
            for n in (jp.source, jp.target):
                if n not in index:
                    index[n] = len(index)
        nv = len(traj.variables)
        segments = traj.segments
        times, owner = _grid_points(segments, points, max_dt)
        states = _grid_states(segments, times, owner, nv)
        bounds = np.searchsorted(owner, np.arange(len(segments) + 1))
        seg_j = np.array([seg.j for seg in segments], dtype=np.int64)
        seg_loc = np.array([index[seg.location] for seg in segments], dtype=np.int64)
        # Jump k - 1 puts its two sides (before, after) in front of segment k's samples.
        jumps = traj.jumps[: max(min(len(traj.jumps), len(segments) - 1), 0)]
        n_jumps = len(jumps)
        size = len(times) + 2 * n_jumps
        at_sample = np.arange(len(times)) + 2 * np.minimum(owner, n_jumps)
        before = bounds[1 : n_jumps + 1] + 2 * np.arange(n_jumps)
        sides = np.concatenate([before, before + 1])
        t = np.empty(size)
        t[at_sample] = times
        t[sides] = np.tile(np.array([jp.t for jp in jumps], dtype=float), 2)
        y = np.empty((size, nv))
        y[at_sample] = states
        y[sides] = np.array([[jp.state_before[v] for v in traj.variables] for jp in jumps]
                            + [[jp.state_after[v] for v in traj.variables] for jp in jumps],
                            dtype=float).reshape(2 * n_jumps, nv)
        j = np.empty(size, dtype=np.int64)
        j[at_sample] = seg_j[owner]
        jump_j = np.array([jp.j for jp in jumps], dtype=np.int64)
        j[sides] = np.concatenate([jump_j - 1, jump_j])
        seg = np.full(size, -1, dtype=np.int64)
        seg[at_sample] = owner
        loc = np.empty(size, dtype=np.int64)
        loc[at_sample] = seg_loc[owner]
        loc[sides] = np.array([index[jp.source] for jp in jumps] + [index[jp.target] for jp in jumps],
                              dtype=np.int64)
        return cls(t, y, j, seg, loc, tuple(index))


def _grid_points(
    segments: Sequence[Segment], points: int, max_dt: float | None
) -> tuple[FloatArray, IntArray]:
    """The sample times of all segments, flat and in segment order, and each one's segment:
    per segment its solver points, ``points`` equally spaced times and (with ``max_dt``)
    times at most ``max_dt`` apart, sorted, without repeats, within the segment; a segment of
    no duration has its start time alone."""
    if not segments:
        return np.empty(0), np.empty(0, dtype=np.int64)
    t0 = np.array([seg.t_start for seg in segments])
    t1 = np.maximum(np.array([seg.t_end for seg in segments]), t0)
    every = np.arange(len(segments))
    # np.linspace(t0, t1, points) per segment with its operations: i * step + t0, the end exact
    if points >= 2:
        lin = np.arange(points)[None, :] * ((t1 - t0) / (points - 1))[:, None] + t0[:, None]
        lin[:, -1] = t1
    else:
        lin = t0[:, None][:, :points]
    pieces = [seg.ts for seg in segments] + [lin.ravel()]
    owners = [np.repeat(every, [len(seg.ts) for seg in segments]), np.repeat(every, lin.shape[1])]
    if max_dt is not None:
        for k in np.flatnonzero(t1 > t0):
            extra = np.linspace(t0[k], t1[k], math.ceil((t1[k] - t0[k]) / max_dt) + 1)
            pieces.append(extra)
            owners.append(np.full(len(extra), k))
    pieces.append(t0)  # the start of every segment (the only time of one of no duration)
    owners.append(every)
    times, which = np.concatenate(pieces), np.concatenate(owners)
    keep = (times >= t0[which]) & (times <= t1[which])
    times, which = times[keep], which[keep]
    order = np.lexsort((times, which))
    times, which = times[order], which[order]
    fresh = np.ones(len(times), dtype=bool)
    fresh[1:] = (times[1:] != times[:-1]) | (which[1:] != which[:-1])
    return times[fresh], which[fresh].astype(np.int64)


def _grid_states(segments: Sequence[Segment], times: FloatArray, owner: IntArray, nv: int) -> FloatArray:
    """The states at the flat sample times ``times`` of segments ``owner`` (as :func:`_states` for
    each segment: its own end points exactly, the dense output inside), the dense outputs of
    all RK segments evaluated together (:func:`~hybrid_automata.dense_output.many_segments_flat`
    when every segment with points inside has one, else per segment where needed)."""
    out = np.empty((len(times), nv))
    if not len(times):
        return out
    t0 = np.array([seg.t_start for seg in segments])[owner]
    t1 = np.array([seg.t_end for seg in segments])[owner]
    inner = (times > t0) & (times < t1)
    starts = np.array([seg.ys[0] for seg in segments]).reshape(len(segments), nv)
    ends = np.array([seg.ys[-1] for seg in segments]).reshape(len(segments), nv)
    before, after = ~inner & (times <= t0), ~inner & (times >= t1)
    out[before] = starts[owner[before]]
    out[after] = ends[owner[after]]
    if not inner.any():
        return out
    counts = np.bincount(owner[inner], minlength=len(segments))  # inner points per segment
    with_inner = np.flatnonzero(counts).tolist()
    if all(len(segments[k].ts) > 1 and segments[k].dense is not None for k in with_inner):
        # the usual case: every segment with points inside has a dense output, and the values
        # of all of them come in one array expression, in order
        denses = [segments[k].dense for k in with_inner]
        flat = many_segments_flat(denses, times[inner], counts[with_inner].tolist())
        if flat is not None:
            out[inner] = flat
            return out
    bounds = np.searchsorted(owner, np.arange(len(segments) + 1))
    parts = [slice(int(bounds[k]), int(bounds[k + 1])) for k in range(len(segments))]
    dense = [k for k in with_inner if len(segments[k].ts) > 1 and segments[k].dense is not None]
    inside = [times[parts[k]][inner[parts[k]]] for k in dense]
    found = many_segments_values([segments[k].dense for k in dense], inside)
    batched = dict(zip(dense, found, strict=True)) if found is not None else {}
    for k in with_inner:
        seg, mask = segments[k], inner[parts[k]]
        values = batched.get(k)
        if values is None:
            values = _states(seg, times[parts[k]], nv)[mask]
        block = out[parts[k]]  # a view: writing into it writes ``out``
        block[mask] = values
    return out


def _states(seg: Segment, grid: FloatArray, nv: int) -> FloatArray:
    """States at ``grid``: one dense-output call; the segment's own end points exactly."""
    out = np.empty((len(grid), nv))
    inner = (grid > seg.t_start) & (grid < seg.t_end)
    out[~inner & (grid <= seg.t_start)] = seg.ys[0]
    out[~inner & (grid >= seg.t_end)] = seg.ys[-1]
    if not inner.any():
        return out
    tin = grid[inner]
    if len(seg.ts) == 1:
        out[inner] = seg.ys[0]
        return out
    values: Any = None
    if seg.dense is not None:
        values = _dense_many(seg.dense, tin)
        if values is not None and values.shape == (nv, len(tin)):
            values = values.T
        elif values is None or values.shape != (len(tin), nv):
            values = np.array([seg.state_at(float(t)) for t in tin]).reshape(len(tin), nv)
    else:
        values = np.column_stack([np.interp(tin, seg.ts, seg.ys[:, k]) for k in range(nv)])
    out[inner] = values
    return out


def _dense_many(dense: Any, tt: FloatArray) -> Any:
    """``dense`` at all of ``tt`` in one call (an ``OdeSolution`` and the simulator's
    ``PiecewiseDense`` take arrays and return ``(n, len(tt))``), or ``None`` when it does not
    take arrays."""
    try:
        values = np.asarray(dense(tt), dtype=float)
    except (TypeError, ValueError, IndexError):
        return None
    return values if values.ndim == 2 and values.shape[1] == len(tt) else None
