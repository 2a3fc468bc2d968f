"""The fixed-step Euler method: switch times, overshooting guards, blocking and t_end."""

from __future__ import annotations

import numpy as np
import pytest

from hybrid_automata.simulate import simulate

from .examples import blocking, bouncing_ball, bouncing_ball_impacts, thermostat, thermostat_switch_times
from .small_automata import L, one_var


def test_euler_thermostat_close_to_closed_form() -> None:
    tr = simulate(thermostat(), t_end=10.0, method="Euler", euler_dt=0.01)
    times = [jp.t for jp in tr.jumps]
    exact = thermostat_switch_times(len(times))
    assert len(times) == 6 and thermostat_switch_times(7)[5:] == [
        pytest.approx(9.3807, abs=1e-4),
        pytest.approx(10.716, abs=1e-3),
    ]
    # Guards are checked once per step: each switch lags by at most one step per switch.
    for k, (a, b) in enumerate(zip(times, exact, strict=True)):
        assert 0 <= a - b <= 0.011 * (k + 1)
    assert tr.termination.cause == "t_end" and tr.termination.t == 10.0
    ts = tr.segments[0].ts
    assert np.allclose(np.diff(ts), 0.01)
    assert tr.segments[0].dense is None


def test_euler_ball_bounces_despite_overshoot() -> None:
    tr = simulate(bouncing_ball(), t_end=2.0, method="Euler", euler_dt=1e-3)
    times = [jp.t for jp in tr.jumps]
    assert tr.termination.cause == "t_end"
    np.testing.assert_allclose(times[:3], bouncing_ball_impacts(3), atol=0.01)


def test_euler_blocks_and_reaches_t_end_exactly() -> None:
    tr = simulate(blocking(), t_end=3.0, method="Euler")
    assert tr.termination.cause == "blocked"
    assert tr.termination.t == pytest.approx(1.5, abs=2e-3 + 1e-12)
    m = one_var("e", (L("a", {"x": "1"}),), ())
    tr = simulate(m, t_end=1.0, method="Euler", euler_dt=0.1)  # 0.1 is inexact in binary
    assert tr.termination.cause == "t_end" and tr.termination.t == 1.0
    assert tr.final_state["x"] == pytest.approx(1.0, abs=1e-12)
