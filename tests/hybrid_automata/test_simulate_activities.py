"""Activities beyond ODEs: algebraic variables (explicit and implicit), callable flows,
signals, inputs; breakpoints of the flow."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.expressions import parse_expression
from hybrid_automata.model import CallableFlow, HybridAutomaton, ImplicitAlgebraic, Input, Location, Signal
from hybrid_automata.simulate import simulate

from .small_automata import E, L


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
