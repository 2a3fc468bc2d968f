"""The simulator against exact closed forms: impact and switch times of the example
models, many crossings in one step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.simulate import simulate

from .examples import (
    bouncing_ball,
    bouncing_ball_impacts,
    sin5x,
    thermostat,
    thermostat_switch_times,
    water_tanks,
    water_tanks_switch_times,
)

ZENO_TIME = 4.06371276887158  # 9 * t1 for the default ball


def test_bouncing_ball_impact_times_and_zeno() -> None:
    t1 = math.sqrt(2 * 1.0 / 9.81)
    assert 9 * t1 == pytest.approx(ZENO_TIME, abs=1e-13)
    tr = simulate(bouncing_ball(), t_end=10.0, rtol=1e-10, atol=1e-12)
    times = [jp.t for jp in tr.jumps]
    assert len(times) > 10
    expected = bouncing_ball_impacts(10)
    np.testing.assert_allclose(times[:10], expected, rtol=0, atol=1e-9)
    assert tr.termination.cause == "zeno"
    assert times[9] < tr.termination.t < ZENO_TIME
    assert tr.termination.location == "fall"
    assert "10 jumps within" in tr.termination.message
    # Default Zeno settings were used.
    assert tr.options["zeno_jumps"] == 10 and tr.options["zeno_window"] == 0.01
    # The reset flips v and keeps x (which is not assigned).
    for jp in tr.jumps[:10]:
        assert jp.state_after["x"] == jp.state_before["x"]
        assert jp.state_after["v"] == pytest.approx(-0.8 * jp.state_before["v"], rel=1e-15)
        assert jp.label == "bounce" and jp.source == jp.target == "fall"
    assert [jp.j for jp in tr.jumps] == list(range(1, len(tr.jumps) + 1))


def test_water_tanks_switch_times_and_zeno() -> None:
    tr = simulate(water_tanks(), t_end=10.0, rtol=1e-10, atol=1e-12)
    times = [jp.t for jp in tr.jumps]
    np.testing.assert_allclose(times[:5], [2.0, 5.0, 6.5, 7.25, 7.625], rtol=0, atol=1e-9)
    np.testing.assert_allclose(times[:12], water_tanks_switch_times(12), rtol=0, atol=1e-9)
    assert [jp.target for jp in tr.jumps[:4]] == ["q2", "q1", "q2", "q1"]
    assert tr.termination.cause == "zeno"
    assert tr.termination.t <= 8.0
    # No reset: the state is continuous across every jump.
    for jp in tr.jumps:
        assert jp.state_after == jp.state_before


def test_thermostat_switch_times_log_closed_form() -> None:
    tr = simulate(thermostat(), t_end=30.0, rtol=1e-10, atol=1e-12)
    times = [jp.t for jp in tr.jumps]
    assert len(times) >= 10
    np.testing.assert_allclose(times, thermostat_switch_times(len(times)), rtol=0, atol=1e-8)
    assert times[0] == pytest.approx(10 * math.log(30 / 28), abs=1e-8)
    assert [jp.target for jp in tr.jumps[:3]] == ["off", "on", "off"]
    assert tr.termination.cause == "t_end" and tr.termination.t == 30.0


@pytest.mark.parametrize("max_step", [None, math.inf], ids=["default", "unbounded"])
@pytest.mark.parametrize("x0", [0.0, 0.1])
def test_many_crossings_in_one_step(max_step: float | None, x0: float) -> None:
    t_end = 10.0
    tr = simulate(sin5x(x0=x0), t_end=t_end, max_step=max_step)
    times = np.array([jp.t for jp in tr.jumps])
    k = np.arange(1, 100)
    expected = k * math.pi / 5 - x0
    expected = expected[(expected > 1e-12) & (expected <= t_end)]
    assert len(times) == len(expected), "a crossing was missed or a spurious one found"
    np.testing.assert_allclose(times, expected, rtol=0, atol=1e-8)
    assert times[0] > 0.5, "spurious crossing at t0"
    targets = [jp.target for jp in tr.jumps]
    assert targets == ["neg", "pos"] * (len(targets) // 2) + ["neg"] * (len(targets) % 2)
    assert tr.termination.cause == "t_end"


def test_dense_scan_recovers_crossings_of_long_steps() -> None:
    tr = simulate(sin5x(), t_end=10.0, max_step=math.inf)
    assert tr.stats["missed_crossings_recovered"] > 0
    assert len(tr.jumps) == 15
