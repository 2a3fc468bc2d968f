"""Property tests over random parameters of the standard systems.

Tolerances: at a jump, ``state_before`` satisfies the fired guard and ``state_after`` the
target's invariant within ``JUMP_TOL`` (the default ``event_tol`` = 1e-9, plus rounding);
every dense-output sample satisfies the active location's invariant within ``DENSE_TOL``
(1e-7: interpolation error of the solver's dense output at rtol = 1e-8, atol = 1e-10).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from hybrid_automata.model import HybridAutomaton
from hybrid_automata.runtime import CompiledAutomaton
from hybrid_automata.simulate import SimulationOptions, simulate
from hybrid_automata.trajectory import Trajectory

from .examples import bouncing_ball, sin5x, thermostat, water_tanks

JUMP_TOL = SimulationOptions().event_tol + 1e-12
DENSE_TOL = 1e-7


def check_run(m: HybridAutomaton, tr: Trajectory) -> None:
    ca = CompiledAutomaton(m)
    for jp in tr.jumps:
        edge = m.edges[jp.edge]
        assert (edge.source, edge.target) == (jp.source, jp.target)
        before = m.state_vector(jp.state_before)
        after = m.state_vector(jp.state_after)
        assert ca.holds(jp.source, edge.guard, jp.t, before, tol=JUMP_TOL), (
            f"jump {jp.j} at t={jp.t}: guard {edge.guard_text()} fails at {jp.state_before}"
        )
        target = m.location(jp.target)
        assert ca.holds(jp.target, target.invariant, jp.t, after, tol=JUMP_TOL), (
            f"jump {jp.j} at t={jp.t}: invariant of {jp.target} fails at {jp.state_after}"
        )
    ts, _, ys, locs = tr.dense_points(per_segment=50)
    for t, y, loc in zip(ts, ys, locs, strict=True):
        inv = m.location(loc).invariant
        assert ca.holds(loc, inv, float(t), y, tol=DENSE_TOL), f"invariant of {loc} fails at t={t}: {y}"
    assert tr.termination.cause in ("t_end", "zeno")


@given(
    e=st.floats(0.3, 0.95),
    h0=st.floats(0.2, 5.0),
    g=st.floats(1.0, 20.0),
    v0=st.floats(-3.0, 3.0),
)
def test_bouncing_ball_properties(e: float, h0: float, g: float, v0: float) -> None:
    m = bouncing_ball(g=g, h0=h0, v0=v0, e=e)
    tr = simulate(m, t_end=8.0)
    check_run(m, tr)
    assert len(tr.jumps) >= 1
    for jp in tr.jumps:
        # Near the Zeno point v is rounding noise (~1e-16): allow JUMP_TOL.
        assert jp.state_after["v"] >= -JUMP_TOL and jp.state_after["x"] == jp.state_before["x"]


@given(
    low=st.floats(10.0, 20.0),
    gap=st.floats(0.5, 6.0),
    frac=st.floats(0.0, 1.0),
    a=st.floats(0.05, 0.5),
    margin=st.floats(1.0, 30.0),
)
def test_thermostat_properties(low: float, gap: float, frac: float, a: float, margin: float) -> None:
    high = low + gap
    x0 = low + frac * gap
    heat = a * (high + margin)  # the heater's equilibrium is above ``high``
    m = thermostat(low=low, high=high, x0=x0, a=a, heat=heat)
    tr = simulate(m, t_end=20.0)
    check_run(m, tr)
    for jp in tr.jumps:
        bound = high if jp.target == "off" else low
        assert abs(jp.state_before["x"] - bound) <= 1e-6


@given(
    v1=st.floats(0.3, 1.0),
    v2=st.floats(0.3, 1.0),
    ratio=st.floats(0.05, 0.95),
    x1=st.floats(0.2, 2.0),
    x2=st.floats(0.2, 2.0),
)
def test_water_tanks_properties(v1: float, v2: float, ratio: float, x1: float, x2: float) -> None:
    # The model is valid for max(v1, v2) < w < v1 + v2 (the filled tank gains water).
    lo = max(v1, v2)
    m = water_tanks(w=lo + ratio * (v1 + v2 - lo), v1=v1, v2=v2, x1=x1, x2=x2)
    tr = simulate(m, t_end=30.0)
    check_run(m, tr)
    total = np.array([sum(jp.state_after.values()) for jp in tr.jumps])
    assert np.all(np.diff(total) < 1e-12)  # w < v1 + v2: the water drains


@given(freq=st.floats(1.0, 12.0), x0=st.floats(0.0, 1.0))
def test_sin_crossings_properties(freq: float, x0: float) -> None:
    m = sin5x(x0=x0, freq=freq)
    tr = simulate(m, t_end=5.0, max_step=np.inf)
    check_run(m, tr)
    k0 = np.floor(freq * x0 / np.pi + 1e-9) + 1
    expected = [k * np.pi / freq - x0 for k in np.arange(k0, k0 + 200)]
    expected = [t for t in expected if 1e-9 < t <= 5.0]
    assert len(tr.jumps) == len(expected)
    np.testing.assert_allclose([jp.t for jp in tr.jumps], expected, atol=1e-7)
