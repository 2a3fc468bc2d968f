"""Fixed-step explicit Euler (``method="Euler"``): the published simulations' integrator,
kept for comparison. Guards and the invariant are checked once at the end of each step, with
no crossing localisation (docs/semantics.md, "The Euler option")."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .boundary import BoundaryError, PointView
from .discrete import DiscretePhase, RunStop
from .expressions import Atom, evaluate_condition
from .model import FloatArray
from .options import SimulationOptions
from .runtime import CompiledLocation

__all__ = ["euler_segment"]


def euler_segment(
    loc: CompiledLocation,
    t: float,
    y: FloatArray,
    opt: SimulationOptions,
    rhs: Callable[[CompiledLocation, float, FloatArray], FloatArray],
    discrete: DiscretePhase,
) -> tuple[float, FloatArray, FloatArray, FloatArray]:
    """Euler steps of ``opt.euler_dt`` from ``(t, y)`` until a guard holds or the invariant
    fails at a step's end, or ``t_end``. Returns the end point and every step's ``(ts, ys)``
    (also when a :class:`RunStop` ends the run: then it carries the points in ``.points``)."""
    dt = opt.euler_dt
    t_end = opt.t_end
    ts = [t]
    ys = [y.copy()]
    try:
        while t < t_end - 1e-12 * max(1.0, abs(t_end)):
            h = min(dt, t_end - t)
            y = y + h * rhs(loc, t, y)
            t = t + h
            if t_end - t <= 1e-12 * max(1.0, abs(t_end)):
                t = float(t_end)  # no sliver step (and no endless loop) from rounding of t
            ts.append(t)
            ys.append(y.copy())
            if not np.all(np.isfinite(y)):
                raise RunStop("non_finite", t, f"location {loc.name!r}: state not finite at t={t:.12g}")
            view = discrete.view(loc, t, y)

            def holds(a: Atom, v: PointView = view) -> bool:
                return a.holds(v.value(a))

            if any(evaluate_condition(e.guard, holds) for _, e in loc.edges):
                break
            if not evaluate_condition(loc.invariant, holds):
                break
    except BoundaryError as exc:
        stop = RunStop("non_finite", t, str(exc))
        stop.points = (np.array(ts), np.array(ys))
        raise stop from None
    except RunStop as stop:
        stop.points = (np.array(ts), np.array(ys))
        raise
    return t, y, np.array(ts), np.array(ys)
