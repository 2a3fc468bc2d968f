"""Arithmetic errors of the compiled runtime: they name the expression and the point; nan
conditions are never false."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.errors import EvaluationError, SimulationError
from hybrid_automata.expressions import parse_condition, parse_expression
from hybrid_automata.model import HybridAutomaton, Location, Signal, location_from_text
from hybrid_automata.runtime import CompiledAutomaton, CompiledLocation
from hybrid_automata.simulate import simulate


def one_location(
    flow: str, invariant: str | bool = True, params: dict[str, float] | None = None
) -> CompiledLocation:
    loc = location_from_text("a", {"x": flow}, invariant)
    m = HybridAutomaton("e", ("x",), (loc,), (), "a", {"x": 1.0}, parameters=params or {"k": 2.0})
    return CompiledAutomaton(m).locations["a"]


@pytest.mark.parametrize(
    ("flow", "t", "x", "reason"),
    [
        ("1/t", 0.0, 1.0, "division by zero"),
        ("log(-k*x)", 0.0, 1.0, "real domain"),
        ("acos(2.0*x)", 0.0, 1.0, "real domain"),
        ("x**0.5", 0.0, -1.0, "real domain"),
        ("x**(1/3) + 1", 0.0, -8.0, "real domain"),
        ("exp(x)", 0.0, 1000.0, "overflow"),
        ("sqrt(x - 2)", 0.5, 1.0, "real domain"),
    ],
)
def test_arithmetic_errors_name_the_expression_and_the_point(
    flow: str, t: float, x: float, reason: str
) -> None:
    cl = one_location(flow)
    with pytest.raises(EvaluationError) as info:
        cl.flow(t, np.array([x]))
    msg = str(info.value)
    assert isinstance(info.value, SimulationError)
    assert f"expression {flow!r}" in msg and "location 'a'" in msg and "flow of 'x'" in msg
    assert f"t={t:.12g}" in msg and reason in msg
    if "x" in flow:
        assert f"x={x:.12g}" in msg
    assert info.value.expression == flow and info.value.t == t
    # the same failure as a condition, at a point and over a grid
    cond = one_location("1", f"{flow} >= 0")
    with pytest.raises(EvaluationError, match="condition"):
        cond.atom_values(t, np.array([x]))
    with pytest.raises(EvaluationError, match=reason):
        cond.atom_values_grid(np.array([t, t]), np.array([[x, x]]))
    with pytest.raises(EvaluationError, match=reason):
        cl.flow_grid(np.array([t]), np.array([[x]]))


def test_errors_inside_algebraic_variables_name_the_variable() -> None:
    loc = location_from_text("a", {"x": "z + 1"}, "z <= 3", algebraic={"z": "log(x)"})
    cl = CompiledAutomaton(HybridAutomaton("e", ("x",), (loc,), (), "a", {"x": 1.0})).locations["a"]
    with pytest.raises(EvaluationError, match=r"algebraic variable 'z': expression 'log\(x\)'.*x=-1"):
        cl.flow(0.0, np.array([-1.0]))


def test_nan_conditions_never_become_false() -> None:
    def nan_signal(t: float, y: np.ndarray, loc: str) -> float:
        return math.nan if y[0] > 1 else 0.0

    loc = Location("a", {"x": parse_expression("1")}, invariant=parse_condition("g <= 1"))
    m = HybridAutomaton("n", ("x",), (loc,), (), "a", {"x": 0.0}, signals=(Signal("g", nan_signal),))
    ca = CompiledAutomaton(m)
    cl = ca.locations["a"]
    assert cl.atom_values(0.0, np.array([0.5])).tolist() == [1.0]
    with pytest.raises(
        EvaluationError, match=r"condition 'g <= 1' cannot be decided at t=0, g=nan: its value is nan"
    ):
        cl.atom_values(0.0, np.array([2.0]))
    with pytest.raises(EvaluationError, match="nan"):
        cl.atom_values_grid(np.array([0.0, 1.0]), np.array([[0.5, 2.0]]))
    with pytest.raises(EvaluationError, match="nan"):
        ca.holds("a", loc.invariant, 0.0, np.array([2.0]))
    # inf - inf from a plain expression
    cond = one_location("1", "x*1e308*10*(x - 1) >= 0")
    with pytest.raises(EvaluationError, match="nan"):
        cond.atom_values(0.0, np.array([1.0]))
    assert ca.holds("a", loc.invariant, 0.0, np.array([0.5]))


def test_a_simulation_reports_the_failing_expression() -> None:
    loc = location_from_text("a", {"x": "1/t"})
    tr = simulate(HybridAutomaton("d", ("x",), (loc,), (), "a", {"x": 1.0}), t_end=1.0)
    assert tr.termination.cause == "solver_failure"
    assert "expression '1/t'" in tr.termination.message and "division by zero" in tr.termination.message
