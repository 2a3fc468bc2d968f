"""The cfg's forbidden set becomes a verify property over the initial box."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ..network.cli_inprocess import run
from .helpers import DATA


def test_verify_finds_the_forbidden_set(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "tanks.yaml"
    xml, cfg = DATA / "ticking_tanks.xml", DATA / "ticking_tanks.cfg"
    assert run(capsys, "import", "spaceex", str(xml), "--cfg", str(cfg), "-o", str(spec))[0] == 0
    report = tmp_path / "report.json"
    # forbidden: h1 >= 3 | ...; h1 starts in [0.5, 1.5] and fills 2 units before the first tick,
    # so points above 1.0 reach it (the box centre touches it at t = 2).
    code, out, err = run(capsys, "verify", str(spec), "--examples", "10", "--json", str(report))
    assert code == 1, out + err
    text = report.read_text()
    assert "forbidden set is never reached" in text
    assert json.loads(text)  # a JSON report
    safe = tmp_path / "safe.yaml"
    safe.write_text(spec.read_text().replace("- 0.5\n    - 1.5", "- 0.5\n    - 0.9"))
    assert "0.9" in safe.read_text()
    code, out, err = run(capsys, "verify", str(safe), "--examples", "10")
    assert code == 0, out + err


def test_network_specs_validate_against_the_json_schema(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    import yaml

    from hybrid_automata.spec import SCHEMA_FILE

    spec = tmp_path / "tanks.yaml"
    assert (
        run(
            capsys,
            "import",
            "spaceex",
            str(DATA / "ticking_tanks.xml"),
            "--cfg",
            str(DATA / "ticking_tanks.cfg"),
            "-o",
            str(spec),
        )[0]
        == 0
    )
    schema = json.loads(SCHEMA_FILE.read_text())
    tick = Path(__file__).parents[1] / "network" / "data" / "tick_network.yaml"
    for path in (spec, tick):
        jsonschema.validate(yaml.safe_load(path.read_text()), schema)
