"""Shared model-test helper: a small valid automaton, with edits applied on top of it."""

from __future__ import annotations

from typing import Any

from hybrid_automata.automaton import HybridAutomaton
from hybrid_automata.from_text import edge_from_text, location_from_text

L = location_from_text
E = edge_from_text


def base(**changes: Any) -> HybridAutomaton:
    """Three locations q0, q1, q3 over x, v with labels a, b; edits applied on top."""
    fields: dict[str, Any] = {
        "name": "m",
        "variables": ("x", "v"),
        "locations": (
            L("q0", {"x": "v", "v": "-g"}, "x >= 0"),
            L("q1", {"x": "0", "v": "0"}),
            L("q3", {"x": "1", "v": "0"}),
        ),
        "edges": (
            E("q0", "q1", "a", "x <= 0"),
            E("q1", "q3", "b", "v >= 1", {"v": "0"}),
            E("q3", "q0", None, "x >= 2"),
            E("q3", "q1", "a", "x >= 3"),
        ),
        "initial_location": "q0",
        "initial_state": {"x": 1.0, "v": 0.0},
        "labels": ("a", "b"),
        "parameters": {"g": 9.81},
    }
    fields.update(changes)
    return HybridAutomaton(**fields)
