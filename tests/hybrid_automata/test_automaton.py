"""The automaton's look-ups, immutability and revalidating copies."""

from __future__ import annotations

import dataclasses
import re

import pytest

from hybrid_automata.errors import InvalidInitialStateError, UnknownLocationError

from .examples import bouncing_ball
from .model_helpers import E, base


def test_valid_model_and_lookups() -> None:
    m = base()
    assert m.location_names == ("q0", "q1", "q3")
    assert m.location("q1").name == "q1"
    assert m.namespace == ("g", "x", "v")
    assert m.state_dict(m.state_vector(m.initial_state)) == {"x": 1.0, "v": 0.0}
    assert [i for i, _ in m.outgoing("q3")] == [2, 3]


def test_model_is_immutable() -> None:
    m = base()
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.name = "other"  # type: ignore[misc]
    with pytest.raises(TypeError):
        m.parameters["g"] = 1.0  # type: ignore[index]
    with pytest.raises(TypeError):
        m.initial_state["x"] = 1.0  # type: ignore[index]


def test_outgoing_is_in_priority_then_declaration_order() -> None:
    edges = (
        E("q0", "q1", None, "x <= 0", priority=5),
        E("q0", "q3", None, "x <= 0", priority=1),
        E("q0", "q1", None, "x <= 1", priority=1),
        E("q0", "q3", None, "x <= 2", priority=-1),
    )
    assert [i for i, _ in base(edges=edges).outgoing("q0")] == [3, 1, 2, 0]


def test_location_lookup_lists_known() -> None:
    with pytest.raises(
        UnknownLocationError, match=re.escape("unknown location 'q2'; known locations: q0, q1, q3")
    ):
        base().location("q2")


def test_with_changes_revalidates() -> None:
    m = bouncing_ball()
    m2 = m.with_changes(initial_state={"x": 2.0, "v": 0.0})
    assert m2.initial_state["x"] == 2.0 and m.initial_state["x"] == 1.0
    with pytest.raises(InvalidInitialStateError):
        m.with_changes(initial_state={"x": 2.0})
