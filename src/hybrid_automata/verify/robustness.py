"""STL semantics on a run's sample grid: quantitative (space robustness) and Boolean.

A formula is evaluated on the samples of a :class:`~.sample_grid.SampleGrid` ``(t_i, loc_i,
y_i)`` in hybrid-time order. The value at sample ``i`` is:

* a comparison: its signed margin (``s`` for ``s >= 0``/``s > 0``, ``-|s|`` for ``==``,
  ``|s|`` for ``!=``; ``min``/``max`` over ``and``/``or`` inside it);
* ``in(q...)``: ``+inf`` while one of the locations is active, ``-inf`` otherwise;
* ``not``: ``-r``; ``and``/``or``: ``min``/``max``; ``a implies b`` = ``not a or b``;
* ``always[a,b] f``: ``min`` of ``f`` over the samples ``k >= i`` with ``t_k - t_i`` in
  ``[a, b]``; ``eventually``: ``max`` over the same; an empty window (beyond the run's end)
  gives ``+inf`` for ``always`` and ``-inf`` for ``eventually``;
* ``f until[a,b] g``: ``max`` over those ``k`` of ``min(g_k, min(f_i, ..., f_k))``.

**Hybrid time.** A jump instant carries two samples with the same ``t``: the pre-jump one
(source location, ``state_before``) first, then the post-jump one. A window at sample ``i``
takes the samples *after* ``i`` in this order, so both sides of a jump are seen by every
window that contains its instant, and a post-jump sample never looks back at the pre-jump
one. Windows are in time: ``always[0, 0] f`` at a pre-jump sample also sees the post-jump
sample.

The formula's robustness is its value at sample 0 (the run's initial point). The Boolean
semantics is the same recursion on truth values, with each comparison decided exactly by
:meth:`~hybrid_automata.expressions.Atom.holds` (``tolerance`` widens every boundary); it
gives the verdict, which differs from ``robustness >= 0`` only on boundaries.

Range minima and maxima use a sparse table (``O(n log n)`` numpy work per temporal operator);
``until`` with a bounded window is ``O(n w)`` in the window's sample count ``w``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..expressions import And, Atom, Condition
from ..model import FloatArray
from .sampling import SignalTable, atom_robustness
from .stl import Always, Const, Eventually, Formula, InLocation, Not, Predicate, StlAnd, StlOr, Until

__all__ = ["Evaluation", "condition_arrays", "evaluate", "window_bounds", "window_reduce"]


def window_bounds(t: FloatArray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """For every sample ``i``, the index range ``[first, last]`` of the samples ``k >= i`` with
    ``t_k - t_i`` in ``[lo, hi]`` (empty when ``first > last``)."""
    n = len(t)
    idx = np.arange(n)
    first = np.maximum(idx, np.searchsorted(t, t + lo, side="left")) if lo > 0 else idx
    last = np.full(n, n - 1) if math.isinf(hi) else np.searchsorted(t, t + hi, side="right") - 1
    return first, last


def window_reduce(x: FloatArray, first: np.ndarray, last: np.ndarray, op: str) -> FloatArray:
    """``min`` (``op="min"``) or ``max`` of ``x[first_i : last_i + 1]`` for every ``i``
    (``+inf``/``-inf`` for an empty range), with a sparse table."""
    fn = np.minimum if op == "min" else np.maximum
    empty_value = math.inf if op == "min" else -math.inf
    n = len(x)
    out = np.full(n, empty_value)
    ok = first <= last
    if not ok.any():
        return out
    if np.all(last[ok] == n - 1) and np.array_equal(first, np.arange(n)):
        acc = fn.accumulate(x[::-1])[::-1]
        return acc
    levels = [np.asarray(x, dtype=float)]
    span = 1
    while 2 * span <= n:
        prev = levels[-1]
        levels.append(fn(prev[:-span], prev[span:]))
        span *= 2
    f, la = first[ok], last[ok]
    length = la - f + 1
    p = np.floor(np.log2(length)).astype(int)
    res = np.empty(len(f))
    for level in np.unique(p):
        sel = p == level
        table = levels[level]
        res[sel] = fn(table[f[sel]], table[la[sel] - (1 << level) + 1])
    out[ok] = res
    return out


def condition_arrays(
    cond: Condition,
    table: SignalTable,
    constants: Mapping[str, float],
    tolerance: float = 0.0,
    k: int | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Robustness and truth (1.0/0.0) of a condition over the grid, or over the samples of
    location ``k`` only; ``tolerance`` widens each comparison's boundary for the truth."""
    if isinstance(cond, Atom):
        s = table.atom(cond, constants, k)
        if cond.kind == "ge":
            b = s >= -tolerance
        elif cond.kind == "gt":
            b = s > -tolerance
        elif cond.kind == "eq":
            b = np.abs(s) <= tolerance
        else:
            b = np.abs(s) > tolerance
        return atom_robustness(cond, s), b.astype(float)
    n = len(table.grid) if k is None else int(table.mask(k).sum())
    is_and = isinstance(cond, And)
    if not cond.children:
        v = math.inf if is_and else -math.inf
        return np.full(n, v), np.full(n, 1.0 if is_and else 0.0)
    fn = np.minimum if is_and else np.maximum
    rs, bs = zip(*(condition_arrays(c, table, constants, tolerance, k) for c in cond.children), strict=True)
    return fn.reduce(np.vstack(rs), axis=0), fn.reduce(np.vstack(bs), axis=0)


@dataclass
class Evaluation:
    """Values of every sub-formula over the grid: ``robust[id(f)]`` and ``truth[id(f)]``
    (1.0 true, 0.0 false)."""

    table: SignalTable
    constants: Mapping[str, float]
    tolerance: float = 0.0
    robust: dict[int, FloatArray] = field(default_factory=dict)
    truth: dict[int, FloatArray] = field(default_factory=dict)
    windows: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)

    @property
    def t(self) -> FloatArray:
        return self.table.grid.t

    def bounds(self, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
        key = (lo, hi)
        if key not in self.windows:
            self.windows[key] = window_bounds(self.t, lo, hi)
        return self.windows[key]

    # -- recursion --------------------------------------------------------------------------
    def run(self, f: Formula) -> tuple[FloatArray, FloatArray]:
        k = id(f)
        if k not in self.robust:
            self.robust[k], self.truth[k] = self._eval(f)
        return self.robust[k], self.truth[k]

    def _eval(self, f: Formula) -> tuple[FloatArray, FloatArray]:
        n = len(self.t)
        if isinstance(f, Predicate):
            return self._condition(f.condition)
        if isinstance(f, Const):
            v = math.inf if f.value else -math.inf
            return np.full(n, v), np.full(n, 1.0 if f.value else 0.0)
        if isinstance(f, InLocation):
            names = self.table.grid.locations
            wanted = [k for k, name in enumerate(names) if name in f.locations]
            inside = np.isin(self.table.grid.loc, wanted)
            return np.where(inside, math.inf, -math.inf), inside.astype(float)
        if isinstance(f, Not):
            r, b = self.run(f.child)
            return -r, 1.0 - b
        if isinstance(f, StlAnd | StlOr):
            fn = np.minimum if isinstance(f, StlAnd) else np.maximum
            rs, bs = zip(*(self.run(c) for c in f.children), strict=True)
            return fn.reduce(np.vstack(rs), axis=0), fn.reduce(np.vstack(bs), axis=0)
        if isinstance(f, Always | Eventually):
            r, b = self.run(f.child)
            first, last = self.bounds(f.lo, f.hi)
            op = "min" if isinstance(f, Always) else "max"
            return window_reduce(r, first, last, op), window_reduce(b, first, last, op)
        assert isinstance(f, Until)
        rl, bl = self.run(f.left)
        rr, br = self.run(f.right)
        return self._until(rl, rr, f.lo, f.hi), self._until(bl, br, f.lo, f.hi)

    def _condition(self, cond: Condition) -> tuple[FloatArray, FloatArray]:
        return condition_arrays(cond, self.table, self.constants, self.tolerance)

    def _until(self, left: FloatArray, right: FloatArray, lo: float, hi: float) -> FloatArray:
        n = len(left)
        out = np.full(n, -math.inf)
        if lo == 0.0 and math.isinf(hi):
            acc = -math.inf
            for i in range(n - 1, -1, -1):
                acc = min(left[i], max(right[i], acc))
                out[i] = acc
            return out
        first, last = self.bounds(lo, hi)
        for i in range(n):
            a, b = int(first[i]), int(last[i])
            if a > b:
                continue
            prefix = np.minimum.accumulate(left[i:b + 1])[a - i:]
            out[i] = float(np.max(np.minimum(right[a:b + 1], prefix)))
        return out

    # -- explanation ------------------------------------------------------------------------
    def decisive(self, f: Formula, i: int = 0) -> tuple[int, Formula]:
        """The sample (and the leaf of ``f``) whose value decides the robustness of ``f`` at
        sample ``i``: the minimising sample of an ``always``, the maximising one of an
        ``eventually``, the deciding operand of ``and``/``or``."""
        value = self.run(f)[0][i]

        def same(x: float) -> bool:
            return bool(x == value or (math.isnan(x) and math.isnan(value)))

        if isinstance(f, Not):
            return self.decisive(f.child, i)
        if isinstance(f, StlAnd | StlOr):
            for c in f.children:
                if same(self.run(c)[0][i]):
                    return self.decisive(c, i)
            return i, f
        if isinstance(f, Always | Eventually):
            first, last = self.bounds(f.lo, f.hi)
            a, b = int(first[i]), int(last[i])
            if a > b:
                return i, f
            child = self.run(f.child)[0][a:b + 1]
            hits = np.flatnonzero((child == value) | (np.isnan(child) & math.isnan(value)))
            return self.decisive(f.child, a + int(hits[0])) if len(hits) else (i, f)
        if isinstance(f, Until):
            first, last = self.bounds(f.lo, f.hi)
            a, b = int(first[i]), int(last[i])
            if a > b:
                return i, f
            left, right = self.run(f.left)[0], self.run(f.right)[0]
            prefix = np.minimum.accumulate(left[i:b + 1])
            vals = np.minimum(right[a:b + 1], prefix[a - i:])
            k = a + int(np.argmax(vals))
            if right[k] <= prefix[k - i]:
                return self.decisive(f.right, k)
            return self.decisive(f.left, i + int(np.argmin(left[i:k + 1])))
        return i, f


def evaluate(
    f: Formula, table: SignalTable, constants: Mapping[str, float], tolerance: float = 0.0
) -> Evaluation:
    """Evaluate ``f`` (and all its sub-formulas) over ``table``'s grid."""
    ev = Evaluation(table, constants, tolerance)
    ev.run(f)
    return ev


#: Convenience for callers that only need the robustness at the initial point.
def robustness_at_start(f: Formula, table: SignalTable, constants: Mapping[str, float]) -> float:
    return float(evaluate(f, table, constants).run(f)[0][0])

