"""The compiled runtime: whole-location flow and atom functions against a plain
per-expression oracle, shared atom slots, values memoised per point, lazy compilation."""

from __future__ import annotations

import numpy as np
import pytest

from hybrid_automata.errors import EvaluationError
from hybrid_automata.expressions import Atom, condition_atoms, parse_condition, parse_expression
from hybrid_automata.model import (
    CallableAlgebraic,
    CallableFlow,
    HybridAutomaton,
    Location,
    edge_from_text,
    location_from_text,
)
from hybrid_automata.runtime import CompiledAutomaton, CompiledLocation
from hybrid_automata.simulate import simulate

from .examples import bouncing_ball, thermostat
from .runtime_oracle import check_location
from .runtime_oracle import counting as counting  # (test_externals.py imports it from here)
from .runtime_oracle import rich_automaton as rich_automaton  # (test_externals.py too)


def test_rich_location_matches_the_oracle() -> None:
    calls = [0]
    ca = CompiledAutomaton(rich_automaton(calls))
    for t, y in [(0.0, [0.5, 0.2]), (1.3, [-0.7, 2.5]), (4.0, [3.0, -1.0])]:
        yy = np.array(y)
        q = float(np.real(np.roots([1, 0, 1, -yy[0]])[np.isreal(np.roots([1, 0, 1, -yy[0]]))][0]))
        check_location(ca, "a", t, yy, {"q": q})
        check_location(ca, "b", t, yy)


def test_duplicated_atoms_share_one_slot() -> None:
    ca = CompiledAutomaton(rich_automaton([0]))
    cl = ca.locations["a"]
    # x >= 2 (edge 0) and x >= high (edge 1, high = 2) are one atom; x <= high (invariant)
    # has the opposite signed function; 2 > 1 is a constant atom.
    texts = [a.text for a in cl.atoms]
    assert texts == ["x >= 2", "z2 >= 0", "2 > 1", "s >= 3", "q > 1", "x <= high", "s <= 10"]
    guard1 = condition_atoms(ca.automaton.edges[1].guard)
    assert cl.atom_slot(guard1[0]) == 0
    assert cl.atom_slot(Atom(parse_expression("x - 2"), "ge", "x >= 2")) == 0
    with pytest.raises(KeyError, match="not an atom"):
        cl.atom_slot(Atom(parse_expression("x - 2"), "gt", "x > 2"))
    # each slot is one entry: the values of equal atoms are one value
    assert len(set(map(id, cl.atoms))) == len(cl.atoms) == 7


def test_signals_and_plugin_algebraic_are_evaluated_once_per_point() -> None:
    calls = [0]
    ca = CompiledAutomaton(rich_automaton(calls))
    cl = ca.locations["a"]
    cl.atom_values(0.5, np.array([0.1, 0.2]))
    assert calls[0] == 1  # three atoms use s
    cl.atom_values(0.5, np.array([0.1, 0.2]))  # the same point: memoised
    assert calls[0] == 1
    cl.flow(0.5, np.array([0.1, 0.2]))
    assert calls[0] == 2
    grid_calls = calls[0]
    cl.atom_values_grid(np.linspace(0, 1, 5), np.ones((2, 5)))
    assert calls[0] == grid_calls + 5

    alg_calls = [0]

    def alg(t: float, y: np.ndarray) -> np.ndarray:
        alg_calls[0] += 1
        return np.array([y[0] + 1, 2 * y[0]])

    loc = Location(
        "a",
        {"x": parse_expression("p1 + p2")},
        invariant=parse_condition("p1 <= 5 and p2 <= 5"),
        algebraic=CallableAlgebraic(("p1", "p2"), alg),
    )
    m = HybridAutomaton("alg", ("x",), (loc,), (), "a", {"x": 0.0})
    cm = CompiledAutomaton(m)
    y = np.array([1.5])
    assert cm.locations["a"].flow(0.0, y)[0] == pytest.approx(2.5 + 3.0)
    assert alg_calls[0] == 1
    np.testing.assert_allclose(cm.locations["a"].atom_values(0.0, y), [5 - 2.5, 5 - 3.0])
    assert alg_calls[0] == 2
    check_location(cm, "a", 0.0, y)


def test_callable_flow_keeps_its_interface() -> None:
    seen: list[tuple[float, np.ndarray]] = []

    def flow(t: float, y: np.ndarray) -> np.ndarray:
        seen.append((t, y))
        return -2.0 * y

    loc = Location("a", CallableFlow(flow), invariant=parse_condition("x >= -1"))
    m = HybridAutomaton(
        "cf", ("x",), (loc,), (edge_from_text("a", "a", None, "x <= 0.5", {"x": "1"}),), "a", {"x": 1.0}
    )
    cl = CompiledAutomaton(m).locations["a"]
    y = np.array([0.75])
    np.testing.assert_array_equal(cl.flow(0.25, y), [-1.5])
    assert seen[-1][0] == 0.25 and seen[-1][1] is y
    np.testing.assert_allclose(cl.flow_grid(np.array([0.0, 1.0]), np.array([[1.0, 2.0]])), [[-2.0, -4.0]])
    np.testing.assert_allclose(cl.atom_values(0.0, y), [0.5 - 0.75, 0.75 + 1])


def test_locations_are_compiled_on_first_use_only() -> None:
    m = thermostat()
    chain = HybridAutomaton(
        "three",
        ("x",),
        (
            location_from_text("a", {"x": "1"}),
            location_from_text("b", {"x": "1"}),
            location_from_text("never", {"x": "1/(k - 1)"}),
        ),
        (edge_from_text("a", "b", None, "x >= 1"),),
        "a",
        {"x": 0.0},
        parameters={"k": 1.0},
    )
    ca = CompiledAutomaton(chain)
    assert ca.locations.compiled == ()
    assert len(ca.locations) == 3 and list(ca.locations) == ["a", "b", "never"]
    assert "b" in ca.locations and "zz" not in ca.locations
    assert ca.locations.compiled == ()
    assert isinstance(ca.locations["b"], CompiledLocation)
    assert ca.locations.compiled == ("b",)
    with pytest.raises(KeyError):
        ca.locations["zz"]
    # a run compiles only the visited locations: "never" (undefined flow) is never compiled
    tr = simulate(chain, t_end=2.0)
    assert tr.termination.cause == "t_end" and [j.target for j in tr.jumps] == ["b"]
    with pytest.raises(EvaluationError, match=r"flow of 'x': expression '1/\(k - 1\)' is undefined"):
        ca.locations["never"].flow(0.0, np.zeros(1))
    assert CompiledAutomaton(m).locations["on"].name == "on"


def test_the_memo_of_the_last_point_sees_every_change_of_the_state() -> None:
    cl = CompiledAutomaton(bouncing_ball()).locations["fall"]
    y = np.array([0.5, -1.0])
    first = cl.atom_values(1.0, y)
    y[0] = 0.25  # the same array object, changed in place
    assert cl.atom_values(1.0, y)[cl.atom_slot(cl.atoms[0])] == -0.25 != first[0]
    assert cl.atom_value(cl.atoms[2], 1.0, y) == 0.25
    values = cl.atom_values(1.0, y)
    values[:] = 7.0  # the caller's copy: the memo is not affected
    np.testing.assert_array_equal(cl.atom_values(1.0, y), [-0.25, 1.0, 0.25])
