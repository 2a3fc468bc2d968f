"""The simulator against exact closed forms, and its termination causes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.errors import HybridAutomatonError, InvalidOptionError
from hybrid_automata.expressions import parse_condition, parse_expression
from hybrid_automata.model import (
    CallableFlow,
    HybridAutomaton,
    ImplicitAlgebraic,
    Input,
    Location,
    Signal,
    edge_from_text,
    location_from_text,
)
from hybrid_automata.simulate import SimulationOptions, simulate
from hybrid_automata.trajectory import CAUSES

from .examples import (
    blocking,
    bouncing_ball,
    bouncing_ball_impacts,
    sin5x,
    thermostat,
    thermostat_switch_times,
    water_tanks,
    water_tanks_switch_times,
)

L = location_from_text
E = edge_from_text
ZENO_TIME = 4.06371276887158  # 9 * t1 for the default ball


def one_var(
    name: str, locations: tuple[Location, ...], edges: tuple, x0: float = 0.0, **kw: object
) -> HybridAutomaton:  # type: ignore[type-arg]
    return HybridAutomaton(name, ("x",), locations, edges, locations[0].name, {"x": x0}, **kw)  # type: ignore[arg-type]


# -- closed forms ---------------------------------------------------------------------------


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


def test_blocking_at_the_exact_boundary_time() -> None:
    tr = simulate(blocking(x0=0.25, rate=2.0, limit=1.5), t_end=10.0)
    assert tr.termination.cause == "blocked"
    assert tr.termination.t == pytest.approx(0.625, abs=1e-12)
    assert tr.termination.location == "a"
    assert "x <= limit" in tr.termination.message and "no outgoing edge is enabled" in tr.termination.message
    assert tr.jumps == []
    assert tr.final_state["x"] == pytest.approx(1.5, abs=1e-12)


def test_blocked_at_start() -> None:
    tr = simulate(blocking(x0=1.5, rate=1.0, limit=1.5), t_end=1.0)
    assert tr.termination.cause == "blocked" and tr.termination.t == 0.0


def test_resets_keep_unassigned_variables_and_read_the_old_state() -> None:
    m = HybridAutomaton(
        "swap",
        ("x", "y", "z"),
        (L("a", {"x": "1", "y": "0", "z": "2"}), L("b", {"x": "0", "y": "0", "z": "0"})),
        (E("a", "b", None, "x >= 1", {"x": "y", "y": "x"}),),
        "a",
        {"x": 0.0, "y": 5.0, "z": 0.0},
    )
    tr = simulate(m, t_end=2.0, rtol=1e-10, atol=1e-12)
    (jp,) = tr.jumps
    assert jp.state_after["x"] == 5.0
    assert jp.state_after["y"] == pytest.approx(1.0, abs=1e-12)
    assert jp.state_after["z"] == jp.state_before["z"] == pytest.approx(2.0, abs=1e-10)


def test_no_refire_on_the_boundary_after_a_jump() -> None:
    # After a -> b at x = 1 the guard x >= 1 of b -> a is on its boundary but x decreases.
    m = one_var(
        "refire",
        (L("a", {"x": "1"}), L("b", {"x": "-1"})),
        (E("a", "b", None, "x >= 1"), E("b", "a", None, "x >= 1")),
    )
    tr = simulate(m, t_end=3.0)
    assert [(jp.source, jp.target) for jp in tr.jumps] == [("a", "b")]
    assert tr.termination.cause == "t_end"
    assert tr.final_state["x"] == pytest.approx(-1.0, abs=1e-9)


def test_boundary_guard_that_genuinely_holds_fires_at_once() -> None:
    # Same, but in b the flow moves x up: the guard genuinely holds: a zero-time cycle (zeno).
    m = one_var(
        "cycle",
        (L("a", {"x": "1"}), L("b", {"x": "1"})),
        (E("a", "b", None, "x >= 1"), E("b", "a", None, "x >= 1")),
    )
    tr = simulate(m, t_end=3.0)
    assert tr.termination.cause == "zeno"
    assert tr.termination.t == pytest.approx(1.0, abs=1e-9)
    assert len(tr.jumps) == 10 and all(jp.t == tr.jumps[0].t for jp in tr.jumps)


def test_closed_guard_on_its_boundary_at_t0_fires_even_when_moving_away() -> None:
    # Non-strict atoms are closed: x >= 0 holds at x = 0 whatever the flow does next.
    m = one_var("t0", (L("a", {"x": "-1"}), L("b", {"x": "0"})), (E("a", "b", None, "x >= 0"),))
    tr = simulate(m, t_end=1.0)
    assert [(jp.t, jp.target) for jp in tr.jumps] == [(0.0, "b")]


def test_strict_guard_on_its_boundary_at_t0_moving_away_does_not_fire() -> None:
    # Strict atoms hold when they hold just after: x > 0 at x = 0 with x decreasing does not.
    m = one_var("t0", (L("a", {"x": "-1"}), L("b", {"x": "0"})), (E("a", "b", None, "x > 0"),))
    tr = simulate(m, t_end=1.0)
    assert tr.jumps == [] and tr.termination.cause == "t_end"


def test_strict_guard_fires_when_it_comes_back() -> None:
    # x starts on the boundary of x < 0 moving to the false side, then returns: the guard
    # fires at the return crossing (t = 2), not at t0.
    m = one_var("rearm", (L("a", {"x": "1 - t"}), L("b", {"x": "0"})), (E("a", "b", None, "x < 0"),))
    tr = simulate(m, t_end=5.0, rtol=1e-10, atol=1e-12)
    (jp,) = tr.jumps
    assert jp.t == pytest.approx(2.0, abs=1e-9)


def test_priorities_smallest_first_then_declaration_order() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}), L("c", {"x": "0"}), L("d", {"x": "0"}))
    m = one_var(
        "prio",
        locs,
        (
            E("a", "b", None, "x >= 1", priority=2),
            E("a", "c", None, "x >= 1", priority=1),
            E("a", "d", None, "x >= 1", priority=1),
        ),
    )
    tr = simulate(m, t_end=3.0)
    assert [(jp.t, jp.target, jp.edge) for jp in tr.jumps] == [(pytest.approx(1.0, abs=1e-9), "c", 1)]
    m2 = one_var(
        "tie",
        locs,
        (E("a", "d", None, "x >= 1"), E("a", "c", None, "x >= 1"), E("a", "b", None, "x >= 1")),
    )
    assert [jp.target for jp in simulate(m2, t_end=3.0).jumps] == ["d"]


def test_earlier_event_wins_over_priority() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}), L("c", {"x": "0"}))
    m = one_var(
        "urgent", locs, (E("a", "b", None, "x >= 2", priority=0), E("a", "c", None, "x >= 1", priority=9))
    )
    tr = simulate(m, t_end=3.0)
    assert [jp.target for jp in tr.jumps] == ["c"]
    assert tr.jumps[0].t == pytest.approx(1.0, abs=1e-9)


def test_conjunction_fires_only_when_every_atom_holds() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}))
    # x >= 1 crosses at t = 1 while t >= 2 is false: no jump; it fires when t >= 2 becomes true.
    tr = simulate(one_var("and", locs, (E("a", "b", None, "x >= 1 and t >= 2"),)), t_end=5.0)
    assert [jp.t for jp in tr.jumps] == [pytest.approx(2.0, abs=1e-9)]
    # The second atom becomes true while the first has turned false again: wait for the
    # first to come back (sin(x) >= 0.5 again at x = pi/6 + 2 pi).
    tr = simulate(
        one_var("and2", locs, (E("a", "b", None, "sin(x) >= 0.5 and t >= 3"),)),
        t_end=10.0,
        rtol=1e-10,
        atol=1e-12,
    )
    assert [jp.t for jp in tr.jumps] == [pytest.approx(math.pi / 6 + 2 * math.pi, abs=1e-8)]
    guard = parse_condition("sin(x) >= 0.5 and t >= 3")
    assert len(guard.children) == 2  # type: ignore[union-attr]


def test_disjunction_fires_on_the_first_atom() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}))
    tr = simulate(one_var("or", locs, (E("a", "b", None, "x >= 3 or x <= -1 or t >= 2.5"),)), t_end=5.0)
    assert [jp.t for jp in tr.jumps] == [pytest.approx(2.5, abs=1e-9)]
    tr = simulate(one_var("or2", locs, (E("a", "b", None, "t >= 2.5 or x >= 1.25"),)), t_end=5.0)
    assert [jp.t for jp in tr.jumps] == [pytest.approx(1.25, abs=1e-9)]


def test_equality_guard() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}))
    tr = simulate(one_var("eq", locs, (E("a", "b", None, "x == 1.5"),)), t_end=5.0)
    assert [jp.t for jp in tr.jumps] == [pytest.approx(1.5, abs=1e-9)]


# -- termination causes -------------------------------------------------------------------


def test_t_end() -> None:
    m = one_var("decay", (L("a", {"x": "-x"}),), (), x0=1.0)
    tr = simulate(m, t_end=2.0, rtol=1e-10, atol=1e-12)
    assert tr.termination.cause == "t_end" and tr.termination.t == 2.0
    assert tr.termination.location == "a" and tr.termination.message == "reached t_end=2"
    assert tr.final_state["x"] == pytest.approx(math.exp(-2.0), rel=1e-8)


def test_max_jumps() -> None:
    m = one_var("saw", (L("a", {"x": "1"}),), (E("a", "a", None, "x >= 1", {"x": "0"}),))
    tr = simulate(m, t_end=50.0, max_jumps=5)
    assert len(tr.jumps) == 5
    assert tr.termination.cause == "max_jumps"
    assert tr.termination.t == pytest.approx(6.0, abs=1e-8)
    assert tr.termination.location == "a" and tr.termination.message == "reached max_jumps=5"


def test_zeno_window_and_count_are_configurable() -> None:
    tr = simulate(bouncing_ball(), t_end=10.0, zeno_jumps=3, zeno_window=1.0)
    times = [jp.t for jp in tr.jumps]
    # Impacts 0.45, 1.17, 1.75, 2.21, 2.58: the first three within 1.0 are jumps 3..5.
    assert tr.termination.cause == "zeno" and len(times) == 5
    assert times[4] - times[2] <= 1.0 < times[3] - times[1]
    tr = simulate(bouncing_ball(), t_end=10.0, zeno_jumps=50, zeno_window=1e-6, max_jumps=20)
    assert tr.termination.cause == "max_jumps"


@pytest.mark.parametrize(("flow", "x0", "t_blow"), [("x**2", 1.0, 1.0), ("1/(1-t)", 0.0, 1.0)])
def test_non_finite_blow_up(flow: str, x0: float, t_blow: float) -> None:
    tr = simulate(one_var("blow", (L("a", {"x": flow}),), (), x0=x0), t_end=5.0)
    assert tr.termination.cause == "non_finite"
    assert tr.termination.t == pytest.approx(t_blow, abs=1e-6)
    assert tr.termination.location == "a"
    assert "location 'a'" in tr.termination.message and "infinity" in tr.termination.message


def test_non_finite_reset() -> None:
    m = HybridAutomaton(
        "r",
        ("x", "y"),
        (L("a", {"x": "1", "y": "0"}),),
        (E("a", "a", None, "x >= 1", {"y": "1e308 * (x + 10)"}),),
        "a",
        {"x": 0.0, "y": 0.0},
    )
    tr = simulate(m, t_end=2.0)
    assert tr.termination.cause == "non_finite"
    assert tr.termination.t == pytest.approx(1.0, abs=1e-9)
    assert "edge 0 (a -> a): reset gave a non-finite state" in tr.termination.message


def test_solver_failure_callable_flow_raises() -> None:
    def flow(t: float, y: np.ndarray) -> np.ndarray:
        if t > 1.0:
            raise HybridAutomatonError("the plug-in cannot continue")
        return np.array([1.0])

    m = one_var("cf", (Location("a", CallableFlow(flow)),), ())
    tr = simulate(m, t_end=2.0)
    assert tr.termination.cause == "solver_failure"
    assert 1.0 < tr.termination.t <= 1.1
    assert type(tr.termination.t) is float
    assert tr.termination.location == "a"
    assert tr.termination.message == "location 'a': the plug-in cannot continue"


def test_solver_failure_implicit_equation_without_solution() -> None:
    # 0 = z**2 + 1 - x has a real root only while x >= 1: x = 2 - t loses it at t = 1.
    imp = ImplicitAlgebraic(("z",), (parse_expression("z**2 + 1 - x"),), (1.0,))
    loc = Location("a", {"x": parse_expression("-1"), "y": parse_expression("z")}, implicit=imp)
    m = HybridAutomaton("imp", ("x", "y"), (loc,), (), "a", {"x": 2.0, "y": 0.0})
    tr = simulate(m, t_end=3.0)
    assert tr.termination.cause == "solver_failure"
    # The failing evaluation is inside the first solver step past t = 1 (max_step 0.03).
    assert 1.0 < tr.termination.t <= 1.03
    assert tr.termination.location == "a"
    assert tr.termination.message.startswith(
        "location 'a': implicit algebraic equations for z have no solution at t="
    )


def test_every_cause_is_listed() -> None:
    assert set(CAUSES) == {
        "t_end",
        "zeno",
        "blocked",
        "max_jumps",
        "solver_failure",
        "non_finite",
        "memory_limit",
    }


# -- activities beyond ODEs ---------------------------------------------------------------


def test_explicit_algebraic_variables_in_order() -> None:
    loc = Location(
        "a",
        {"x": parse_expression("1"), "y": parse_expression("w")},
        algebraic={"z": parse_expression("2*x"), "w": parse_expression("z + 1")},
    )
    m = HybridAutomaton(
        "alg",
        ("x", "y"),
        (loc, L("b", {"x": "0", "y": "0"})),
        (E("a", "b", None, "w >= 3"),),
        "a",
        {"x": 0.0, "y": 0.0},
    )
    tr = simulate(m, t_end=2.0, rtol=1e-10, atol=1e-12)
    # w = 2t + 1 >= 3 at t = 1; y = t^2 + t there.
    (jp,) = tr.jumps
    assert jp.t == pytest.approx(1.0, abs=1e-9)
    assert jp.state_before["y"] == pytest.approx(2.0, abs=1e-9)


def test_implicit_algebraic_equation_closed_form() -> None:
    # x = t, y' = z with 0 = z^3 + z - x; y(T) = 3 Z^4/4 + Z^2/2 where Z^3 + Z = T.
    imp = ImplicitAlgebraic(("z",), (parse_expression("z**3 + z - x"),), (0.0,))
    loc = Location("a", {"x": parse_expression("1"), "y": parse_expression("z")}, implicit=imp)
    m = HybridAutomaton(
        "imp",
        ("x", "y"),
        (loc, L("b", {"x": "0", "y": "0"})),
        (E("a", "b", None, "z >= 0.5"),),
        "a",
        {"x": 0.0, "y": 0.0},
    )
    tr = simulate(m, t_end=2.0, rtol=1e-10, atol=1e-12)
    (jp,) = tr.jumps
    assert jp.t == pytest.approx(0.625, abs=1e-9)  # 0.5**3 + 0.5
    assert jp.state_before["y"] == pytest.approx(3 * 0.5**4 / 4 + 0.5**2 / 2, abs=1e-9)
    m2 = HybridAutomaton("imp2", ("x", "y"), (loc,), (), "a", {"x": 0.0, "y": 0.0})
    tr2 = simulate(m2, t_end=2.0, rtol=1e-10, atol=1e-12)
    assert tr2.final_state["y"] == pytest.approx(0.75 + 0.5, abs=1e-8)  # Z = 1


def test_callable_flow_and_signal_in_a_guard() -> None:
    energy = Signal("energy", lambda t, y, loc: float(y[0] ** 2), "x squared", "J")
    m = HybridAutomaton(
        "sig",
        ("x",),
        (Location("a", CallableFlow(lambda t, y: np.array([1.0]))), L("b", {"x": "0"})),
        (E("a", "b", None, "energy >= 2"),),
        "a",
        {"x": 0.0},
        signals=(energy,),
    )
    tr = simulate(m, t_end=3.0, rtol=1e-10, atol=1e-12)
    (jp,) = tr.jumps
    assert jp.t == pytest.approx(math.sqrt(2), abs=1e-9)
    assert tr.final_location == "b"


def test_inputs_as_expression_and_callable() -> None:
    m = HybridAutomaton(
        "inp",
        ("x", "y"),
        (L("a", {"x": "w", "y": "u"}),),
        (),
        "a",
        {"x": 0.0, "y": 0.0},
        inputs=(Input("w", parse_expression("2*t")), Input("u", lambda t: math.cos(t))),
    )
    tr = simulate(m, t_end=1.0, rtol=1e-10, atol=1e-12)
    assert tr.final_state["x"] == pytest.approx(1.0, abs=1e-9)
    assert tr.final_state["y"] == pytest.approx(math.sin(1.0), abs=1e-9)


def test_location_max_step_is_honoured() -> None:
    m = one_var("ms", (L("a", {"x": "1"}, max_step=0.01),), ())
    tr = simulate(m, t_end=1.0)
    assert np.max(np.diff(tr.segments[0].ts)) <= 0.01 + 1e-15


def test_default_max_step_is_a_hundredth_of_the_span() -> None:
    m = one_var("ms", (L("a", {"x": "1"}),), ())
    tr = simulate(m, t_end=3.0, t0=1.0)
    assert np.max(np.diff(tr.segments[0].ts)) <= 0.02 + 1e-15
    assert len(tr.segments[0].ts) >= 101


# -- Euler -----------------------------------------------------------------------------------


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


# -- options ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"t_end": -1.0}, "t_end must be finite and >= t0=0"),
        ({"t_end": math.inf}, "t_end must be finite"),
        (
            {"method": "Heun"},
            "unknown method 'Heun'; known methods: RK45, RK23, DOP853, Radau, BDF, LSODA, Euler",
        ),
        ({"rtol": 0.0}, "rtol must be a positive number, got 0.0"),
        ({"max_step": -1.0}, "max_step must be positive, got -1.0"),
        ({"zeno_jumps": 0}, "zeno_jumps must be a positive integer, got 0"),
        ({"max_jumps": 2.5}, "max_jumps must be a positive integer, got 2.5"),
    ],
)
def test_invalid_options(kw: dict[str, object], match: str) -> None:
    with pytest.raises(InvalidOptionError) as info:
        SimulationOptions(**kw)  # type: ignore[arg-type]
    assert match in str(info.value)


def test_overrides_and_options_dict() -> None:
    opt = SimulationOptions(t_end=2.0)
    tr = simulate(one_var("d", (L("a", {"x": "-x"}),), (), x0=1.0), opt, rtol=1e-9, max_step=math.inf)
    assert tr.options["t_end"] == 2.0 and tr.options["rtol"] == 1e-9 and tr.options["max_step"] == "inf"


def test_progress_callback() -> None:
    seen: list[float] = []
    simulate(water_tanks(), t_end=4.0, progress=seen.append)
    assert seen and seen == sorted(seen) and seen[-1] == 4.0


# -- breakpoints ----------------------------------------------------------------------------


def _kinked(breakpoints):  # x' = |t - 1|: the flow has a kink at t = 1
    from hybrid_automata.model import HybridAutomaton, location_from_text

    loc = location_from_text("a", {"x": "abs(t - 1)"})
    return HybridAutomaton("kink", ("x",), (loc,), (), "a", {"x": 0.0}, breakpoints=breakpoints)


def test_breakpoints_stop_the_integrator_without_a_jump():
    from hybrid_automata.simulate import simulate

    run = simulate(_kinked((1.0,)), t_end=2.0, rtol=1e-12, atol=1e-14)
    assert run.jumps == []
    assert 1.0 in set(run.segments[0].ts.tolist())
    assert abs(run.final_state["x"] - 1.0) < 1e-12  # ∫0^2 |t-1| dt = 1


def test_callable_breakpoints_get_the_state():
    from hybrid_automata.simulate import simulate

    seen = []

    def bps(t, y):
        seen.append(float(t))
        return [1.0]

    run = simulate(_kinked(bps), t_end=2.0, rtol=1e-12, atol=1e-14)
    assert seen and seen[0] == 0.0
    assert 1.0 in set(run.segments[0].ts.tolist())


def test_non_finite_breakpoint_is_a_model_error():
    import math

    import pytest

    from hybrid_automata.errors import ModelError

    with pytest.raises(ModelError, match="breakpoints must be finite"):
        _kinked((math.nan,))
