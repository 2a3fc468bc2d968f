"""The run's flow calls: counted, remembered, checked, with typed stops."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from hybrid_automata.discrete import RunStop
from hybrid_automata.flow_calls import FlowCalls
from hybrid_automata.model import CallableFlow, HybridAutomaton, Location
from hybrid_automata.runtime import CompiledAutomaton, CompiledLocation

from .small_automata import L, one_var


def _code_location(flow: str) -> CompiledLocation:
    return CompiledAutomaton(one_var("m", (L("a", {"x": flow}),), ())).locations["a"]


def _plugin_location(fn: Callable[[float, Any], Any]) -> CompiledLocation:
    m = HybridAutomaton(name="p", variables=("x", "v"), locations=(Location("a", CallableFlow(fn)),),
                        edges=(), labels=(), initial_location="a", initial_state={"x": 0.0, "v": 0.0})
    return CompiledAutomaton(m).locations["a"]


CODE_AND_PLUGIN = [lambda: _code_location("-2*x"), lambda: _plugin_location(lambda t, y: [-2 * y[0], 0])]


@pytest.mark.parametrize("make", CODE_AND_PLUGIN)
def test_evaluations_are_counted_and_the_last_point_kept(make: Callable[[], CompiledLocation]) -> None:
    loc = make()
    calls = FlowCalls(loc.owner.automaton.variables, None, 0.0)
    n = len(loc.owner.automaton.variables)
    y = np.ones(n)
    first = calls.rhs(loc, 0.0, y)
    assert first[0] == -2.0 and calls.evaluations == 1
    again = calls.rhs(loc, 0.0, y.copy())
    assert again.tolist() == first.tolist() and again is not first and calls.evaluations == 1
    solver = calls.solver_rhs(loc)
    assert solver(0.0, y).tolist() == first.tolist() and calls.evaluations == 1  # the remembered point
    assert solver(0.5, 2 * y)[0] == -4.0 and calls.evaluations == 2
    calls.rhs(loc, 0.0, 3 * y)
    assert calls.evaluations == 3  # another state at the same time is evaluated


def test_a_flow_that_raises_is_a_solver_failure_naming_the_location() -> None:
    calls = FlowCalls(("x",), None, 0.0)
    with pytest.raises(RunStop) as stop:
        calls.rhs(_code_location("1/x"), 0.25, np.zeros(1))
    assert stop.value.cause == "solver_failure" and "'a'" in str(stop.value) and stop.value.t == 0.25


@pytest.mark.parametrize("make", [lambda: _code_location("1e308*x"),
                                  lambda: _plugin_location(lambda t, y: [np.inf, 0.0])])
def test_a_derivative_that_is_not_finite_is_non_finite_naming_the_variable(
    make: Callable[[], CompiledLocation]
) -> None:
    loc = make()
    names = loc.owner.automaton.variables
    calls = FlowCalls(names, None, 0.0)
    with pytest.raises(RunStop) as stop:
        calls.rhs(loc, 1.0, np.full(len(names), 10.0))
    assert stop.value.cause == "non_finite" and "derivative of x " in str(stop.value)


def test_a_plugin_flow_of_the_wrong_shape_is_a_solver_failure() -> None:
    calls = FlowCalls(("x", "v"), None, 0.0)
    with pytest.raises(RunStop) as stop:
        calls.rhs(_plugin_location(lambda t, y: [1.0, 2.0, 3.0]), 0.0, np.zeros(2))
    assert stop.value.cause == "solver_failure"


def test_progress_is_reported_every_so_many_evaluations_at_later_times() -> None:
    seen: list[float] = []
    loc = _code_location("-x")
    calls = FlowCalls(("x",), seen.append, 0.0)
    fun = calls.solver_rhs(loc)
    for k in range(1, 1200):
        fun(k * 1e-3, np.ones(1))
    assert calls.evaluations == 1199
    assert seen == [0.512, 1.024]  # at the 512th and the 1024th evaluation
