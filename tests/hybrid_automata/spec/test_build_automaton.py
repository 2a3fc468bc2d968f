"""Building the automaton of a spec: unknown locations, variables and labels, flows, resets,
initial states and signal order, each with its file:line:column and message."""

from __future__ import annotations

from pathlib import Path

from spec_loading import BALL, THREE, errors


def test_unknown_location_message_format(tmp_path: Path) -> None:
    assert errors(tmp_path, THREE) == ["11:26: edges[2].target: unknown location 'q9'; known: q0, q1, q3"]


def test_unknown_edge_source_and_initial_location(tmp_path: Path) -> None:
    text = THREE.replace("source: q1", "source: qq").replace("location: q0", "location: q7")
    assert errors(tmp_path, text) == [
        "10:14: edges[1].source: unknown location 'qq'; known: q0, q1, q3",
        "11:26: edges[2].target: unknown location 'q9'; known: q0, q1, q3",
        "12:21: initial.location: unknown location 'q7'; known: q0, q1, q3",
    ]


def test_flow_defines_unknown_variable_and_misses_one(tmp_path: Path) -> None:
    assert errors(tmp_path, BALL.replace("{x: v, v: -g}", "{x: v, y: -g}")) == [
        "7:11: locations.fall.flow: flow misses variable(s) v; every variable needs a derivative "
        "(use 0 to hold it)",
        "7:18: locations.fall.flow.y: unknown variable 'y'; variables: v, x",
    ]


def test_unknown_label_and_reset_variable(tmp_path: Path) -> None:
    text = BALL.replace("label: bounce", "label: bonce").replace("reset: {v: -e*v}", "reset: {w: -e*v}")
    assert errors(tmp_path, text) == [
        "10:41: edges[0].label: unknown label 'bonce'; known: bounce",
        "10:83: edges[0].reset.w: reset assigns unknown variable 'w'; variables: v, x",
    ]


def test_initial_state_errors(tmp_path: Path) -> None:
    assert errors(tmp_path, BALL.replace("state: {x: 1.0, v: 0.0}", "state: {x: 1.0, y: 0.0}")) == [
        "11:34: initial.state: initial state misses variable(s) v; variables: v, x",
        "11:43: initial.state.y: unknown variable 'y'; variables: v, x",
    ]
    assert errors(tmp_path, BALL.replace("x: 1.0, v: 0.0", "x: .nan, v: 0.0")) == [
        "11:38: initial.state.x: initial value of 'x' must be finite, got nan"]


def test_signal_may_not_use_a_later_signal(tmp_path: Path) -> None:
    out = errors(tmp_path, BALL.replace("labels:", "signals: {a: b, b: x}\nlabels:"))
    assert out == ["4:14: signals.a: expression 'b': unknown name 'b'; known names: e, g, pi, t, v, x"]
