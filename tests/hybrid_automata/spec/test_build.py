"""Loading a spec file: the shipped examples, the loader's own errors (unreadable file,
malformed YAML, initial state, t_end), overrides, plug-ins and the memoised parse."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import pytest
from spec_loading import BALL, errors, load

from hybrid_automata.errors import SpecError
from hybrid_automata.model import HybridAutomaton, location_from_text
from hybrid_automata.plugins import PluginContext
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import build as build_module
from hybrid_automata.spec import load_spec

ROOT = Path(__file__).resolve().parents[3]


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


# -- errors of the loader ------------------------------------------------------------------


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


def test_initial_state_outside_the_invariant(tmp_path: Path) -> None:
    assert errors(tmp_path, BALL.replace("x: 1.0, v: 0.0", "x: -1.0, v: 1.0")) == [
        "11:34: initial.state: the initial state violates the invariant of location 'fall' (x >= 0) and no "
        "edge is enabled"
    ]


def test_initial_state_outside_the_invariant_but_an_edge_leaves(tmp_path: Path) -> None:
    spec = load(tmp_path, BALL.replace("x: 1.0, v: 0.0", "x: -1.0, v: -1.0"))
    assert spec.automaton.initial_state["x"] == -1.0


def test_negative_t_end(tmp_path: Path) -> None:
    assert errors(tmp_path, BALL.replace("t_end: 10", "t_end: -1")) == [
        "12:21: simulation.t_end: t_end must be finite and >= t0=0.0, got -1.0"]
    assert errors(tmp_path, BALL, t_end=-2.0) == [
        "12:21: simulation.t_end: t_end must be finite and >= t0=0.0, got -2.0 (from --t-end)"]


# -- overrides ----------------------------------------------------------------------------


def test_overrides_and_t_end(tmp_path: Path) -> None:
    spec = load(tmp_path, BALL, overrides={"e": "0.5", "x": "2", "simulation.method": "RK23"}, t_end=3.0)
    assert spec.automaton.parameters["e"] == 0.5
    assert spec.automaton.initial_state["x"] == 2.0
    assert spec.options.method == "RK23" and spec.options.t_end == 3.0
    assert spec.document["parameters"]["e"] == 0.5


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
