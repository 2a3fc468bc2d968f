"""``hybrid verify`` options of STL, guided search and Dask, run in-process through the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import FALSE_PROPERTY, TRUE_PROPERTIES, X_CRITICAL, write_ball
from hybrid_automata.cli import main


def test_guided_search_refutes_and_reports(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = write_ball(tmp_path, TRUE_PROPERTIES + FALSE_PROPERTY, examples=6)
    code = main(["verify", str(spec), "--search", "guided", "--seed", "1", "--json", "-"])
    assert code == 1
    report = json.loads(capsys.readouterr().out)
    cx = report["properties"][-1]["counterexample"]
    assert report["properties"][-1]["holds"] is False and X_CRITICAL < cx["initial"]["x"] <= 3.0
    assert [p["holds"] for p in report["properties"][:-1]] == [True, True, True]


def test_stl_property_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    props = ('    - {name: up early, stl: "always[0, 0.2] (x >= 0.3)"}\n'
             '    - {name: in fall, stl: "always (in(fall))"}\n')
    spec = write_ball(tmp_path, props, examples=5)
    code = main(["verify", str(spec), "--json", "-"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0, report
    assert [p["kind"] for p in report["properties"]] == ["stl", "stl"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--dask", "local:0"], "--dask local:N needs N >= 1"),
        (["--dask", "local", "--jobs", "2"], "--jobs and --dask exclude each other"),
    ],
)
def test_invalid_options_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str],
                                message: str) -> None:
    spec = write_ball(tmp_path, TRUE_PROPERTIES, examples=2)
    assert main(["verify", str(spec), *args]) == 2
    assert message in capsys.readouterr().err


def test_bad_stl_formula_exit_2_with_position(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = write_ball(tmp_path, '    - {name: s, stl: "always[0,1] (x >= 0) until"}\n', examples=2)
    assert main(["verify", str(spec)]) == 2
    err = capsys.readouterr().err
    line = next(i for i, t in enumerate(spec.read_text().splitlines(), 1) if "until" in t)
    col = spec.read_text().splitlines()[line - 1].index('"always') + 2 + len("always[0,1] (x >= 0) until")
    assert f"{spec}:{line}:{col}: verify.properties[0].stl:" in err and "end of formula" in err
    assert "Traceback" not in err
