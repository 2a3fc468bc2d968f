"""``hybrid diagram SPEC`` without ``-o`` writes ``<spec stem>.svg`` (or ``.<format>``) in the
current directory; unwritable outputs are invalid input (exit 2) checked before the spec."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from hybrid_automata import cli

SPECS = Path(__file__).resolve().parents[3] / "specs"


def test_without_output_writes_the_stem_svg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["diagram", str(SPECS / "thermostat.yaml")]) == 0
    assert capsys.readouterr().out.strip() == "wrote thermostat.svg"
    assert ET.parse(tmp_path / "thermostat.svg").getroot().tag.endswith("svg")
    assert cli.main(["diagram", str(SPECS / "thermostat.yaml"), "--format", "dot"]) == 0
    assert (tmp_path / "thermostat.dot").read_text().startswith("digraph")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thermostat.dot", "thermostat.svg"]


def test_unwritable_output_is_checked_before_the_spec(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    missing_spec = tmp_path / "no-such-spec.yaml"
    assert cli.main(["diagram", str(missing_spec), "-o", "/proc/nope/x.svg"]) == 2
    err = capsys.readouterr().err
    assert "-o /proc/nope/x.svg: cannot write" in err and "no-such-spec" not in err
