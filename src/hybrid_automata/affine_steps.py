"""Scalar bounds of a location's affine atoms over one RK23/RK45 step.

Over an RK step the dense output is ``y(x) = y_old + h Q [x, x^2, ..., x^K]`` with
``x = (t - t_old) / h`` in [0, 1], so an affine atom ``s = c . y + e t + d`` is the
polynomial ``s(x) = s_old + sum_k a_k x^k`` with ``a_1 = h (c . Q_1 + e)`` and
``a_k = h c . Q_k``. Over ``[0, X]`` (``X`` = 1 for a full step, less for a step cut short),
with ``beta`` a bound of the atom's band on the step (:func:`slot_polys`):

* an atom farther from zero than ``B + beta``, ``B = sum_v |c_v| h sum_k |Q_vk| + |e| h``
  bounding how far it moves, keeps its sign and never rests;
* an atom whose slope in ``x`` stays above ``h beta`` in size *moves*: it is strictly
  monotone and never rests, so its resting-aware value is ``s`` itself. First the crude
  bound: where the slope's linear part ``a_1 + 2 a_2 x`` has one sign at ``x = 0`` and
  ``x = X``, its size is at least the smaller end's, less ``sum_(k >= 3) k |a_k| X^(k-1)``
  for the rest; else
* the polynomial's Bernstein coefficients bound its value and (their differences) its
  slope (:func:`near_span`); they can be halved by de Casteljau's algorithm
  (:func:`split`) for tighter bounds on half the interval. Where an atom may rest, resting
  moves its value by up to ``beta``: up for a ``>=`` atom, down for a ``>`` one
  (docs/semantics.md).

The band's bound is ``event_tol (1 + sum_v |c_v| (1 + |y_v|) + |e| (1 + |t|))`` with
``|y_v| <= |y_old_v| + h sum_k |Q_vk|``; rounding is covered by :data:`ULPS` ulps of the
terms. The per-slot arithmetic is code generated per shape of the atoms'
affine forms (:func:`_polys_function`): a few dozen float operations per atom and step.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .slot_values import SlotValues

__all__ = ["ULPS", "UNKNOWN", "NearSlot", "SlotSpan", "near_span", "pieces", "slot_polys", "split"]

_EPS = float(np.finfo(float).eps)
_INF = math.inf

#: The rounding margin, in ulps of the terms: the interpolant's value (``K + 2`` roundings
#: of ``|y_old| + h |Q|``), the atom's compiled value and the polynomial here (a few each).
ULPS = 64


class SlotSpan(NamedTuple):
    """What one slot's resting-aware value does on a piece of a step: it stays within
    ``[lo, hi]``; ``direction`` is +1 (-1) where it provably increases (decreases) strictly
    and never rests, else 0."""

    lo: float
    hi: float
    direction: int


#: A slot nothing is known of (not affine, or a value that is not finite).
UNKNOWN = SlotSpan(-_INF, _INF, 0)


class NearSlot(NamedTuple):
    """A slot within reach of zero on a step: its Bernstein coefficients on each piece."""

    pieces: list[list[float]]  # at the current depth, in time order
    length: float  # of each piece, in x
    beta: float
    slack: float
    kind: str


def slot_polys(
    slots: SlotValues, interp: Any, X: float
) -> tuple[list[SlotSpan | NearSlot], float, list[float]] | None:
    """Per slot on ``[0, X]`` of the RK step ``interp``: the :class:`SlotSpan` of a slot
    that keeps its sign by the crude bound ``|s - s0| <= sum_v |c_v| h sum_k |Q_vk| + |e| h``
    (or of one nothing is known of), or that is monotone by the crude slope bound, else its
    Bernstein form (:class:`NearSlot`); the largest rounding margin of the slots' values; and
    their values at ``X`` (``nan`` where not affine). ``None`` when no slot is affine or the
    step is empty. The arithmetic is generated code (:func:`_polys_function`), one function
    per shape of the slots' affine forms."""
    polys_of = step_polys(slots, int(interp.Q.shape[1]))
    found = None if polys_of is None else polys_of(interp, X)
    return None if found is None else found[:3]


def step_polys(
    slots: SlotValues, K: int
) -> Callable[[Any, float], tuple[list[SlotSpan | NearSlot], float, list[float], bool] | None] | None:
    """:func:`slot_polys` for the steps of one segment (interpolants with ``K`` columns of
    ``Q``), its generated function looked up once: ``polys(interp, X)`` gives
    ``slot_polys``' triple and whether some slot is a :class:`NearSlot`. ``None`` when no
    slot is affine."""
    shape = slots.affine.shape()
    if shape is None:
        return None
    structure, values, kinds = shape
    fn = _polys_function(structure, K)
    tol = slots.event_tol * (1.0 + 1e-9)

    def polys(interp: Any, X: float) -> tuple[list[SlotSpan | NearSlot], float, list[float], bool] | None:
        h = float(interp.h)
        if not h > 0 or not X > 0:
            return None
        found: tuple[list[SlotSpan | NearSlot], float, list[float], bool] = fn(
            h, float(interp.t_old), X, interp.Q.tolist(), interp.y_old.tolist(), tol, values, kinds
        )
        return found

    return polys


def _near(s0: float, a: list[float], X: float, beta: float, slack: float, kind: str) -> NearSlot:
    """A slot within reach of zero that the crude bounds do not decide: its Bernstein form."""
    return NearSlot([_bernstein(s0, a, X)], X, beta, slack, kind)


#: Generated span functions by the slots' affine structure and the interpolant's order.
_POLYS: dict[tuple[Any, int], Callable[..., Any]] = {}


def _polys_function(structure: tuple[Any, ...], K: int) -> Callable[..., Any]:
    """The straight-line code of :func:`slot_polys` for slots of the affine ``structure``
    (:meth:`~hybrid_automata.affine_slots.AffineSlots.shape`) and interpolants with
    ``K`` columns of ``Q``. Per step: each variable's travel ``h sum_k |Q_vk|`` once; per
    slot its value at the step's start ``s0 = c . y_old + e t_old + d``, the crude bound
    ``B``, the band bound ``beta``, the rounding margin (:data:`ULPS` ulps of the terms
    ``sum |c_v| |y_v| + |e| |t|``, twice for the constant ``|d| <= |s| + terms``, of ``|s0|``
    and of ``B``: the value here and the atom's compiled value both lie within it of the
    exact one), its power coefficients ``a_k``, its value at ``X``, and the crude slope
    bound."""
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
        lin = "a[0] + 2.0 * a[1] * X1" if K > 1 else "a[0]"
        rest = " + ".join(f"{k + 1}.0 * abs(a[{k}]) * X{k}" for k in range(2, K)) or "0.0"
        body += [
            f"    s0 = {s0}",
            f"    ts = {size or '0.0'}",
            f"    B = {reach or '0.0'}",
            f"    beta = tol * ({ones} + ts)",
            f"    slack = {ULPS * _EPS!r} * (2.0 * ts + abs(s0) + B)",
            "    if slack > margin: margin = slack",
            f"    a = [{', '.join(f'h * ({p or 0.0})' for p in poly)}]",
            f"    s1 = s0 + {end}",
            "    ends.append(s1)",
            "    if not isfinite(B + slack + s0): out.append(UNKNOWN)",
            "    elif abs(s0) > B + beta + slack: out.append(Span(s0 - B - slack, s0 + B + slack, 0))",
            "    else:",
            # the crude slope bound: the slope's linear part a_1 + 2 a_2 x keeps its sign on
            # [0, X] when it has one sign at both ends, its size then at least the smaller
            # end's; the rest is at most sum_(k >= 3) k |a_k| X^(k-1), written out
            f"        lin = {lin}",
            "        low = min(abs(a[0]), abs(lin)) if (a[0] > 0) == (lin > 0) else 0.0",
            f"        if low - ({rest}) > h * beta + {2 * K} * slack / X:",
            "            out.append(Span(min(s0, s1) - slack, max(s0, s1) + slack, 1 if a[0] > 0 else -1))",
            "        else:",
            f"            out.append(near(s0, a, X, beta, slack, kinds[{i}]))",
            "            some_near = True",
        ]
    head = [
        "def polys(h, t_old, X, Q, y_old, tol, values, kinds):",
        f"    {', '.join(names)}{',' if len(names) == 1 else ''} = values",
        "    t_big = max(abs(t_old), abs(t_old + h))",
        "    margin = 0.0",
        "    some_near = False",
        "    out = []",
        "    ends = []",
    ]
    head += [f"    X{k} = X{k - 1} * X" if k > 1 else "    X1 = X" for k in range(1, K + 1)]
    for v in used:
        qs = " + ".join(f"abs(q{v}[{k}])" for k in range(K))
        head += [f"    q{v} = Q[{v}]", f"    tr{v} = h * ({qs})", f"    ay{v} = abs(y_old[{v}]) + tr{v}"]
    source = "\n".join([*head, *body, "    return out, margin, ends, some_near"])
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


def near_span(b: list[float], length: float, h: float, beta: float, slack: float, kind: str) -> SlotSpan:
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


def pieces(polys: list[SlotSpan | NearSlot], h: float) -> list[list[SlotSpan]]:
    """The slots' spans on each piece of the current depth."""
    if not any(isinstance(p, NearSlot) for p in polys):
        return [polys]  # type: ignore[list-item]  # (all spans)
    count = max((len(p.pieces) for p in polys if isinstance(p, NearSlot)), default=1)
    out: list[list[SlotSpan]] = [[] for _ in range(count)]
    for p in polys:
        for j in range(count):
            out[j].append(p if isinstance(p, SlotSpan) else near_span(p.pieces[j], p.length, h, *p[2:]))
    return out


def split(polys: list[SlotSpan | NearSlot]) -> list[SlotSpan | NearSlot]:
    """Every near slot's pieces halved."""
    out: list[SlotSpan | NearSlot] = []
    for p in polys:
        if isinstance(p, NearSlot):
            pieces = [half for b in p.pieces for half in _halves(b)]
            p = NearSlot(pieces, p.length / 2, p.beta, p.slack, p.kind)
        out.append(p)
    return out


