"""hybrid verify end to end: exit codes, JSON report, reproduce command, --jobs, shipped spec."""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

from cli_helpers import ROOT, SPECS, hybrid

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verify"))
from conftest import FALSE_PROPERTY, TRUE_PROPERTIES, X_CRITICAL, write_ball


def test_exit_0_when_every_property_holds(tmp_path: Path) -> None:
    spec = write_ball(tmp_path, TRUE_PROPERTIES, examples=8)
    out = tmp_path / "report.json"
    result = hybrid("verify", str(spec), "--json", str(out))
    assert result.returncode == 0, result.stderr
    report = json.loads(out.read_text())
    assert [p["holds"] for p in report["properties"]] == [True, True, True]
    assert all(p["examples"] == 8 and p["counterexample"] is None for p in report["properties"])
    assert "3 of 3 properties hold" in result.stdout


def test_exit_1_json_shape_and_the_reproduce_command_reproduces(tmp_path: Path) -> None:
    spec = write_ball(tmp_path, TRUE_PROPERTIES + FALSE_PROPERTY, examples=10)
    result = hybrid("verify", str(spec), "--seed", "2", "--json", "-")
    assert result.returncode == 1, result.stderr
    report = json.loads(result.stdout)  # the text report went to stderr
    assert "REFUTED impact speed below 6" in result.stderr
    assert set(report) >= {"properties"}
    for p in report["properties"]:
        assert set(p) >= {"name", "holds", "examples", "counterexample", "reproduce"}
        assert isinstance(p["holds"], bool) and isinstance(p["examples"], int)
    bad = report["properties"][-1]
    cx = bad["counterexample"]
    assert set(cx) >= {"parameters", "initial", "t", "location"}
    assert set(cx["parameters"]) == {"e"} and set(cx["initial"]) == {"x"}
    assert isinstance(cx["t"], float) and cx["location"] == "fall"
    assert X_CRITICAL < cx["initial"]["x"] <= 2.0

    # the reproduce command, run as printed, shows the same violation
    argv = shlex.split(bad["reproduce"])
    assert argv[:3] == ["hybrid", "simulate", str(spec)]
    run_json = tmp_path / "run.json"
    again = hybrid(*argv[1:], "--json", str(run_json))
    assert again.returncode == 0, again.stderr
    run = json.loads(run_json.read_text())
    first = run["jumps"][0]
    assert first["state_before"]["v"] < -6.0  # impact faster than 6 m/s: v >= -6 was violated
    assert first["t"] > cx["t"]  # ... from t = 6/g on, before the first impact


def test_jobs_2_same_report_as_jobs_1(tmp_path: Path) -> None:
    spec = write_ball(tmp_path, TRUE_PROPERTIES + FALSE_PROPERTY, examples=8)
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    r1 = hybrid("verify", str(spec), "--seed", "9", "--jobs", "1", "--json", str(a))
    r2 = hybrid("verify", str(spec), "--seed", "9", "--jobs", "2", "--json", str(b))
    assert r1.returncode == r2.returncode == 1
    assert a.read_text() == b.read_text()


def test_exit_2_on_invalid_input(tmp_path: Path) -> None:
    spec = write_ball(tmp_path, "    - {name: p, max_jumps: -1}\n")
    result = hybrid("verify", str(spec))
    assert result.returncode == 2
    assert f"{spec}:21:" in result.stderr and "verify.properties[0].max_jumps" in result.stderr
    assert "Traceback" not in result.stderr
    result = hybrid("verify", str(SPECS / "bouncing_ball.yaml"), "--examples", "0")
    assert result.returncode == 2 and "--examples must be a positive integer" in result.stderr
    plain = tmp_path / "plain.yaml"
    plain.write_text(spec.read_text().split("verify:")[0])
    result = hybrid("verify", str(plain))
    assert result.returncode == 2 and "no verify section" in result.stderr


def test_shipped_bouncing_ball_verify_section() -> None:
    result = hybrid("verify", "specs/bouncing_ball.yaml", "--examples", "6", "--json", "-", cwd=ROOT)
    assert result.returncode == 1, result.stderr
    report = {p["name"]: p for p in json.loads(result.stdout)["properties"]}
    assert report["energy never grows"]["holds"] and report["energy never grows"]["examples"] == 6
    assert not report["impact speed below 6 m/s"]["holds"]
    assert report["impact speed below 6 m/s"]["counterexample"]["initial"]["x"] > X_CRITICAL
