"""--set semantics: parameter, then initial value, then dotted path."""

from __future__ import annotations

import pytest

from hybrid_automata.errors import SpecError
from hybrid_automata.spec.overrides import apply_overrides, parse_assignment, parse_override_path

DOC = {
    "name": "b",
    "parameters": {"g": 9.81, "e": 0.8},
    "variables": ["x", "v"],
    "edges": [{"source": "a", "target": "a", "guard": "x <= 0"}],
    "initial": {"location": "a", "state": {"x": 1.0, "v": 0.0}},
    "simulation": {"t_end": 10},
    "robot": {"initial": {"q2": 0.1}},
}


def test_parameter_then_initial_value_then_path() -> None:
    doc, applied = apply_overrides(DOC, {"e": "0.7", "x": "2", "robot.initial.q2": "0.3"}, "f.yaml")
    assert doc["parameters"]["e"] == 0.7
    assert doc["initial"]["state"]["x"] == 2
    assert doc["robot"]["initial"]["q2"] == 0.3
    assert applied == {("parameters", "e"): "e=0.7", ("initial", "state", "x"): "x=2",
                       ("robot", "initial", "q2"): "robot.initial.q2=0.3"}
    assert DOC["parameters"]["e"] == 0.8  # the input is not modified


def test_list_indices_and_new_keys() -> None:
    doc, _ = apply_overrides(
        DOC, {"edges[0].guard": "x <= 1", "edges.0.priority": "2", "simulation.zeno.jumps": "20"}, "f.yaml")
    assert doc["edges"][0]["guard"] == "x <= 1" and doc["edges"][0]["priority"] == 2
    assert doc["simulation"]["zeno"] == {"jumps": 20}
    doc, _ = apply_overrides(DOC, {"robot.final.q2": "1", "new.a": "2"}, "f")
    assert doc["robot"]["final"] == {"q2": 1} and doc["new"] == {"a": 2}


def test_values_are_read_as_yaml() -> None:
    doc, _ = apply_overrides(DOC, {"simulation.method": "RK23", "initial.state": "{x: 3, v: -1}"}, "f")
    assert doc["simulation"]["method"] == "RK23"
    assert doc["initial"]["state"] == {"x": 3, "v": -1}
    doc, _ = apply_overrides(DOC, {"e": 0.25}, "f")
    assert doc["parameters"]["e"] == 0.25


def test_unknown_names_list_the_valid_ones() -> None:
    with pytest.raises(SpecError) as info:
        apply_overrides(DOC, {"gg": "1", "edges[3].guard": "x", "name.x": "1"}, "f.yaml")
    assert info.value.errors == [
        "f.yaml: --set gg=1: unknown name 'gg'; parameters: e, g; initial values: v, x; or give a dotted "
        "path into the spec (e.g. simulation.t_end)",
        "f.yaml: --set edges[3].guard=x: edges has 1 entries; index 3 does not exist",
        "f.yaml: --set name.x=1: name is a value, not a mapping or list",
    ]


def test_parse_helpers() -> None:
    assert parse_assignment("e=0.7") == ("e", "0.7")
    assert parse_assignment("guard=x == 1") == ("guard", "x == 1")
    with pytest.raises(ValueError, match="expected NAME=VALUE"):
        parse_assignment("e")
    assert parse_override_path("edges[2].target") == ("edges", 2, "target")
    assert parse_override_path("a.b.0") == ("a", "b", 0)
    with pytest.raises(ValueError, match="malformed path"):
        parse_override_path("a..b")
