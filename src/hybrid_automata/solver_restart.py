"""Explicit Runge-Kutta solvers restarted instead of constructed, one per flow segment.

A run integrates many short segments with the same method and tolerances. Constructing a
SciPy ``OdeSolver`` validates its arguments and wraps ``fun`` twice each time, which costs
several times what a short segment's own steps cost. :class:`SolverPool` builds one solver
per configuration and, for each further segment, restarts a shallow copy of it: the state
that ``RungeKutta.__init__`` derives from ``(t0, y0, t_bound)`` is set anew (the first
derivative, the initial step by SciPy's own ``select_initial_step``, a fresh stage buffer),
the rest (validated tolerances, tableau, error exponent) is shared.

Only RK23, RK45 and DOP853 are restarted; their steps call ``solver.fun`` and nothing else,
so ``fun`` must return a float array of ``y0``'s shape (the wrappers' work). The first restart
of each method in a process is checked against a freshly constructed solver on a test
problem, attribute by attribute; on any difference (another SciPy version) that method is
always constructed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.integrate

from .model import FloatArray

__all__ = ["SolverPool"]

try:  # SciPy's initial-step rule, so that restarted and constructed solvers agree to the bit
    from scipy.integrate._ivp.common import select_initial_step, validate_first_step
except ImportError:  # pragma: no cover - another SciPy layout: construct every solver
    select_initial_step = validate_first_step = None

_RESTARTABLE: dict[str, type[scipy.integrate.OdeSolver]] = {
    "RK23": scipy.integrate.RK23,
    "RK45": scipy.integrate.RK45,
    "DOP853": scipy.integrate.DOP853,
}

#: Methods whose restart was checked against construction in this process (True: agrees).
_CHECKED: dict[str, bool] = {}

#: Attributes that hold SciPy's wrappers of the first segment's ``fun`` (never called: the
#: restarted solver's steps call ``solver.fun``), SciPy's count of the wrappers' calls (the
#: caller's ``fun`` counts its own), and the uninitialised stage buffers.
_NOT_COMPARED = frozenset({"_fun", "fun_single", "fun_vectorized", "fun", "nfev", "K", "K_extended"})

Fun = Callable[[float, FloatArray], FloatArray]


class SolverPool:
    """Solvers of one run, by configuration: ``start(...)`` returns a solver ready to step
    from ``(t0, y0)`` towards ``t_bound``, as ``SOLVERS[method](fun, t0, y0, t_bound,
    rtol=..., atol=..., max_step=..., first_step=...)`` would with ``solver.fun = fun``."""

    def __init__(self) -> None:
        self._templates: dict[tuple[Any, ...], scipy.integrate.OdeSolver] = {}

    def start(
        self, method: str, fun: Fun, t0: float, y0: FloatArray, t_bound: float, kwargs: dict[str, Any]
    ) -> scipy.integrate.OdeSolver:
        """A solver of ``method`` (RK23, RK45 or DOP853) with ``solver.fun = fun``."""
        cls = _RESTARTABLE[method]
        key = (method, kwargs["rtol"], kwargs["atol"], kwargs["max_step"], "first_step" in kwargs, len(y0))
        template = self._templates.get(key)
        if template is not None:
            return _restart(template, fun, t0, y0, t_bound, kwargs.get("first_step"))
        solver = cls(fun, t0, y0, t_bound, **kwargs)
        solver.fun = fun
        if method not in _CHECKED:
            _CHECKED[method] = select_initial_step is not None and _agrees(cls, len(y0), kwargs)
        if _CHECKED[method]:
            self._templates[key] = solver
        return solver


def _restart(
    template: scipy.integrate.OdeSolver,
    fun: Fun,
    t0: float,
    y0: FloatArray,
    t_bound: float,
    first_step: float | None,
) -> scipy.integrate.OdeSolver:
    """``RungeKutta.__init__``'s per-start state on a shallow copy of ``template``."""
    y = np.asarray(y0, dtype=float)
    if y.ndim != 1:
        raise ValueError("`y0` must be 1-dimensional.")
    if not math.isfinite(y.dot(y)) and not np.isfinite(y).all():  # dot: cheap, may overflow
        raise ValueError("All components of the initial state `y0` must be finite.")
    s = object.__new__(type(template))  # copy.copy's result, without its reduce protocol
    s.__dict__.update(template.__dict__)
    s.t_old = None
    s.t = t0
    s.y = y
    s.t_bound = t_bound
    s.direction = np.sign(t_bound - t0) if t_bound != t0 else 1
    s.status = "running"
    s.nfev = s.njev = s.nlu = 0
    s.fun = fun
    s.y_old = None
    s.f = fun(t0, y)
    if first_step is None:
        s.h_abs = select_initial_step(
            fun, t0, y, t_bound, s.max_step, s.f, s.direction, s.error_estimator_order, s.rtol, s.atol
        )
    else:
        s.h_abs = validate_first_step(first_step, t0, t_bound)
    if hasattr(template, "K_extended"):  # DOP853: the stages are a view of the extended buffer
        s.K_extended = np.empty_like(template.K_extended)
        s.K = s.K_extended[: s.n_stages + 1]
    else:
        s.K = np.empty_like(template.K)
    s.h_previous = None
    return s


def _agrees(cls: type[scipy.integrate.OdeSolver], n: int, kwargs: dict[str, Any]) -> bool:
    """Whether a restart of a solver of ``cls`` from its own start has the same attributes
    (names, types and values; the stage buffers by shape) as the solver itself, on a test
    problem ``y' = -y`` with ``n`` variables (the run's own flow is not called: its
    evaluations are counted)."""

    def decay(t: float, y: FloatArray) -> FloatArray:
        return -y

    y0 = np.linspace(1.0, 2.0, n)
    try:
        built = cls(decay, 0.0, y0, 10.0, **kwargs)
        built.fun = decay
        again = _restart(built, decay, 0.0, y0, 10.0, kwargs.get("first_step"))
    except Exception:  # another SciPy's internals: construct every solver
        return False
    a, b = vars(built), vars(again)
    if a.keys() != b.keys():
        return False
    for name, value in a.items():
        other = b[name]
        if name in ("K", "K_extended"):
            if value.shape != other.shape or value.dtype != other.dtype:
                return False
            continue
        if name in _NOT_COMPARED:
            continue
        if type(value) is not type(other):
            return False
        if isinstance(value, np.ndarray):
            if value.dtype != other.dtype or not np.array_equal(value, other):
                return False
        elif not (value == other or (value is None and other is None)):
            return False
    return True
