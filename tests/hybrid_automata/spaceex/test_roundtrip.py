"""``export`` then ``import`` simulates identically for every spec of specs/ SpaceEx can
express; the robot specs (built by a plug-in from Python callables) cannot be exported."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybrid_automata.network import ProductAutomaton, simulate_network
from hybrid_automata.simulate import simulate
from hybrid_automata.spaceex import parse_cfg, parse_model
from hybrid_automata.spaceex.exporter import ExportError, export_cfg, export_xml
from hybrid_automata.spec import load_spec
from tests.hybrid_automata.commands.cli_helpers import hybrid

from ..network.cli_inprocess import run
from .helpers import DATA, import_spec

ROOT = Path(__file__).resolve().parents[3]
SPECS = sorted((ROOT / "specs").glob("*.yaml"))
EXPRESSIBLE = [p for p in SPECS if "plugin:" not in p.read_text()]


PLUGIN = [p for p in SPECS if p not in EXPRESSIBLE]


def test_the_shipped_examples_are_expressible() -> None:
    assert {p.stem for p in EXPRESSIBLE} >= {"bouncing_ball", "thermostat", "water_tanks"}


@pytest.mark.parametrize("path", EXPRESSIBLE, ids=[p.stem for p in EXPRESSIBLE])
def test_export_import_simulates_identically(path: Path, tmp_path: Path) -> None:
    spec = load_spec(path)
    xml, cfg = tmp_path / "m.xml", tmp_path / "m.cfg"
    xml.write_text(export_xml(spec.automaton, spec.options))
    cfg.write_text(export_cfg(spec.automaton, spec.options))
    parse_model(xml.read_bytes(), str(xml))  # well-formed for the reader
    parse_cfg(cfg.read_text())
    back, _ = import_spec(xml, cfg, tmp_path)
    assert back.network is not None
    original = simulate(spec.automaton, spec.options)
    again = simulate_network(ProductAutomaton(back.network), back.options)
    assert back.options.t_end == spec.options.t_end and back.options.rtol == spec.options.rtol
    assert len(again.jumps) == len(original.jumps) > 0
    for a, b in zip(original.jumps, again.jumps, strict=True):
        assert (a.source, a.target, a.label) == (b.source, b.target, b.label)
        assert b.t == pytest.approx(a.t, abs=1e-12)
        assert b.state_after == pytest.approx(a.state_after, abs=1e-12)
    assert again.termination.cause == original.termination.cause


@pytest.mark.parametrize("path", PLUGIN, ids=[p.stem for p in PLUGIN])
def test_plugin_specs_are_refused_with_a_reason(
    path: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run(capsys, "export", "spaceex", str(path), "-o", str(tmp_path / "x.xml"))
    assert code == 2
    assert "plug-in builds this automaton with Python callables" in err
    assert not (tmp_path / "x.xml").exists()


@pytest.mark.parametrize(
    ("flow", "invariant", "message"),
    [
        ("sin(t)", "x <= 1", "uses the time t, which SpaceEx does not have"),
        ("abs(x)", "x <= 1", r"the function abs\(\) has no SpaceEx counterpart"),
        ("1", "x <= 1 or x >= 2", "a disjunction \\('or'\\) cannot be written"),
        ("1", "x != 1", "SpaceEx conditions cannot say '!='"),
    ],
)
def test_inexpressible_constructs_are_named(flow: str, invariant: str, message: str, tmp_path: Path) -> None:
    spec = tmp_path / "s.yaml"
    spec.write_text(
        f"name: s\nvariables: [x]\nlocations:\n  a: {{flow: {{x: '{flow}'}}, invariant: '{invariant}'}}\n"
        "initial: {location: a, state: {x: 0}}\n"
    )
    with pytest.raises(ExportError, match=message):
        export_xml(load_spec(spec).automaton)


def test_cli_round_trip(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    xml, cfg, back = tmp_path / "t.xml", tmp_path / "t.cfg", tmp_path / "t.yaml"
    spec = str(ROOT / "specs" / "thermostat.yaml")
    code, _, err = run(capsys, "export", "spaceex", spec, "-o", str(xml), "--cfg", str(cfg))
    assert code == 0, err
    code, _, err = run(capsys, "import", "spaceex", str(xml), "--cfg", str(cfg), "-o", str(back))
    assert code == 0, err
    flat = tmp_path / "flat.yaml"
    assert run(capsys, "flatten", str(back), "-o", str(flat))[0] == 0
    original = load_spec(ROOT / "specs" / "thermostat.yaml")
    a = simulate(original.automaton, original.options)
    loaded = load_spec(flat)
    b = simulate(loaded.automaton, loaded.options)
    assert [j.t for j in b.jumps] == pytest.approx([j.t for j in a.jumps], abs=1e-12)


def test_installed_command_reports_file_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text("<sspaceex>\n<component id='c'>\n")
    result = hybrid("import", "spaceex", str(bad), "-o", str(tmp_path / "x.yaml"))
    assert result.returncode == 2 and result.stderr.startswith(f"{bad}:3: malformed XML")
    assert not (tmp_path / "x.yaml").exists()


def test_urgent_locations_and_forced_edges_survive_the_round_trip(tmp_path: Path) -> None:
    spec, _ = import_spec(DATA / "urgent_step.xml", DATA / "urgent_step.cfg", tmp_path)
    flat = spec.automaton
    xml, cfg = tmp_path / "again.xml", tmp_path / "again.cfg"
    xml.write_text(export_xml(flat, spec.options))
    cfg.write_text(export_cfg(flat, spec.options))
    assert "<flow>false</flow>" in xml.read_text() and "asap" not in xml.read_text()
    again, _ = import_spec(xml, cfg, tmp_path)
    a = simulate(flat, spec.options)
    b = simulate(again.automaton, again.options)
    assert [(j.t, j.source, j.target) for j in a.jumps] == [(j.t, j.source, j.target) for j in b.jumps]
    assert a.jumps[0].t == pytest.approx(1.0, abs=1e-9)  # still forced by the invariant
