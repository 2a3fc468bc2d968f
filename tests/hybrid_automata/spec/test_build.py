"""Spec documents -> automata: every error class with its file:line:column and message."""

from __future__ import annotations

import textwrap
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from hybrid_automata.errors import SpecError
from hybrid_automata.model import HybridAutomaton, location_from_text
from hybrid_automata.plugins import PluginContext
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import LoadedSpec, load_spec
from hybrid_automata.spec import build as build_module

ROOT = Path(__file__).resolve().parents[3]

BALL = """\
name: bouncing-ball
parameters: {g: 9.81, e: 0.8}
variables: [x, v]
labels: [bounce]
locations:
  fall:
    flow: {x: v, v: -g}
    invariant: x >= 0
edges:
  - {source: fall, target: fall, label: bounce, guard: "x <= 0 and v < 0", reset: {v: -e*v}}
initial: {location: fall, state: {x: 1.0, v: 0.0}}
simulation: {t_end: 10, rtol: 1.0e-10, atol: 1.0e-12}
"""

THREE = """\
name: three
variables: [x]
labels: [a]
locations:
  q0: {flow: {x: 1}, invariant: x <= 10}
  q1: {flow: {x: 1}}
  q3: {flow: {x: 1}}
edges:
  - {source: q0, target: q1, guard: x >= 1}
  - {source: q1, target: q3, guard: x >= 2}
  - {source: q3, target: q9, guard: x >= 3}
initial: {location: q0, state: {x: 0}}
"""


def load(tmp_path: Path, text: str, name: str = "x.yaml", **kw: Any) -> LoadedSpec:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return load_spec(path, **kw)


def errors(tmp_path: Path, text: str, **kw: Any) -> list[str]:
    with pytest.raises(SpecError) as info:
        load(tmp_path, text, **kw)
    prefix = f"{tmp_path / 'x.yaml'}:"
    assert all(line.startswith(prefix) for line in info.value.errors), info.value.errors
    return [line[len(prefix):] for line in info.value.errors]


# -- the example of the issue ------------------------------------------------------------


def test_bouncing_ball_example_loads_exactly_as_written(tmp_path: Path) -> None:
    spec = load(tmp_path, BALL)
    m = spec.automaton
    assert m.name == "bouncing-ball"
    assert m.variables == ("x", "v") and m.labels == ("bounce",)
    assert dict(m.parameters) == {"g": 9.81, "e": 0.8}
    assert m.location("fall").flow_text() == {"x": "v", "v": "-g"}
    assert m.edges[0].guard_text() == "x <= 0 and v < 0"
    assert m.edges[0].reset_text() == {"v": "-e*v"}
    assert spec.options.t_end == 10 and spec.options.rtol == 1e-10 and spec.options.atol == 1e-12
    assert spec.document["simulation"]["t_end"] == 10
    assert spec.plugin is None


def test_shipped_bouncing_ball_spec_is_the_example(tmp_path: Path) -> None:
    shipped = load_spec(ROOT / "specs" / "bouncing_ball.yaml").document
    extra = {k: shipped.pop(k) for k in ("description", "verify") if k in shipped}
    assert shipped == load(tmp_path, BALL).document, extra


def test_bouncing_ball_impacts_follow_the_closed_form(tmp_path: Path) -> None:
    spec = load(tmp_path, BALL)
    traj = simulate(spec.automaton, spec.options)
    t1 = (2 * 1.0 / 9.81) ** 0.5
    for n, jump in enumerate(traj.jumps[:10], start=1):
        assert jump.t == pytest.approx(t1 * (1 + 2 * 0.8 * (1 - 0.8 ** (n - 1)) / (1 - 0.8)), abs=1e-9)
    assert traj.termination.cause == "zeno"


def test_thermostat_on_off_names_are_text() -> None:
    spec = load_spec(ROOT / "specs" / "thermostat.yaml")
    assert spec.automaton.location_names == ("on", "off")
    traj = simulate(spec.automaton, spec.options)
    import math

    assert traj.jumps[0].t == pytest.approx(10 * math.log(30 / 28), abs=1e-8)
    assert traj.jumps[1].t - traj.jumps[0].t == pytest.approx(10 * math.log(22 / 18), abs=1e-8)


def test_water_tanks_switch_times() -> None:
    spec = load_spec(ROOT / "specs" / "water_tanks.yaml")
    traj = simulate(spec.automaton, spec.options)
    assert [j.t for j in traj.jumps[:5]] == pytest.approx([2, 5, 6.5, 7.25, 7.625], abs=1e-9)
    assert traj.termination.cause == "zeno" and traj.termination.t <= 8


def test_locate_and_error(tmp_path: Path) -> None:
    spec = load(tmp_path, BALL)
    assert spec.locate(("edges", 0, "guard")) == (10, 56)
    assert spec.error(("edges", 0, "target"), "m") == f"{tmp_path / 'x.yaml'}:10:28: edges[0].target: m"


# -- error classes -------------------------------------------------------------------------


def test_unknown_location_message_format(tmp_path: Path) -> None:
    assert errors(tmp_path, THREE) == ["11:26: edges[2].target: unknown location 'q9'; known: q0, q1, q3"]


def test_unknown_edge_source_and_initial_location(tmp_path: Path) -> None:
    text = THREE.replace("source: q1", "source: qq").replace("location: q0", "location: q7")
    assert errors(tmp_path, text) == [
        "10:14: edges[1].source: unknown location 'qq'; known: q0, q1, q3",
        "11:26: edges[2].target: unknown location 'q9'; known: q0, q1, q3",
        "12:21: initial.location: unknown location 'q7'; known: q0, q1, q3",
    ]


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


def test_top_level_must_be_a_mapping(tmp_path: Path) -> None:
    assert errors(tmp_path, "- a\n- b\n") == [
        "1:1: (top level): expected a mapping of spec sections, got list"]


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(SpecError) as info:
        load_spec(tmp_path / "missing.yaml")
    assert info.value.errors == [f"{tmp_path / 'missing.yaml'}: cannot read spec: No such file or directory"]


def test_malformed_yaml_through_the_loader(tmp_path: Path) -> None:
    (line,) = errors(tmp_path, "name: x\nlocations:\n  a: {flow: {x: 1}\n")
    assert line.startswith("4:1: malformed YAML: expected ',' or '}'")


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


def test_initial_state_outside_the_invariant(tmp_path: Path) -> None:
    assert errors(tmp_path, BALL.replace("x: 1.0, v: 0.0", "x: -1.0, v: 1.0")) == [
        "11:34: initial.state: the initial state violates the invariant of location 'fall' (x >= 0) and no "
        "edge is enabled"
    ]


def test_initial_state_outside_the_invariant_but_an_edge_leaves(tmp_path: Path) -> None:
    spec = load(tmp_path, BALL.replace("x: 1.0, v: 0.0", "x: -1.0, v: -1.0"))
    assert spec.automaton.initial_state["x"] == -1.0


def test_names_duplicate_reserved_invalid_and_clashing(tmp_path: Path) -> None:
    text = BALL.replace("variables: [x, v]", "variables: [x, v, x, pi, 2a, e]").replace(
        "state: {x: 1.0, v: 0.0}", "state: {x: 1.0, v: 0.0, pi: 0, 2a: 0, e: 0}")
    out = errors(tmp_path, text)
    assert out[:4] == [
        "3:19: variables[2]: duplicate variable 'x'",
        "3:22: variables[3]: variable 'pi' is reserved (reserved names: abs, acos, asin, atan, atan2, cos, "
        "cosh, exp, log, max, min, pi, sign, sin, sinh, sqrt, t, tan, tanh)",
        "3:26: variables[4]: variable '2a' is not a valid name (letters, digits and '_', not starting with "
        "a digit or '_')",
        "3:30: variables[5]: variable 'e' is already a parameter",
    ]


def test_negative_t_end(tmp_path: Path) -> None:
    assert errors(tmp_path, BALL.replace("t_end: 10", "t_end: -1")) == [
        "12:21: simulation.t_end: t_end must be finite and >= t0=0.0, got -1.0"]
    assert errors(tmp_path, BALL, t_end=-2.0) == [
        "12:21: simulation.t_end: t_end must be finite and >= t0=0.0, got -2.0 (from --t-end)"]


def test_several_errors_across_sections_at_once(tmp_path: Path) -> None:
    out = errors(tmp_path, THREE.replace("labels: [a]", "labels: [a]\nsimulation: {metod: Euler}").replace(
        "{flow: {x: 1}}\n  q3", "{flow: {x: 1}, bad: 1}\n  q3").replace("guard: x >= 2", "guard: x >== 2"))
    assert out[0].startswith("4:14: simulation.metod: unknown key 'metod'; allowed keys: atol, euler_dt,")
    assert out[1].startswith("7:22: locations.q1.bad: unknown key 'bad'")
    assert out[2].startswith("11:37: edges[1].guard: expression 'x >== 2' does not parse")
    assert out[3] == "12:26: edges[2].target: unknown location 'q9'; known: q0, q1, q3"
    assert len(out) == 4


# -- overrides, signals, inputs, algebraic ------------------------------------------------


def test_overrides_and_t_end(tmp_path: Path) -> None:
    spec = load(tmp_path, BALL, overrides={"e": "0.5", "x": "2", "simulation.method": "RK23"}, t_end=3.0)
    assert spec.automaton.parameters["e"] == 0.5
    assert spec.automaton.initial_state["x"] == 2.0
    assert spec.options.method == "RK23" and spec.options.t_end == 3.0
    assert spec.document["parameters"]["e"] == 0.5


def test_bad_override_value_is_located_and_attributed(tmp_path: Path) -> None:
    assert errors(tmp_path, BALL, overrides={"e": "abc"}) == [
        "2:26: parameters.e: expected a number, got 'abc' (value from --set e=abc)"]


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


def test_signal_may_not_use_a_later_signal(tmp_path: Path) -> None:
    out = errors(tmp_path, BALL.replace("labels:", "signals: {a: b, b: x}\nlabels:"))
    assert out == ["4:14: signals.a: expression 'b': unknown name 'b'; known names: e, g, pi, t, v, x"]


# -- plug-ins --------------------------------------------------------------------------------


class FakePlugin:
    name = "fake"
    sections: Mapping[str, str] = {"robot": "a robot"}

    def __init__(self, mode: str) -> None:
        self.mode = mode
        self.context: PluginContext | None = None

    def build(self, context: PluginContext) -> HybridAutomaton | None:
        self.context = context
        if self.mode == "issue":
            value = context.document["robot"]["links"][1]
            context.issue(("robot", "links", 1), f"link length must be positive, got {value}")
            return None
        if self.mode == "none":
            return None
        a = float(context.document["robot"]["a"])
        return HybridAutomaton("fake", ("q",), (location_from_text("s", {"q": str(a)}),), (), "s", {"q": 0.0})


@pytest.fixture
def fake(monkeypatch: pytest.MonkeyPatch) -> dict[str, FakePlugin]:
    made: dict[str, FakePlugin] = {}

    def loader(name: str) -> FakePlugin:
        if name not in ("fake", "fake_issue", "fake_none"):
            from hybrid_automata.errors import PluginError

            raise PluginError(f"unknown plug-in {name!r}; installed plug-ins: fake")
        made[name] = FakePlugin({"fake": "ok", "fake_issue": "issue", "fake_none": "none"}[name])
        return made[name]

    monkeypatch.setattr(build_module, "load_plugin", loader)
    return made


PLUGGED = """\
name: plugged
plugin: fake
robot: {a: 2.5, links: [1.0, -2.0]}
simulation: {t_end: 1}
verify: {properties: [{always: "q >= 0"}]}
"""


def test_plugin_builds_the_automaton_without_generic_sections(tmp_path: Path, fake: dict) -> None:
    spec = load(tmp_path, PLUGGED, overrides={"robot.a": "3"})
    assert spec.plugin is fake["fake"]
    assert spec.automaton.location("s").flow_text() == {"q": "3.0"}
    assert spec.options.t_end == 1
    assert spec.document["verify"] == {"properties": [{"always": "q >= 0"}]}
    ctx = fake["fake"].context
    assert ctx is not None and ctx.generic["simulation"]["t_end"] == 1
    assert ctx.locate(("robot", "links", 1)) == (3, 30)


def test_plugin_issues_are_reported_with_positions(tmp_path: Path, fake: dict) -> None:
    assert errors(tmp_path, PLUGGED.replace("plugin: fake", "plugin: fake_issue")) == [
        "3:30: robot.links[1]: link length must be positive, got -2.0"]


def test_plugin_returning_none_needs_the_generic_sections(tmp_path: Path, fake: dict) -> None:
    out = errors(tmp_path, PLUGGED.replace("plugin: fake", "plugin: fake_none"))
    assert out[0] == "1:1: (top level): missing required key 'variables' (required unless a plug-in builds " \
        "the automaton)"


def test_unknown_plugin(tmp_path: Path, fake: dict) -> None:
    assert errors(tmp_path, PLUGGED.replace("plugin: fake", "plugin: nope")) == [
        "2:9: plugin: unknown plug-in 'nope'; installed plug-ins: fake"]


def test_plugin_sections_are_listed_as_allowed(tmp_path: Path, fake: dict) -> None:
    (line,) = errors(tmp_path, PLUGGED + "robt: 1\n")
    assert line.startswith("6:1: robt: unknown key 'robt'; allowed keys: components, description, edges, ")
    assert ", robot, " in line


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


def test_a_spec_parsed_once_is_handed_out_fresh_for_each_load(tmp_path: Path) -> None:
    """load_spec memoises the parsed text; overrides of one load never leak into the next,
    and an edited file is parsed again."""
    from hybrid_automata.spec import load_spec

    spec = tmp_path / "ball.yaml"
    spec.write_text(
        "name: ball\nparameters: {g: 9.81}\nvariables: [x, v]\n"
        "locations:\n  fall:\n    flow: {x: v, v: -g}\n    invariant: x >= 0\n"
        "initial: {location: fall, state: {x: 1.0, v: 0.0}}\n"
    )
    first = load_spec(spec, overrides={"g": "1.5", "x": "3"})
    second = load_spec(spec)
    assert first.automaton.parameters["g"] == 1.5 and first.automaton.initial_state["x"] == 3.0
    assert second.automaton.parameters["g"] == 9.81 and second.automaton.initial_state["x"] == 1.0
    spec.write_text(spec.read_text().replace("g: 9.81", "g: 3.0"))
    assert load_spec(spec).automaton.parameters["g"] == 3.0
