"""Plug-in values the generated code cannot compute: signals at a point (called directly
when plain) and over a grid (``Signal.grid``, with its fallbacks)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from hybrid_automata.errors import EvaluationError
from hybrid_automata.expressions import condition_atoms, parse_condition, parse_expression
from hybrid_automata.model import Edge, HybridAutomaton, Location, Signal
from hybrid_automata.runtime import CompiledAutomaton, CompiledLocation
from hybrid_automata.simulate import simulate

from .test_runtime import counting, rich_automaton


def _with_grid_signal(grid: Callable[..., np.ndarray], point_calls: list[int]) -> HybridAutomaton:
    """A free fall whose guard reads a signal with a grid function (``Signal.grid``)."""
    P, C = parse_expression, parse_condition
    fall = Location("fall", {"x": P("v"), "v": P("-1")}, invariant=C("s <= 0.5"))
    return HybridAutomaton(
        name="grid_signal",
        variables=("x", "v"),
        locations=(fall, Location("rest", {"x": P("0"), "v": P("0")})),
        edges=(Edge("fall", "rest", guard=C("s >= 0.5")),),
        initial_location="fall",
        initial_state={"x": 1.0, "v": 0.0},
        signals=(Signal("s", counting(lambda t, y, loc: float(np.sin(3 * y[0]) ** 2), point_calls),
                        grid=grid),),
    )


def test_signal_grids_are_used_in_one_call_and_match_the_points() -> None:
    grid_calls = [0]

    def grid(ts: np.ndarray, Y: np.ndarray, loc: str) -> np.ndarray:
        grid_calls[0] += 1
        return np.sin(3 * Y[0]) ** 2

    point_calls = [0]
    cl = CompiledAutomaton(_with_grid_signal(grid, point_calls)).locations["fall"]
    ts = np.linspace(0.0, 1.0, 7)
    Y = np.vstack([np.linspace(1.0, 0.0, 7), np.linspace(0.0, -1.0, 7)])
    values = cl.atom_values_grid(ts, Y)
    assert grid_calls[0] == 1 and point_calls[0] == 0
    for j in range(7):
        np.testing.assert_allclose(values[:, j], cl.atom_values(ts[j], Y[:, j]), rtol=0, atol=1e-15)

    # the same run with and without the grid function
    plain_calls, with_calls = [0], [0]
    without = simulate(_with_grid_signal(None, plain_calls), t_end=3.0, max_step=math.inf)  # type: ignore[arg-type]
    with_grid = simulate(_with_grid_signal(grid, with_calls), t_end=3.0, max_step=math.inf)
    assert [j.t for j in with_grid.jumps] == [j.t for j in without.jumps]
    assert with_calls[0] < plain_calls[0]  # the scan's grids no longer call the point function


@pytest.mark.parametrize(
    "grid",
    [
        lambda ts, Y, loc: 1 / 0,
        lambda ts, Y, loc: np.full(len(ts), np.nan),
        lambda ts, Y, loc: np.zeros(len(ts) + 1),
    ],
    ids=["raises", "nan", "wrong-shape"],
)
def test_a_failing_signal_grid_falls_back_to_the_points(grid: Callable[..., np.ndarray]) -> None:
    point_calls = [0]
    cl = CompiledAutomaton(_with_grid_signal(grid, point_calls)).locations["fall"]
    ts = np.linspace(0.0, 1.0, 5)
    Y = np.vstack([np.linspace(1.0, 0.0, 5), np.zeros(5)])
    assert cl.signal_grid("s", ts, Y) is None
    values = cl.atom_values_grid(ts, Y)
    assert point_calls[0] == 5
    np.testing.assert_allclose(values[cl.atom_slot(condition_atoms(parse_condition("s >= 0.5"))[0])],
                               np.sin(3 * Y[0]) ** 2 - 0.5, rtol=0, atol=1e-15)


def test_external_values_call_plain_signals_directly_with_the_same_errors() -> None:
    calls = [0]
    cl = CompiledAutomaton(_with_grid_signal(None, calls)).locations["fall"]  # type: ignore[arg-type]
    y = np.array([0.3, -0.2])
    assert cl.external_values(("s",), 0.5, y) == pytest.approx([np.sin(0.9) ** 2], rel=1e-15)
    assert cl.externals._direct[("s",)] is not None  # the fast path was taken
    P, C = parse_expression, parse_condition

    def failing(exc: Exception) -> CompiledLocation:
        def fn(t: float, y: np.ndarray, loc: str) -> float:
            raise exc

        m = HybridAutomaton(
            name="bad", variables=("x",), locations=(Location("a", {"x": P("1")}, invariant=C("s <= 1")),),
            edges=(), initial_location="a", initial_state={"x": 0.0}, signals=(Signal("s", fn),),
        )
        return CompiledAutomaton(m).locations["a"]

    message = r"signal 's' cannot be evaluated at t=0\.25.*ZeroDivisionError"
    with pytest.raises(EvaluationError, match=message):
        failing(ZeroDivisionError("boom")).external_values(("s",), 0.25, np.array([0.0]))
    with pytest.raises(TypeError, match="a plug-in bug"):  # not an arithmetic failure: not wrapped
        failing(TypeError("a plug-in bug")).external_values(("s",), 0.25, np.array([0.0]))


def test_names_that_are_not_plain_signals_go_through_the_scope() -> None:
    calls = [0]
    cl = CompiledAutomaton(rich_automaton(calls)).locations["a"]
    ext = ("s", "u", "q")  # a signal, a callable input, an implicit unknown
    values = cl.external_values(ext, 0.5, np.array([0.4, 0.1]))
    assert cl.externals._direct[ext] is None
    assert values[0] == pytest.approx(0.4 * 0.1 + 0.5) and values[1] == pytest.approx(0.25)
