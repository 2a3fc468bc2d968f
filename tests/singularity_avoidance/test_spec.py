"""Tests of reading the robot: and states: sections with located errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybrid_automata.errors import SpecError
from singularity_avoidance.spec import load_robot_document, load_robot_section, parse_robot_document


def test_load_2p4r(spec_2p4r: Path) -> None:
    chain = load_robot_section(spec_2p4r)
    assert chain.names == ("x", "y", "phi", "q1", "q2", "q3")
    doc = load_robot_document(spec_2p4r)
    assert doc.initial_secondary == ("q1", "q2", "q3")
    assert list(doc.states) == ["q0", "q1", "q2", "q3"]
    states = doc.kinematic_states()
    assert states["q0"].vicinity[chain.index("q2")] == 0.78
    assert states["q0"].gamma(states["q0"].vicinity) == pytest.approx(1.0)


GOOD = """\
robot:
  joints:
    - {name: a, type: revolute}
    - {name: b, type: revolute, offset: 1.0}
    - {name: c, type: revolute, offset: 1.0}
  initial: {a: 0, b: 1, c: 0}
states:
  s0: {secondary: [a, b, c]}
"""


def _errors(text: str) -> list[str]:
    with pytest.raises(SpecError) as info:
        parse_robot_document(text, "f.yaml")
    return info.value.errors


def test_initial_state_defaults_to_first_state() -> None:
    assert parse_robot_document(GOOD, "f.yaml").initial_secondary == ("a", "b", "c")


def test_unknown_key_is_located_and_lists_allowed_keys() -> None:
    errors = _errors(GOOD.replace("offset: 1.0}", "offset: 1.0, lenght: 2}", 1))
    assert errors == ["f.yaml:4:46: robot.joints[1].lenght: unknown key 'lenght'; "
                      "allowed keys: axis, name, offset, symbol, type"]


def test_semantic_errors_are_located() -> None:
    text = GOOD.replace("{name: b, type: revolute, offset: 1.0}",
                        "{name: b, type: prismatic, offset: 1.0}")
    text = text.replace("secondary: [a, b, c]", "secondary: [a, b, z]")
    errors = _errors(text)
    assert errors == [
        "f.yaml:4:7: robot.joints[1]: joint 'b': a prismatic joint needs an axis",
        "f.yaml:8:26: states.s0.secondary[2]: unknown joint 'z'; joints: a, b, c",
    ]


def test_missing_sections_and_bad_yaml() -> None:
    assert _errors("name: x\n") == ["f.yaml:1:1: (top level): missing required section 'robot'"]
    assert _errors("robot: [1\n")[0].startswith("f.yaml:2:1: malformed YAML")
    assert "robot.joints: Input should be a valid list" in _errors("robot:\n  joints: 3\n"
                                                                   "  initial: {}\n")[0]
    assert _errors(GOOD.split("states:")[0]) == [
        "f.yaml:2:3: robot: no initial kinematic state: give robot.initial_secondary or at "
        "least one entry in states"]


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="cannot read file"):
        load_robot_document(tmp_path / "missing.yaml")
