"""Compiling a spec's expressions, conditions and signals: forbidden constructs, unknown names
and functions, syntax errors, and signals, inputs and algebraic variables that evaluate."""

from __future__ import annotations

from pathlib import Path

import pytest
from spec_loading import BALL, errors, load

from hybrid_automata.simulate import simulate


def test_forbidden_expressions(tmp_path: Path) -> None:
    text = BALL.replace("v: -g}", "v: \"__import__('os').system('touch PWNED')\"}").replace(
        '"x <= 0 and v < 0"', '"x.real <= 0"')
    out = errors(tmp_path, text)
    assert len(out) == 2
    assert out[0].startswith(
        "7:21: locations.fall.flow.v: expression \"__import__('os').system('touch PWNED')\": calling "
        "anything but a plain function name is not allowed (offending part: \"__import__('os').system\")")
    assert out[1].startswith(
        "10:56: edges[0].guard: expression 'x.real <= 0': attribute access is not allowed")
    assert not (tmp_path / "PWNED").exists() and not Path("PWNED").exists()


def test_dunder_name_and_subscript(tmp_path: Path) -> None:
    out = errors(tmp_path, BALL.replace("reset: {v: -e*v}", "reset: {v: \"__builtins__\", x: \"v[0]\"}"))
    assert out[0].startswith("10:87: edges[0].reset.v: expression '__builtins__': the name '__builtins__' "
                             "(names may not start with '_') is not allowed")
    assert out[1].startswith("10:106: edges[0].reset.x: expression 'v[0]': subscripting is not allowed")


def test_unknown_name_and_function_and_syntax(tmp_path: Path) -> None:
    text = BALL.replace("{x: v, v: -g}", "{x: vv, v: -gamma(g)}")
    text = text.replace("invariant: x >= 0", "invariant: x >=")
    assert errors(tmp_path, text) == [
        "7:15: locations.fall.flow.x: expression 'vv': unknown name 'vv'; known names: e, g, pi, t, v, x",
        "7:22: locations.fall.flow.v: expression '-gamma(g)': unknown function 'gamma'; allowed functions: "
        "abs, acos, asin, atan, atan2, cos, cosh, exp, log, max, min, sign, sin, sinh, sqrt, tan, tanh",
        "8:16: locations.fall.invariant: expression 'x >=' does not parse: invalid syntax",
    ]


def test_signals_inputs_algebraic_and_implicit(tmp_path: Path) -> None:
    text = """\
    name: sig
    parameters: {k: 2.0}
    variables: [x]
    inputs: {w: "sin(t) + k"}
    signals: {energy: "x**2 / 2", double: "2*energy + w"}
    labels: [stop]
    locations:
      a:
        flow: {x: z + y}
        algebraic: {z: "k*x"}
        implicit: {y: {residual: "y**3 + y - 2", guess: 0.5}}
      b: {flow: {x: 0}}
    edges:
      - {source: a, target: b, label: stop, guard: "energy >= 2 and z > 0"}
    initial: {location: a, state: {x: 1}}
    simulation: {t_end: 5}
    """
    spec = load(tmp_path, text)
    m = spec.automaton
    assert [s.name for s in m.signals] == ["energy", "double"]
    import numpy as np

    assert m.signal("double").fn(0.0, np.array([2.0]), "a") == pytest.approx(2 * 2.0 + 2.0)
    traj = simulate(m, spec.options)
    assert traj.jumps[0].state_before["x"] == pytest.approx(2.0, abs=1e-7)
    assert traj.final_location == "b"
