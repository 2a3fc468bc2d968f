"""hybrid schema."""

from __future__ import annotations

import json
from pathlib import Path

from cli_helpers import hybrid

from hybrid_automata.spec import SCHEMA_FILE, spec_json_schema


def test_schema_prints_the_json_schema() -> None:
    result = hybrid("schema")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == spec_json_schema()
    assert result.stdout == SCHEMA_FILE.read_text()


def test_schema_output_file(tmp_path: Path) -> None:
    out = tmp_path / "s.json"
    assert hybrid("schema", "-o", str(out)).returncode == 0
    assert json.loads(out.read_text())["title"] == "hybrid automaton spec"
