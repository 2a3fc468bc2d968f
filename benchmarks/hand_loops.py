"""The benchmarks' plain baselines: minimal hand-written ``scipy.integrate.solve_ivp`` loops
(one terminal event, a hand-coded reset, restart) of the bouncing ball, the thermostat and
the N-chain, with the method, tolerances, end time and step bound of the project's options
(``max_step`` defaults to ``(t_end - t0) / 100``, as in the simulator). Each ``hand_*``
returns ``run(n_jumps)``, which stops after that many jumps or at ``t_end`` and counts its
right-hand-side calls."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.integrate

from hybrid_automata.simulate import SimulationOptions

__all__ = ["HandRun", "chain_rhs", "hand_ball", "hand_chain", "hand_thermostat"]


@dataclass
class HandRun:
    jump_times: list[float]
    rhs_evaluations: int


def _max_step(opt: SimulationOptions) -> float:
    return opt.max_step if opt.max_step is not None else (opt.t_end - opt.t0) / 100


def _solve(
    rhs: Callable[[float, np.ndarray], np.ndarray],
    t: float,
    y: np.ndarray,
    opt: SimulationOptions,
    event: Callable[[float, np.ndarray], float],
) -> Any:
    """One ``solve_ivp`` call from ``(t, y)`` to ``t_end`` with the options' method,
    tolerances and step bound, stopping at ``event``."""
    return scipy.integrate.solve_ivp(rhs, (t, opt.t_end), y, method=opt.method, rtol=opt.rtol, atol=opt.atol,
                                     max_step=_max_step(opt), events=event)


def _event(
    fn: Callable[[float, np.ndarray], float], direction: float
) -> Callable[[float, np.ndarray], float]:
    fn.terminal = True  # type: ignore[attr-defined]
    fn.direction = direction  # type: ignore[attr-defined]
    return fn


def hand_ball(opt: SimulationOptions, g: float, e: float, x0: float, v0: float) -> Callable[[int], HandRun]:
    def run(n_jumps: int) -> HandRun:
        count = 0

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            nonlocal count
            count += 1
            return np.array([y[1], -g])

        floor = _event(lambda t, y: y[0], -1.0)
        t, y, jumps = opt.t0, np.array([x0, v0]), []
        while len(jumps) < n_jumps and t < opt.t_end:
            sol = _solve(rhs, t, y, opt, floor)
            if sol.status != 1:
                break
            t, y = float(sol.t_events[0][0]), sol.y_events[0][0].copy()
            y[1] = -e * y[1]
            jumps.append(t)
        return HandRun(jumps, count)

    return run


def hand_thermostat(
    opt: SimulationOptions, heat: float, k: float, low: float, high: float, x0: float
) -> Callable[[int], HandRun]:
    def run(n_jumps: int) -> HandRun:
        count = 0

        def on(t: float, y: np.ndarray) -> np.ndarray:
            nonlocal count
            count += 1
            return heat - k * y

        def off(t: float, y: np.ndarray) -> np.ndarray:
            nonlocal count
            count += 1
            return -k * y

        too_hot = _event(lambda t, y: y[0] - high, 1.0)
        too_cold = _event(lambda t, y: y[0] - low, -1.0)
        t, y, heating, jumps = opt.t0, np.array([x0]), True, []
        while len(jumps) < n_jumps and t < opt.t_end:
            sol = _solve(on if heating else off, t, y, opt, too_hot if heating else too_cold)
            if sol.status != 1:
                break
            t, y, heating = float(sol.t_events[0][0]), sol.y_events[0][0].copy(), not heating
            jumps.append(t)
        return HandRun(jumps, count)

    return run


def hand_chain(opt: SimulationOptions, n: int) -> Callable[[int], HandRun]:
    def run(n_jumps: int) -> HandRun:
        count = 0

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            nonlocal count
            count += 1
            return chain_rhs(t, y)

        full = _event(lambda t, y: y[-1] - 0.5, 1.0)
        t, y, jumps = opt.t0, np.zeros(n), []
        while len(jumps) < n_jumps and t < opt.t_end:
            sol = _solve(rhs, t, y, opt, full)
            if sol.status != 1:
                break
            t, y = float(sol.t_events[0][0]), sol.y_events[0][0].copy()
            y[-1] = 0.0
            jumps.append(t)
        return HandRun(jumps, count)

    return run


def chain_rhs(t: float, y: np.ndarray) -> np.ndarray:
    dy = np.empty_like(y)
    dy[:-1] = y[1:] - y[:-1]
    dy[-1] = 1.0 - y[-1]
    return dy
