"""Initial sets: box centre, the location whose invariant holds, sampling, verify ranges."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hybrid_automata.errors import InvalidInitialStateError, SpecError
from hybrid_automata.initial_sets import initial_vary_ranges, sample_initial, verify_data_with_initial_box
from hybrid_automata.spec import load_spec

from .cli_inprocess import run

SPEC = """\
name: two-rooms
variables: [x, y]
locations:
  cold: {flow: {x: -1, y: 0}, invariant: x <= 0}
  warm: {flow: {x: 1, y: 0}, invariant: x >= 0}
edges:
  - {source: cold, target: warm, guard: x >= 0}
  - {source: warm, target: cold, guard: x <= 0}
initial:
  state: {y: 3}
  box: {x: [-1.0, 3.0]}
simulation: {t_end: 1}
"""


def write(tmp_path: Path, text: str = SPEC) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return path


def test_box_centre_and_first_location_whose_invariant_holds(tmp_path: Path) -> None:
    m = load_spec(write(tmp_path)).automaton
    assert m.initial_state == {"x": 1.0, "y": 3.0}
    assert m.initial_location == "warm"  # 'cold' needs x <= 0
    assert m.initial_set is not None and m.initial_set.box == {"x": (-1.0, 3.0)}
    assert initial_vary_ranges(m) == {"x": [-1.0, 3.0]}


def test_candidate_locations_are_tried_in_order(tmp_path: Path) -> None:
    text = SPEC.replace("  box: {x: [-1.0, 3.0]}", "  box: {x: [-1.0, 0.0]}\n  locations: [warm, cold]")
    m = load_spec(write(tmp_path, text)).automaton
    assert m.initial_state["x"] == -0.5 and m.initial_location == "cold"


def test_no_location_holds_is_an_error(tmp_path: Path) -> None:
    text = SPEC.replace("  box: {x: [-1.0, 3.0]}", "  box: {x: [1.0, 3.0]}\n  locations: [cold]")
    with pytest.raises(SpecError, match="no initial location: the invariant of none of cold holds"):
        load_spec(write(tmp_path, text))


def test_samples_are_seeded_inside_the_box_with_their_location(tmp_path: Path) -> None:
    m = load_spec(write(tmp_path)).automaton
    a, b = sample_initial(m, 20, seed=3), sample_initial(m, 20, seed=3)
    assert a == b and a != sample_initial(m, 20, seed=4)
    for loc, state in a:
        assert -1.0 <= state["x"] <= 3.0 and state["y"] == 3.0
        assert loc == ("cold" if state["x"] <= 0 else "warm")
    assert {loc for loc, _ in a} == {"cold", "warm"}


def test_sampling_needs_a_box(tmp_path: Path) -> None:
    m = load_spec(
        write(
            tmp_path,
            SPEC.replace("  box: {x: [-1.0, 3.0]}", "  location: cold\n").replace("{y: 3}", "{x: 0, y: 3}"),
        )
    ).automaton
    with pytest.raises(InvalidInitialStateError, match="no initial box"):
        sample_initial(m, 2, 0)


def test_verify_varies_over_the_box_unless_told_otherwise(tmp_path: Path) -> None:
    m = load_spec(write(tmp_path)).automaton
    assert verify_data_with_initial_box({"properties": []}, m)["vary"] == {"initial": {"x": [-1.0, 3.0]}}
    own = {"vary": {"initial": {"x": [0, 1]}}, "properties": []}
    assert verify_data_with_initial_box(own, m) is own


def test_simulate_sample_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = write(tmp_path)
    out, csv = tmp_path / "runs.json", tmp_path / "run.csv"
    args = ["simulate", str(spec), "--sample", "3", "--seed", "1", "--json", str(out), "--csv", str(csv)]
    code, stdout, err = run(capsys, *args)
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert len(doc["samples"]) == 3
    for i, sample in enumerate(doc["samples"]):
        assert sample["run"]["segments"][0]["location"] == sample["initial_location"]
        assert (tmp_path / f"run_{i}.csv").exists()
    assert stdout.count("sample ") == 3


NETWORK = """\
name: rooms-net
variables: [x, c]
components:
  room:
    variables: [x]
    locations:
      cold: {flow: {x: -1}, invariant: x <= 0}
      warm: {flow: {x: 1}, invariant: x >= 0}
    edges:
      - {source: cold, target: warm, guard: x >= 0}
      - {source: warm, target: cold, guard: x <= 0}
  clock:
    variables: [c]
    locations: {run: {flow: {c: 1}}}
network:
  r: {component: room, bind: {x: x}}
  k: {component: clock, bind: {c: c}}
initial:
  state: {c: 0}
  box: {x: [-1.0, 3.0]}
simulation: {t_end: 1}
"""


def test_network_simulate_loads_only_the_initial_location(tmp_path: Path) -> None:
    path = write(tmp_path, NETWORK)
    stub = load_spec(path, flatten_network=False)
    assert [loc.name for loc in stub.automaton.locations] == ["warm"]  # x = 1 at the centre
    assert [loc.name for loc in load_spec(path).automaton.locations] == ["warm", "cold"]


def test_network_samples_choose_their_location(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "runs.json"
    code, _, err = run(
        capsys, "simulate", str(write(tmp_path, NETWORK)), "--sample", "12", "--json", f"{out}"
    )
    assert code == 0, err
    samples = json.loads(out.read_text())["samples"]
    for s in samples:
        assert s["initial_location"] == ("cold" if s["initial_state"]["x"] <= 0 else "warm")
    assert {s["initial_location"] for s in samples} == {"cold", "warm"}
    explicit = NETWORK.replace("  state: {c: 0}", "  location: {r: warm}\n  state: {c: 0}")
    code, _, err = run(
        capsys, "simulate", f"{write(tmp_path, explicit)}", "--sample", "12", "--json", f"{out}"
    )
    assert code == 0, err
    assert {s["initial_location"] for s in json.loads(out.read_text())["samples"]} == {"warm"}


def test_a_named_location_is_where_every_sample_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = write(tmp_path, SPEC.replace("  state: {y: 3}", "  location: warm\n  state: {y: 3}"))
    out = tmp_path / "runs.json"
    assert run(capsys, "simulate", str(spec), "--sample", "8", "--json", str(out))[0] == 0
    samples = json.loads(out.read_text())["samples"]
    assert {s["initial_location"] for s in samples} == {"warm"}
    assert min(s["initial_state"]["x"] for s in samples) < 0  # some start outside warm's invariant...
    for s in samples:  # ...and leave it at once through the enabled edge warm -> cold
        if s["initial_state"]["x"] < 0:
            assert s["run"]["jumps"][0]["t"] == 0.0 and s["run"]["jumps"][0]["target"] == "cold"
