"""Termination causes: t_end, blocked, max_jumps, zeno, non_finite, solver_failure,
memory_limit; undefined values end a run with a typed cause."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.errors import HybridAutomatonError
from hybrid_automata.expressions import parse_expression
from hybrid_automata.model import CallableFlow, HybridAutomaton, ImplicitAlgebraic, Location
from hybrid_automata.simulate import simulate
from hybrid_automata.trajectory import CAUSES

from .examples import blocking, bouncing_ball
from .small_automata import E, L, one_var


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


def test_an_invariant_that_ends_at_t_end_is_not_blocking() -> None:
    """A timer bounded by the time horizon (``t <= tmax`` with ``tmax = t_end``, common in
    SpaceEx models) reaches t_end: the run is over where the invariant would end it."""
    tr = simulate(blocking(x0=0.25, rate=2.0, limit=1.5), t_end=0.625)
    assert tr.termination.cause == "t_end" and tr.termination.t == 0.625
    assert tr.final_state["x"] == pytest.approx(1.5, abs=1e-12)
    urgent = one_var("u", (Location("a", {"x": parse_expression("0")}, urgent=True),), (), x0=1.0)
    assert simulate(urgent, t_end=0.0).termination.cause == "t_end"
    assert simulate(urgent, t_end=1.0).termination.cause == "blocked"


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


@pytest.mark.parametrize(
    ("flows", "invariant", "guard", "reset", "cause", "text"),
    [
        ({"x": "1"}, True, "1/t > 0", {}, "non_finite", "1/t > 0"),  # guard undefined at t = 0
        ({"x": "1"}, "1/x > -1", False, {}, "non_finite", "1/x > -1"),  # invariant at x = 0
        ({"x": "1e308"}, "x < 1e308*2", "x >= 1e300", {}, "non_finite", "not finite"),
        ({"x": "1"}, True, "x >= 1", {"x": "acos(2.0*x)"}, "solver_failure", "acos"),
        ({"x": "1"}, True, "x >= 1", {"x": "log(-x)"}, "solver_failure", "log"),
    ],
)
def test_undefined_values_end_the_run_with_a_typed_cause(
    flows: dict[str, str],
    invariant: str | bool,
    guard: str | bool,
    reset: dict[str, str],
    cause: str,
    text: str,
) -> None:
    m = one_var("undef", (L("a", flows, invariant), L("b", {"x": "0"})), (E("a", "b", None, guard, reset),))
    tr = simulate(m, t_end=2.0)
    assert tr.termination.cause == cause
    assert text in tr.termination.message


def test_memory_limit_is_a_typed_cause() -> None:
    osc = one_var("osc", (L("a", {"x": "cos(t)"}),), (), x0=0.0)
    tr = simulate(osc, t_end=2000.0, max_memory_mb=0.05)
    assert tr.termination.cause == "memory_limit" and "max_memory_mb" in tr.termination.message
    assert tr.termination.t < 2000.0


def test_every_cause_but_t_end_has_a_hint() -> None:
    from hybrid_automata.trajectory import CAUSE_HINTS

    assert set(CAUSE_HINTS) == set(CAUSES) - {"t_end"}


@pytest.mark.parametrize("n", [1, 3, 8, 9, 20])  # the finiteness test on the list and on the array
@pytest.mark.parametrize("which", ["first", "last"])
def test_a_derivative_that_overflows_ends_the_run_with_a_typed_cause(n: int, which: str) -> None:
    """``x*x`` overflows once x passes 1e154: the run ends with a typed cause naming that
    variable's flow, however many variables the flow has; and derivatives whose sum
    overflows, none of them alone, are no failure."""
    names = [f"x{i}" for i in range(n)]
    bad = names[0] if which == "first" else names[-1]
    flows = {v: (f"{v}*{v}" if v == bad else "1e307") for v in names}
    m = HybridAutomaton("overflow", tuple(names), (L("a", flows),), (), "a",
                        {v: (1e200 if v == bad else 0.0) for v in names})
    tr = simulate(m, t_end=1.0)
    assert tr.termination.cause == "solver_failure" and tr.termination.t == 0.0
    assert f"flow of {bad!r}" in tr.termination.message and "overflow" in tr.termination.message
    big = HybridAutomaton("big", tuple(names), (L("a", {v: "1e307" for v in names}),), (), "a",
                          {v: 0.0 for v in names})
    assert simulate(big, t_end=1e-3).termination.cause == "t_end"  # the sum overflows, no value does


@pytest.mark.parametrize("n", [1, 8, 9])  # the generated code called in place (<= 8), the kernel
def test_a_flow_that_fails_during_integration_names_its_variable_and_expression(n: int) -> None:
    """The solver's flow calls the generated code undiagnosed; a failing point is repeated
    through the diagnosing evaluation, so the message names the variable and expression."""
    from hybrid_automata.model import location_from_text

    names = [f"x{i}" for i in range(n)]
    flows = dict.fromkeys(names, "1")
    flows[names[-1]] = "log(2 - t)"
    loc = location_from_text("a", flows)
    m = HybridAutomaton("fails", tuple(names), (loc,), (), "a", dict.fromkeys(names, 0.0))
    tr = simulate(m, t_end=5.0)
    assert tr.termination.cause == "solver_failure"
    assert 2.0 <= tr.termination.t < 2.1
    assert f"flow of '{names[-1]}'" in tr.termination.message and "'log(2 - t)'" in tr.termination.message
