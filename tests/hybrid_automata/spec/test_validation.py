"""Schema validation of the generic sections: unknown and missing keys, wrong types and
values, and every error at once, each with its file:line:column and message."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from spec_loading import BALL, THREE, errors

from hybrid_automata.errors import SpecError
from hybrid_automata.spec import load_spec


def test_unknown_key_lists_the_allowed_keys(tmp_path: Path) -> None:
    text = BALL.replace("    invariant: x >= 0\n", "    invariant: x >= 0\n    flw: 1\n")
    assert errors(tmp_path, text) == [
        "9:5: locations.fall.flw: unknown key 'flw'; allowed keys: algebraic, description, flow, "
        "implicit, invariant, max_step, urgent"
    ]


def test_unknown_top_level_key(tmp_path: Path) -> None:
    (line,) = errors(tmp_path, BALL + "robot: {}\n")
    assert line == (
        "13:1: robot: unknown key 'robot'; allowed keys: components, description, edges, initial, inputs, "
        "labels, locations, name, network, parameters, plugin, signals, simulation, variables, verify"
    )


def test_unknown_edge_key_and_simulation_key(tmp_path: Path) -> None:
    text = BALL.replace("reset: {v: -e*v}", "rest: {v: -e*v}").replace("atol: 1.0e-12", "atl: 1")
    assert errors(tmp_path, text) == [
        "10:76: edges[0].rest: unknown key 'rest'; allowed keys: guard, label, priority, reset, source, "
        "target, urgency",
        "12:40: simulation.atl: unknown key 'atl'; allowed keys: atol, euler_dt, event_tol, max_jumps, "
        "max_memory_mb, max_step, method, record, rtol, t_end, target_invariant, transitions, zeno",
    ]


def test_missing_required_keys(tmp_path: Path) -> None:
    assert errors(tmp_path, "variables: [x]\n") == ["1:1: (top level): missing required key 'name'"]
    assert errors(tmp_path, "name: a\nvariables: [x]\n") == [
        "1:1: (top level): missing required key 'locations' (required unless a plug-in builds the automaton)",
        "1:1: (top level): missing required key 'initial' (required unless a plug-in builds the automaton)",
    ]
    text = BALL.replace("{source: fall, target: fall, ", "{source: fall, ")
    assert errors(tmp_path, text) == ["10:5: edges[0]: missing required key 'target'"]


def test_wrong_types(tmp_path: Path) -> None:
    text = BALL.replace("g: 9.81", "g: fast").replace("t_end: 10", "t_end: soon")
    assert errors(tmp_path, text) == [
        "2:17: parameters.g: expected a number, got 'fast'",
        "12:21: simulation.t_end: expected a number, got 'soon'",
    ]
    assert errors(tmp_path, BALL.replace("variables: [x, v]", "variables: x")) == [
        "3:12: variables: expected a list, got 'x'"]
    assert errors(tmp_path, BALL.replace("flow: {x: v, v: -g}", "flow: {x: v, v: [1]}")) == [
        "7:21: locations.fall.flow.v: expected an expression (text) or a number, got [1]"]


def test_bad_method_and_negative_tolerance(tmp_path: Path) -> None:
    text = BALL.replace("rtol: 1.0e-10", "rtol: -1.0, method: RK99")
    assert errors(tmp_path, text) == [
        "12:31: simulation.rtol: must be greater than 0.0, got -1.0",
        "12:45: simulation.method: expected one of 'RK45', 'RK23', 'DOP853', 'Radau', 'BDF', 'LSODA' "
        "or 'Euler', got 'RK99'",
    ]


def test_several_errors_across_sections_at_once(tmp_path: Path) -> None:
    out = errors(tmp_path, THREE.replace("labels: [a]", "labels: [a]\nsimulation: {metod: Euler}").replace(
        "{flow: {x: 1}}\n  q3", "{flow: {x: 1}, bad: 1}\n  q3").replace("guard: x >= 2", "guard: x >== 2"))
    assert out[0].startswith("4:14: simulation.metod: unknown key 'metod'; allowed keys: atol, euler_dt,")
    assert out[1].startswith("7:22: locations.q1.bad: unknown key 'bad'")
    assert out[2].startswith("11:37: edges[1].guard: expression 'x >== 2' does not parse")
    assert out[3] == "12:26: edges[2].target: unknown location 'q9'; known: q0, q1, q3"
    assert len(out) == 4


def test_unknown_top_level_key_does_not_hide_other_errors(tmp_path: Path) -> None:
    spec = tmp_path / "x.yaml"
    spec.write_text(
        textwrap.dedent(
            """\
            name: x
            variables: [x]
            locations:
              a: {flow: {x: "1"}}
            edges:
              - {source: a, target: q9}
            initial: {location: a, state: {x: 0}}
            bogus: 1
            """
        )
    )
    with pytest.raises(SpecError) as info:
        load_spec(spec)
    assert info.value.errors == [
        f"{spec}:6:25: edges[0].target: unknown location 'q9'; known: a",
        f"{spec}:8:1: bogus: unknown key 'bogus'; allowed keys: components, description, edges, initial, "
        "inputs, labels, locations, name, network, parameters, plugin, signals, simulation, variables, "
        "verify",
    ]
