"""Dense output of a flow segment: pieces of ``solve_ivp`` solutions stitched in time."""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.integrate

from .model import FloatArray

__all__ = [
    "PiecewiseDense",
    "StepSpans",
    "StepStack",
    "dense_bytes",
    "many_segments_flat",
    "many_segments_values",
    "ode_solution",
    "rk_arrays",
    "rk_stack",
    "solution_values",
    "step_spans",
    "step_stack",
    "successive_powers",
]


def ode_solution(ts: FloatArray, interpolants: list[Any], alt_segment: bool = False) -> Any:
    """``scipy.integrate.OdeSolution(ts, interpolants, alt_segment)`` for the steps of one
    solver run, whose times are strictly monotone by construction (or one zero-length
    step): the attributes are set without the constructor's checks of ``ts`` (a tenth of a
    short segment's own work). The first call in a process compares the result with the
    constructor's, attribute by attribute, on a test case; if they differ (another SciPy),
    every solution is constructed."""
    global _FAST_SOLUTION
    if _FAST_SOLUTION is None:
        _FAST_SOLUTION = _solutions_agree()
    if not _FAST_SOLUTION:
        return scipy.integrate.OdeSolution(ts, interpolants, alt_segment=alt_segment)
    return _solution(ts, interpolants, alt_segment)


_FAST_SOLUTION: bool | None = None


def _solution(ts: FloatArray, interpolants: list[Any], alt_segment: bool) -> Any:
    sol = object.__new__(scipy.integrate.OdeSolution)
    sol.n_segments = len(interpolants)
    sol.ts = ts
    sol.interpolants = interpolants
    if ts[-1] >= ts[0]:
        sol.t_min, sol.t_max, sol.ascending = ts[0], ts[-1], True
        sol.side = "right" if alt_segment else "left"
        sol.ts_sorted = ts
    else:
        sol.t_min, sol.t_max, sol.ascending = ts[-1], ts[0], False
        sol.side = "left" if alt_segment else "right"
        sol.ts_sorted = ts[::-1]
    return sol


def _solutions_agree() -> bool:
    """Whether :func:`_solution` gives the constructor's attributes (names, types, values),
    forwards and backwards, with and without ``alt_segment``."""
    try:
        for ts in (np.array([0.0, 0.5, 1.0]), np.array([1.0, 0.5, 0.0]), np.array([2.0, 2.0])):
            for alt in (False, True):
                pieces = [object() for _ in range(len(ts) - 1)]
                a = vars(scipy.integrate.OdeSolution(ts, pieces, alt_segment=alt))
                b = vars(_solution(ts, pieces, alt))
                if a.keys() != b.keys():
                    return False
                for name, value in a.items():
                    other = b[name]
                    if type(value) is not type(other):
                        return False
                    if isinstance(value, np.ndarray):
                        if not (np.array_equal(value, other) and (value.base is ts) == (other.base is ts)):
                            return False
                    elif value is not other and value != other:
                        return False
    except Exception:  # another SciPy's internals
        return False
    return True


def rk_stack(sol: Any) -> StepStack | None:
    """The :class:`StepStack` of an ``OdeSolution`` whose pieces are all RK23/RK45 or all
    DOP853 interpolants (:func:`step_stack`); ``None`` for other interpolants. Not kept: a
    recorded trajectory's memory stays that of its interpolants."""
    return step_stack(getattr(sol, "interpolants", None) or [])


def rk_arrays(interps: Sequence[Any]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None:
    """``(t_old, h, Q, y_old)`` of RK23/RK45 interpolants (``y = y_old + h Q [x, x^2, ...]``,
    ``x = (t - t_old) / h``), stacked over the steps (shapes (m,), (m,), (m, n_vars,
    order + 1), (m, n_vars)); ``None`` when there are none or one is of another kind."""
    if not interps or not all(type(i).__name__ == "RkDenseOutput" for i in interps):
        return None
    return (
        np.array([i.t_old for i in interps]),
        np.array([i.h for i in interps]),
        np.array([i.Q for i in interps]),
        np.array([i.y_old for i in interps]),
    )


@dataclass(frozen=True)
class StepStack:
    """Interpolants of consecutive solver steps stacked into arrays, to be evaluated at many
    points in one array expression: ``kind`` ``"rk"`` (RK23/RK45, ``coeffs`` is ``Q``, (m,
    n_vars, order + 1)) or ``"dop853"`` (``coeffs`` is ``F``, (m, 7, n_vars)); ``t_old``,
    ``h`` (m,) and ``y_old`` (m, n_vars)."""

    kind: str
    t_old: FloatArray
    h: FloatArray
    coeffs: FloatArray
    y_old: FloatArray

    def values(self, seg: np.ndarray, ts: FloatArray) -> FloatArray:
        """Values (n, n_vars) at ``ts`` of the steps ``seg`` (indices, one per point): RK
        steps by the RK formula (equal to SciPy's up to rounding), DOP853 steps with SciPy's
        own operations in its order (bit for bit)."""
        if self.kind == "rk":
            return _rk_values((self.t_old, self.h, self.coeffs, self.y_old), seg, ts)
        x = ((ts - self.t_old[seg]) / self.h[seg])[:, None]
        F = self.coeffs
        y = np.zeros((len(ts), F.shape[2]))
        for i in range(F.shape[1]):
            y += F[seg, F.shape[1] - 1 - i]
            y *= x if i % 2 == 0 else 1 - x
        y += self.y_old[seg]
        return y


def step_stack(interps: Sequence[Any]) -> StepStack | None:
    """The :class:`StepStack` of interpolants that are all RK23/RK45 or all DOP853 ones;
    ``None`` when there are none or their kinds differ."""
    if not interps:
        return None
    rk = rk_arrays(interps)
    if rk is not None:
        return StepStack("rk", *rk[:2], rk[2], rk[3])
    if not all(type(i).__name__ == "Dop853DenseOutput" for i in interps):
        return None
    return StepStack(
        "dop853",
        np.array([i.t_old for i in interps]),
        np.array([i.h for i in interps]),
        np.array([i.F for i in interps]),
        np.array([i.y_old for i in interps]),
    )


def successive_powers(x: FloatArray, count: int, axis: int) -> FloatArray:
    """``x, x^2, ..., x^count`` along a new axis ``axis`` of ``x``'s shape, each the one before
    times ``x``: the numbers of ``np.cumprod(np.repeat(np.expand_dims(x, axis), count, axis),
    axis)``, several times faster (numpy's accumulation along a short axis is slow)."""
    shape = list(np.shape(x))
    shape.insert(axis, count)
    out: FloatArray = np.empty(shape)
    index: list[Any] = [slice(None)] * len(shape)
    previous = None
    for j in range(count):
        index[axis] = j
        here = out[tuple(index)]  # a view: writing into it writes ``out``
        if previous is None:
            here[...] = x
        else:
            np.multiply(previous, x, out=here)
        previous = here
    return out


def _rk_values(stack: tuple[FloatArray, ...], seg: np.ndarray, ts: FloatArray) -> FloatArray:
    """Values (n, n_vars) at ``ts`` of the RK steps ``seg`` of a :func:`rk_arrays` stack."""
    t_old, h, Q, y_old = stack
    x = (ts - t_old[seg]) / h[seg]
    powers = successive_powers(x, Q.shape[2], 1)  # (n, order + 1)
    values: FloatArray = y_old[seg] + h[seg, None] * np.einsum("nvo,no->nv", Q[seg], powers)
    return values


@dataclass(frozen=True)
class StepSpans:
    """How far the dense output of each step can move from the step's start.

    Over step ``j`` (``t_old[j]`` to ``t_new[j]``), ``y(t) - y_old[j] = sum_p coeffs[j, :, p]
    w_p(t)`` with weights ``|w_p| <= 1`` on the step; so a linear function ``c . y`` moves by at
    most ``sum_p |c . coeffs[j, :, p]|``. The same in powers of ``x = (t - t_old) / h``:
    ``y - y_old = sum_k powers[j, :, k] x^(k + 1)``. Shapes (m,), (m,), (m, n_vars),
    (m, n_vars, P), (m, n_vars, K).
    """

    t_old: FloatArray
    t_new: FloatArray
    y_old: FloatArray
    coeffs: FloatArray
    powers: FloatArray

    def linear_bounds(self, c: FloatArray) -> tuple[FloatArray, FloatArray]:
        """For rows ``c`` (shape (A, n_vars)), over each step: how far ``c . y`` can move
        (``sum_p |c . coeffs_p|``) and a lower bound of its slope ``|d(c . y)/dx|``
        (``|a_1| - sum_(k >= 2) k |a_k|`` with ``a = c . powers``; negative: nothing is known).
        Both of shape (m, A)."""
        a = np.abs(np.matmul(c, self.powers))  # (m, A, K)
        moves = a.sum(axis=2) if self.powers is self.coeffs else np.abs(np.matmul(c, self.coeffs)).sum(axis=2)
        floor = a[:, :, 0] - a[:, :, 1:] @ np.arange(2.0, a.shape[2] + 1)
        return moves, floor


def _dop853_weights() -> FloatArray:
    """``W[i]``: the coefficients of ``x^1 .. x^7`` in the weight of ``F[i]`` in SciPy's
    DOP853 interpolant (its loop folds ``F`` in reverse, times ``x`` and ``1 - x`` in turn)."""
    out = np.zeros((7, 8))
    for i in range(7):
        poly = np.zeros(8)
        for j, k in enumerate(reversed(range(7))):
            if k == i:
                poly[0] += 1.0
            poly = np.roll(poly, 1) if j % 2 == 0 else poly - np.roll(poly, 1)  # times x, 1 - x
        out[i] = poly
    return out[:, 1:]


_DOP853_WEIGHTS = _dop853_weights()


def step_spans(sol: Any) -> StepSpans | None:
    """The :class:`StepSpans` of an ``OdeSolution`` whose pieces are all RK23/RK45
    interpolants (``y - y_old = h Q [x, x^2, ...]``, ``0 <= x <= 1``: weights ``x^p``) or all
    DOP853 ones (``F`` folded with factors ``x`` and ``1 - x``, each in [0, 1]: the weights are
    products of them); ``None`` for other methods."""
    interps = getattr(sol, "interpolants", None)
    if not interps:
        return None
    kind = type(interps[0]).__name__
    if not all(type(i).__name__ == kind for i in interps):
        return None
    t_old = np.array([i.t_old for i in interps], dtype=float)
    t_new = np.array([i.t for i in interps], dtype=float)
    if kind == "RkDenseOutput":
        coeffs = powers = (t_new - t_old)[:, None, None] * np.array([i.Q for i in interps])
    elif kind == "Dop853DenseOutput":
        coeffs = np.array([i.F for i in interps]).transpose(0, 2, 1)
        powers = coeffs @ _DOP853_WEIGHTS
    else:
        return None
    y_old = np.array([i.y_old for i in interps]).astype(float, copy=False)
    return StepSpans(t_old, t_new, y_old, coeffs, powers)


def solution_values(sol: Any, ts: FloatArray) -> FloatArray:
    """``sol(ts)`` of an ``OdeSolution``, shape (n_vars, len(ts)): RK23/RK45 and DOP853 steps
    evaluated together in one array expression (:class:`StepStack`, same step choice as
    ``OdeSolution``), other methods through ``sol`` itself."""
    stack = rk_stack(sol)
    ts = np.asarray(ts, dtype=float)
    if stack is None or not getattr(sol, "ascending", True):
        return np.asarray(sol(ts), dtype=float)
    seg = np.searchsorted(sol.ts, ts, side=sol.side) - 1
    seg = np.clip(seg, 0, len(stack.h) - 1)
    return np.ascontiguousarray(stack.values(seg, ts).T)


def many_segments_values(denses: Sequence[Any], points: Sequence[FloatArray]) -> list[FloatArray] | None:
    """The dense outputs of several consecutive segments (each a :class:`PiecewiseDense` or an
    ``OdeSolution``, in time order) at their own points, each strictly inside its segment:
    one array expression for all of them (the formula and step choice of
    :func:`solution_values`), values of shape (n_k, n_vars). ``None`` unless the steps of
    all segments are ascending RK23/RK45 ones, or all ascending DOP853 ones."""
    counts = [len(p) for p in points]
    flat = many_segments_flat(denses, np.concatenate(points) if points else np.empty(0), counts)
    if flat is None:
        return None
    return np.split(flat, np.cumsum(counts)[:-1]) if points else []


def many_segments_flat(denses: Sequence[Any], ts: FloatArray, counts: Sequence[int]) -> FloatArray | None:
    """:func:`many_segments_values` with the points of all segments given flat (``counts[k]``
    of them for segment ``k``, in order) and their values returned flat, shape
    ``(len(ts), n_vars)``: the same numbers, without splitting and joining."""
    interps: list[Any] = []
    first: list[int] = []
    for dense in denses:
        first.append(len(interps))
        for piece in getattr(dense, "_pieces", None) or [dense]:
            found = getattr(piece, "interpolants", None)
            if not found or not getattr(piece, "ascending", True):
                return None
            interps.extend(found)
    stack = step_stack(interps)
    if stack is None:
        return None
    if not len(ts):
        return np.empty((0, stack.y_old.shape[1]))
    ends = [*first[1:], len(interps)]
    # The step of a point: the last one starting before it (as OdeSolution's side="left"),
    # kept within the point's own segment.
    seg = np.searchsorted(stack.t_old, ts, side="left") - 1
    seg = np.clip(seg, np.repeat(first, counts), np.repeat(ends, counts) - 1)
    values: FloatArray = stack.values(seg, ts)
    return values


class PiecewiseDense:
    """Dense output of a segment integrated in pieces (breakpoints, chunks): ``(t)`` picks the
    piece that covers ``t`` by bisection."""

    def __init__(self, t_start: float, dense: Any) -> None:
        self._starts: list[float] = [t_start]
        self._pieces: list[Any] = [dense]

    def append(self, t_start: float, dense: Any) -> None:
        self._starts.append(t_start)
        self._pieces.append(dense)

    def __call__(self, t: Any) -> FloatArray:
        if np.ndim(t) == 0:
            i = max(bisect.bisect_left(self._starts, t) - 1, 0)
            return np.asarray(self._pieces[i](t), dtype=float)
        ts = np.asarray(t, dtype=float)
        if len(self._pieces) == 1:  # the usual case: one solver call for the segment
            return _values(self._pieces[0], ts)
        which = np.maximum(np.searchsorted(self._starts, ts, side="left") - 1, 0)
        parts = {int(i): _values(self._pieces[int(i)], ts[which == i]) for i in np.unique(which)}
        first = next(iter(parts.values()))
        out = np.empty((first.shape[0], ts.size))
        for i, values in parts.items():
            out[:, which == i] = values
        return out


def _values(piece: Any, ts: FloatArray) -> FloatArray:
    if hasattr(piece, "interpolants"):
        return solution_values(piece, ts)
    return np.asarray(piece(ts), dtype=float)


def dense_bytes(dense: Any) -> int:
    """Approximate memory of a ``solve_ivp`` dense output (its interpolants' arrays)."""
    total = 0
    for interp in getattr(dense, "interpolants", ()) or ():
        kind = type(interp).__name__
        if kind == "RkDenseOutput":  # its only arrays (the loop below gives the same sum)
            total += interp.Q.nbytes + interp.y_old.nbytes
        elif kind == "Dop853DenseOutput":
            total += interp.F.nbytes + interp.y_old.nbytes
        else:
            for value in vars(interp).values():
                if isinstance(value, np.ndarray):
                    total += value.nbytes
    return total
