"""One flow segment with terminal events, stepped directly on SciPy's ODE solvers.

:func:`integrate_flow` is ``scipy.integrate.solve_ivp(..., events=..., dense_output=True)``
for this project's case (every event terminal, no ``t_eval``), with the same solver classes,
the same sign-change test (``find_active_events``) and the same root finder (Brent's method
on the step's dense output, ``xtol = rtol = 4 eps``), so event times agree with
``solve_ivp`` to the last bit. What it adds:

* the per-call overhead of ``solve_ivp`` (argument checks, result assembly) is gone, and so
  is that of ``brentq`` (its argument checks and ``nan`` wrapper: the compiled iteration it
  calls is called directly, with the same ``nan`` test);
* while the solver is inside a step, :func:`current_tangent` gives the derivative of the
  step's interpolant, ``dy/dt`` along the computed solution, without evaluating the flow:
  the event functions use it to tell a resting atom from a moving one (see
  :mod:`hybrid_automata.events`).

Time runs forward (``t_bound >= t0``).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.integrate
import scipy.optimize

from .dense_output import ode_solution
from .model import FloatArray
from .solver_restart import SolverPool

__all__ = [
    "SOLVERS",
    "FlowResult",
    "current_interpolant",
    "integrate_flow",
    "interpolant_tangent",
    "solution_tangent",
]

#: The solver classes behind the ``method`` names (those of ``solve_ivp``).
SOLVERS: dict[str, type[scipy.integrate.OdeSolver]] = {
    "RK23": scipy.integrate.RK23,
    "RK45": scipy.integrate.RK45,
    "DOP853": scipy.integrate.DOP853,
    "Radau": scipy.integrate.Radau,
    "BDF": scipy.integrate.BDF,
    "LSODA": scipy.integrate.LSODA,
}

_EPS = float(np.finfo(float).eps)

#: Central-difference step, relative to the step length, for interpolants without an exact
#: derivative (Radau, BDF, LSODA).
_TANGENT_STEP = 1e-3


#: The explicit Runge-Kutta methods: their steps call ``solver.fun`` and nothing else.
_EXPLICIT = frozenset({"RK23", "RK45", "DOP853"})

#: Steps in a row that do not advance time (LSODA can return such steps forever, e.g. for a
#: derivative of 1e300) before the segment ends as a solver failure.
_MAX_IDLE_STEPS = 100


@dataclass
class FlowResult:
    """What :func:`integrate_flow` returns, named as ``solve_ivp``'s result.

    ``t`` (n_points,) and ``y`` (n_vars, n_points) are the accepted step points (the last one
    is the event's root when one fired); ``sol`` the dense output over them (``None`` with a
    single point); ``status`` 0 (reached ``t_bound``), 1 (a terminal event) or -1 (the solver
    failed, ``message`` says why); ``fired`` the indices of the events whose roots lie at or
    before the stop, earliest first.
    """

    t: FloatArray
    y: FloatArray
    sol: Any
    status: int
    message: str
    fired: list[int] = field(default_factory=list)


class _Context(threading.local):
    """The interpolant of the step the solver is in (for :func:`current_tangent`), per
    thread: simulations in threads (a Dask worker's) do not see each other's steps."""

    interpolant: Any = None


_CONTEXT = _Context()


def current_interpolant() -> Any:
    """The dense output of the step the solver is in (``None`` outside a step)."""
    return _CONTEXT.interpolant


def current_tangent(t: float) -> FloatArray | None:
    """``dy/dt`` of the current step's interpolant at ``t``, or ``None`` outside a step."""
    interp = _CONTEXT.interpolant
    if interp is None or not interp.t_min <= t <= interp.t_max:
        return None
    return interpolant_tangent(interp, t)


def interpolant_tangent(interp: Any, t: float) -> FloatArray:
    """The time derivative of one step's dense output at ``t`` (exact for the RK family)."""
    h = interp.t_max - interp.t_min
    kind = type(interp).__name__
    if kind == "RkDenseOutput":  # RK23, RK45: y = y_old + h Q [x, x^2, ...], x = (t - t_old) / h
        Q = interp.Q
        x = (t - interp.t_old) / interp.h
        coefficients = [1.0] * Q.shape[1]  # d/dx x^k = k x^(k-1)
        xk = 1.0
        for k in range(1, Q.shape[1]):
            xk *= x
            coefficients[k] = (k + 1) * xk
        return np.asarray(np.dot(Q, np.array(coefficients)), dtype=float)
    if kind == "Dop853DenseOutput":  # DOP853: nested Horner form in x and 1 - x
        F = interp.F
        x = (t - interp.t_old) / interp.h
        y = np.zeros_like(interp.y_old)
        dy = np.zeros_like(interp.y_old)
        for i, f in enumerate(reversed(F)):
            y = y + f
            if i % 2 == 0:
                dy, y = dy * x + y, y * x
            else:
                dy, y = dy * (1 - x) - y, y * (1 - x)
        return np.asarray(dy / interp.h, dtype=float)
    delta = _TANGENT_STEP * h if h > 0 else 1e-8 * max(1.0, abs(t))
    return np.asarray((interp(t + delta) - interp(t - delta)) / (2 * delta), dtype=float)


def solution_tangent(sol: Any, t: float) -> FloatArray | None:
    """``dy/dt`` of a segment's dense output (an ``OdeSolution``) at ``t``."""
    if sol is None or not sol.t_min <= t <= sol.t_max:
        return None
    i = int(np.searchsorted(sol.ts, t, side="right")) - 1
    i = min(max(i, 0), len(sol.interpolants) - 1)
    return interpolant_tangent(sol.interpolants[i], t)


def integrate_flow(
    fun: Callable[[float, FloatArray], FloatArray],
    t0: float,
    y0: FloatArray,
    t_bound: float,
    *,
    method: str,
    events: Sequence[Any],
    rtol: float,
    atol: float,
    max_step: float,
    first_step: float | None = None,
    float_fun: bool = False,
    pool: SolverPool | None = None,
) -> FlowResult:
    """Integrate ``fun`` from ``(t0, y0)`` until ``t_bound`` or the first terminal event.

    ``events`` are callables ``g(t, y)`` with a ``direction`` attribute (as for
    ``solve_ivp``; all are terminal); one with a ``point_function()`` (a
    :class:`~hybrid_automata.events.SegmentEvent`) is called through the function it returns.
    Exceptions raised by ``fun`` or the events propagate.
    With ``float_fun`` (``fun`` returns a float array of ``y``'s shape), the explicit RK
    solvers' steps call ``fun`` itself, without SciPy's conversion and counting wrappers, and
    with a ``pool`` their solvers are restarted rather than constructed
    (:class:`~hybrid_automata.solver_restart.SolverPool`).
    """
    kwargs: dict[str, Any] = {"rtol": rtol, "atol": atol, "max_step": max_step}
    if first_step is not None:
        kwargs["first_step"] = first_step
    if float_fun and method in _EXPLICIT:
        if pool is not None:
            solver = pool.start(method, fun, t0, y0, t_bound, kwargs)
        else:
            solver = SOLVERS[method](fun, t0, y0, t_bound, **kwargs)
            solver.fun = fun  # the wrappers' work is done: float arrays, evaluations counted by fun
    else:
        solver = SOLVERS[method](fun, t0, y0, t_bound, **kwargs)
    directions = [float(getattr(ev, "direction", 0.0)) for ev in events]
    events = [ev.point_function() if hasattr(ev, "point_function") else ev for ev in events]
    g = [float(ev(t0, y0)) for ev in events]
    ts: list[float] = [t0]
    ys: list[FloatArray] = [np.asarray(y0, dtype=float)]
    interpolants: list[Any] = []
    status: int | None = None
    message = ""
    fired: list[int] = []
    idle = 0
    outer = _CONTEXT.interpolant  # a flow that itself simulates gets its own steps back
    try:
        while status is None:
            message = solver.step() or ""
            if solver.status == "finished":
                status = 0
            elif solver.status == "failed":
                status = -1
                break
            t_old, t, y = solver.t_old, solver.t, solver.y
            if t > t_old:
                idle = 0
            else:
                idle += 1
                if idle >= _MAX_IDLE_STEPS:
                    status = -1
                    message = f"{method} makes no progress at t={t:.12g} ({idle} zero-length steps)"
                    break
            interp = solver.dense_output()
            interpolants.append(interp)
            if len(events):
                _CONTEXT.interpolant = interp
                g_new = [float(ev(t, y)) for ev in events]
                active = _active(g, g_new, directions)
                if active:
                    t, fired = _earliest_root(events, active, g, directions, interp, t_old, t)
                    status = 1
                    y = point_evaluator(interp)(t)
                g = g_new
            if len(ts) > 1 and ts[-1] == t:
                interpolants.pop()
            else:
                ts.append(t)
                ys.append(y)
    finally:
        _CONTEXT.interpolant = outer
    if status == 0:
        message = "The solver successfully reached the end of the integration interval."
    elif status == 1:
        message = "A termination event occurred."
    t_arr = np.array(ts)
    sol = None
    if interpolants:
        sol = ode_solution(t_arr, interpolants, alt_segment=method in ("BDF", "LSODA"))
    return FlowResult(t_arr, np.array(ys).T, sol, -1 if status is None else status, message, fired)


def _active(g: list[float], g_new: list[float], directions: list[float]) -> list[int]:
    """Events whose function changed sign in their direction (``solve_ivp``'s rule, which
    counts a value of zero on either side)."""
    out = []
    for k, (a, b, d) in enumerate(zip(g, g_new, directions, strict=True)):
        up = a <= 0 <= b
        down = a >= 0 >= b
        if (up and d > 0) or (down and d < 0) or ((up or down) and d == 0):
            out.append(k)
    return out


def _earliest_root(
    events: Sequence[Any],
    active: list[int],
    g_old: list[float],
    directions: list[float],
    interp: Any,
    t_old: float,
    t: float,
) -> tuple[float, list[int]]:
    """The earliest root among the ``active`` events of a step, and the events whose roots
    lie at it or before it, in the order of their roots (ties in event order).

    The first active event's root is found on the whole step. An event that is its exact
    negative at every point that search evaluated (a guard ``x >= c`` and the invariant
    ``x <= c`` it shares a surface with) has the same root, bit for bit: Brent's iteration on
    ``-f`` evaluates the same points and returns the same root as on ``f`` (negation is exact
    and every step of the iteration commutes with it), so it is not searched again. Each
    further event is evaluated at the earliest root so far and root-found (on the shorter
    bracket) only when it has already changed sign there.
    """
    at = point_evaluator(interp)
    others = active[1:]
    trace: list[tuple[float, list[float]]] = []
    best = _root(events[active[0]], interp, t_old, t, [events[k] for k in others], trace if others else None)
    found: list[tuple[float, int]] = [(best, active[0])]
    for j, k in enumerate(others):
        if all(watched[j] == -value for value, watched in trace):
            found.append((best, k))  # the mirror image of the first search
            continue
        value = float(events[k](best, at(best)))
        if not _active([g_old[k]], [value], [directions[k]]):
            continue  # no sign change before the earliest root: this one is later
        root = _root(events[k], interp, t_old, best)
        found.append((root, k))
        best = min(best, root)
    found.sort(key=lambda rk: rk[0])  # stable: ties keep event order
    return best, [k for r, k in found if r <= best]


def _root(
    event: Any,
    interp: Any,
    t_old: float,
    t: float,
    watched: Sequence[Any] = (),
    trace: list[tuple[float, list[float]]] | None = None,
) -> float:
    """Brent's root of ``event`` on ``[t_old, t]`` over the step ``interp``; with ``trace``,
    ``(value, [w(t, y) for w in watched])`` at every point evaluated, in order."""
    at = point_evaluator(interp)

    def g(tt: float) -> float:
        y = at(tt)
        value = event(tt, y)
        if value != value:  # what brentq's own wrapper checks (its np.isnan costs a microsecond)
            raise ValueError(f"The function value at x={tt:f} is NaN; solver cannot continue.")
        if trace is not None:
            trace.append((value, [float(w(tt, y)) for w in watched]))
        return value

    if _BRENTQ is None:  # pragma: no cover - another SciPy layout
        return float(scipy.optimize.brentq(g, t_old, t, xtol=4 * _EPS, rtol=4 * _EPS))
    return float(_BRENTQ(g, t_old, t, 4 * _EPS, 4 * _EPS, _BRENTQ_MAXITER, (), False, True))


def _compiled_brentq() -> Callable[..., float] | None:
    """SciPy's compiled Brent iteration, the one ``scipy.optimize.brentq`` calls after
    checking its arguments and wrapping ``f`` (a per-call cost several times that of the
    iteration's own ten evaluations here), or ``None`` when this SciPy has none or it does
    not give ``brentq``'s root on a test function."""
    try:
        from scipy.optimize import _zeros

        def f(x: float) -> float:
            return x * x - 2.0

        fn: Callable[..., float] = _zeros._brentq
        ok = fn(f, 0.0, 2.0, 4 * _EPS, 4 * _EPS, _BRENTQ_MAXITER, (), False, True) == scipy.optimize.brentq(
            f, 0.0, 2.0, xtol=4 * _EPS, rtol=4 * _EPS
        )
    except Exception:  # pragma: no cover - another SciPy layout
        return None
    return fn if ok else None


#: ``scipy.optimize.brentq``'s default iteration limit.
_BRENTQ_MAXITER = 100

_BRENTQ = _compiled_brentq()


def point_evaluator(interp: Any) -> Callable[[float], FloatArray]:
    """``interp(t)`` at one time, without the generic array handling of SciPy's
    ``DenseOutput.__call__``: for RK23/RK45 the same operations in the same order (so the
    same bits), other interpolants as they are."""
    if type(interp).__name__ != "RkDenseOutput":
        return interp
    Q, h, t_old, y_old = interp.Q, interp.h, interp.t_old, interp.y_old
    k = Q.shape[1]
    dot = Q.dot
    # y = h Q p + y_old with p = [x, x^2, ...] by successive products (numpy's cumprod), as
    # SciPy computes it; the product by h in place is the same multiplication.
    if k == 4:  # RK45
        p = np.empty(4)  # the powers, written in place (dot reads them before the next call)

        def at4(t: float) -> FloatArray:
            x = (t - t_old) / h
            x2 = x * x
            x3 = x2 * x
            p[0], p[1], p[2], p[3] = x, x2, x3, x3 * x
            y: FloatArray = dot(p)
            y *= h
            y += y_old
            return y

        return at4
    if k == 3:  # RK23

        def at3(t: float) -> FloatArray:
            x = (t - t_old) / h
            x2 = x * x
            y: FloatArray = dot((x, x2, x2 * x))
            y *= h
            y += y_old
            return y

        return at3

    def at(t: float) -> FloatArray:
        x = (t - t_old) / h
        p = [x] * k
        for i in range(1, k):
            p[i] = p[i - 1] * x
        y: FloatArray = dot(p)
        y *= h
        y += y_old
        return y

    return at
