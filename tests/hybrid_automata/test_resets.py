"""Compiled resets: expression resets against the oracle, the same state and errors on every
jump, plug-in resets checked for their shape."""

from __future__ import annotations

import numpy as np
import pytest

from hybrid_automata.errors import EvaluationError, SimulationError
from hybrid_automata.model import CallableReset, Edge, HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.runtime import CompiledAutomaton

from .runtime_oracle import rich_automaton


def test_resets_match_the_oracle() -> None:
    ca = CompiledAutomaton(rich_automaton([0]))
    y = np.array([2.5, -0.5])
    out = ca.apply_reset(1, 0.3, y)
    assert out[0] == 2.5 and out[1] == pytest.approx(0.5 + 3.5)
    assert y.tolist() == [2.5, -0.5]


def test_a_reset_gives_the_same_state_and_errors_on_every_jump() -> None:
    """The first jump compiles an edge's reset; later ones call its generated code directly.
    Both give the same state, and the same error where the reset is undefined."""
    m = HybridAutomaton(
        "r",
        ("x", "v"),
        (location_from_text("a", {"x": "v", "v": "0"}),),
        (edge_from_text("a", "a", guard="x >= 1", reset={"v": "-v/(x - 3)"}),),
        "a",
        {"x": 0.0, "v": 1.0},
    )
    ca = CompiledAutomaton(m)
    y = np.array([2.5, -0.5])
    first, again = ca.apply_reset(0, 0.3, y), ca.apply_reset(0, 0.3, y)
    assert first.tolist() == again.tolist() == [2.5, -1.0]
    assert y.tolist() == [2.5, -0.5]
    messages = []
    for _ in range(2):
        with pytest.raises(EvaluationError) as err:
            ca.apply_reset(0, 0.3, np.array([3.0, 1.0]))
        messages.append(str(err.value))
    assert messages[0] == messages[1] and "-v/(x - 3)" in messages[0]


def _one_edge(edge: Edge) -> HybridAutomaton:
    return HybridAutomaton("r", ("x", "v"), (location_from_text("a", {"x": "v", "v": "0"}),), (edge,), "a",
                           {"x": 0.0, "v": 1.0})


def test_an_edge_without_assignments_keeps_the_state_in_a_new_array() -> None:
    ca = CompiledAutomaton(_one_edge(edge_from_text("a", "a", guard="x >= 1")))
    y = np.array([1.5, -2.0])
    out = ca.resets.apply(0, 0.0, y)
    assert out.tolist() == [1.5, -2.0] and out is not y


def test_a_plugin_reset_gets_a_copy_and_must_keep_the_shape() -> None:
    seen: list[np.ndarray] = []

    def reset(t: float, y: np.ndarray) -> list[float]:
        seen.append(y)
        y[0] = 99.0  # the plug-in's own copy
        return [0.0, -y[1]]

    good = Edge("a", "a", reset=CallableReset(reset))
    y = np.array([1.0, 2.0])
    assert CompiledAutomaton(_one_edge(good)).apply_reset(0, 0.0, y).tolist() == [0.0, -2.0]
    assert y.tolist() == [1.0, 2.0] and seen[0] is not y
    bad = Edge("a", "a", reset=CallableReset(lambda t, y: [0.0]))
    with pytest.raises(SimulationError, match=r"plug-in reset returned shape \(1,\), expected \(2,\)"):
        CompiledAutomaton(_one_edge(bad)).apply_reset(0, 0.0, y)
