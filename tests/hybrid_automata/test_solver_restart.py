"""Restarted solvers against constructed ones: the same steps to the bit, and construction
whenever the restart is not known to agree."""

from __future__ import annotations

import numpy as np
import pytest

from hybrid_automata import solver_restart
from hybrid_automata.solver_restart import SolverPool
from hybrid_automata.stepping import integrate_flow

METHODS = ["RK23", "RK45", "DOP853"]


def _oscillator(t: float, y: np.ndarray) -> np.ndarray:
    return np.array([y[1], -y[0] - 0.1 * y[1]])


def _crossing(t: float, y: np.ndarray) -> float:
    return float(y[0])


_crossing.direction = 0.0  # type: ignore[attr-defined]


def _segments(method: str, pool: SolverPool | None, first_step: float | None = None) -> list[object]:
    """Five segments from one zero of ``x`` to the next, each restarted from the last stop
    with the velocity halved (a jump), with and without a pool."""
    out: list[object] = []
    t, y = 0.0, np.array([1.0, 0.0])
    for _ in range(5):
        got = integrate_flow(
            _oscillator, t, y, t + 20.0, method=method, events=[_crossing], rtol=1e-9, atol=1e-11,
            max_step=0.4, first_step=first_step, float_fun=True, pool=pool,
        )
        out += [got.t.tolist(), got.y.tolist(), got.status, got.fired]
        t, y = float(got.t[-1]), got.y[:, -1] * np.array([1.0, -0.5])
        y[0] = 0.25 * np.sign(y[1])  # off the event's zero, so the next segment runs
    return out


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("first_step", [None, 1e-3])
def test_restarted_solvers_take_the_constructed_steps_to_the_bit(
    method: str, first_step: float | None
) -> None:
    pool = SolverPool()
    assert _segments(method, pool, first_step) == _segments(method, None, first_step)
    assert solver_restart._CHECKED[method] is True
    assert len(pool._templates) == 1  # one construction, four restarts


def test_a_restart_that_does_not_agree_is_never_used(monkeypatch: pytest.MonkeyPatch) -> None:
    """Another SciPy's initial-step rule (here: a wrong one) fails the check: every solver is
    then constructed, and the steps are SciPy's own."""
    monkeypatch.setattr(solver_restart, "_CHECKED", {})
    monkeypatch.setattr(solver_restart, "select_initial_step", lambda *args: 0.5)
    pool = SolverPool()
    assert _segments("RK45", pool) == _segments("RK45", None)
    assert solver_restart._CHECKED["RK45"] is False
    assert pool._templates == {}


def test_a_restart_rejects_what_construction_rejects() -> None:
    pool = SolverPool()
    kw = {"rtol": 1e-9, "atol": 1e-11, "max_step": 0.4, "first_step": 0.5}
    pool.start("RK45", _oscillator, 0.0, np.array([1.0, 0.0]), 10.0, kw)
    with pytest.raises(ValueError, match="exceeds bounds"):
        pool.start("RK45", _oscillator, 0.0, np.array([1.0, 0.0]), 0.1, kw)
    with pytest.raises(ValueError, match="finite"):
        pool.start("RK45", _oscillator, 0.0, np.array([np.nan, 0.0]), 10.0, kw)
