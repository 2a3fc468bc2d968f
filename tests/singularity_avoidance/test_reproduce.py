"""``hybrid reproduce`` end to end, in a subprocess: event detection and the paper's Euler."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from singularity_avoidance.reproduce import SCENARIOS, case_study_spec

from .case_runs import ROOT, SPEC_FILES
from .test_analysis import check_summary_entry

SEQUENCES = {"three_states": ["q0", "q1", "q3", "q0"], "four_states": ["q0", "q1", "q2", "q0"]}


def _has_write_figures() -> bool:
    try:
        from singularity_avoidance import figures
    except ImportError:
        return False
    return hasattr(figures, "write_figures")


def _hybrid(args: list[str], cache: Path) -> subprocess.CompletedProcess[str]:
    exe = shutil.which("hybrid")
    cmd = [exe] if exe else [sys.executable, "-m", "hybrid_automata.cli"]
    env = {**os.environ, "SINGULARITY_AVOIDANCE_CACHE_DIR": str(cache), "MPLBACKEND": "Agg"}
    return subprocess.run([*cmd, *args], capture_output=True, text=True, cwd=ROOT, env=env, timeout=600)


@pytest.fixture(scope="module")
def event_out(tmp_path_factory: pytest.TempPathFactory) -> tuple[subprocess.CompletedProcess[str], Path]:
    out = tmp_path_factory.mktemp("reproduce_event")
    return _hybrid(["reproduce", "--out", str(out), "--no-gif"], tmp_path_factory.mktemp("cache")), out


@pytest.fixture(scope="module")
def euler_out(tmp_path_factory: pytest.TempPathFactory) -> tuple[subprocess.CompletedProcess[str], Path]:
    out = tmp_path_factory.mktemp("reproduce_euler")
    args = ["reproduce", "--out", str(out), "--method", "euler", "--no-figures"]
    return _hybrid(args, tmp_path_factory.mktemp("cache")), out


def _summary(out: Path) -> list[dict[str, Any]]:
    data = json.loads((out / "summary.json").read_text())
    assert isinstance(data, list)
    return data


def test_shipped_specs_are_the_case_studies() -> None:
    assert [s.name for s in SCENARIOS] == ["three_states", "four_states"]
    for s in SCENARIOS:
        assert case_study_spec(s.spec).resolve() == SPEC_FILES[s.name].resolve()


def test_reproduce_event_driven(event_out: tuple[subprocess.CompletedProcess[str], Path]) -> None:
    result, out = event_out
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    rows = _summary(out)
    assert [r["scenario"] for r in rows] == ["three_states", "four_states"]
    for row in rows:
        check_summary_entry(row, row["scenario"])
        assert row["sequence"] == SEQUENCES[row["scenario"]]
        assert row["max_position_error_m"] <= 1e-6
        assert row["max_orientation_error_rad"] <= 1e-6
        assert row["max_joint_velocity_jump"] <= 1e-6
        assert row["min_active_gamma"] >= 1 - 1e-6
        assert row["q2_crosses_singularity"] is True
        assert row["method"] == "event"
    # the table on stdout
    for name in ("three_states", "four_states", "q0 → q1 → q3 → q0", "q0 → q1 → q2 → q0"):
        assert name in result.stdout
    assert f"wrote {out / 'summary.json'}" in result.stdout


def test_reproduce_writes_the_figures(event_out: tuple[subprocess.CompletedProcess[str], Path]) -> None:
    if not _has_write_figures():
        pytest.skip("singularity_avoidance.figures.write_figures is not available yet")
    result, out = event_out
    assert result.returncode == 0, result.stderr
    for row in _summary(out):
        figures = row["figures"]
        assert figures, row["scenario"]
        for name in figures:
            path = out / name
            assert path.is_file() and path.stat().st_size > 1000, name
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        prefix = row["scenario"]
        for kind in ("path", "gamma", "error", "arm_joints"):
            assert f"{prefix}_{kind}.png" in figures
    assert not list(out.glob("*.gif"))  # --no-gif


def test_reproduce_euler_gives_the_same_sequences_and_reports_its_error(
    euler_out: tuple[subprocess.CompletedProcess[str], Path],
    event_out: tuple[subprocess.CompletedProcess[str], Path],
) -> None:
    result, out = euler_out
    assert result.returncode == 0, result.stderr
    rows = _summary(out)
    events = {r["scenario"]: r for r in _summary(event_out[1])}
    assert not (out / "three_states_path.png").exists()  # --no-figures
    for row in rows:
        check_summary_entry(row, row["scenario"])
        assert row["method"] == "euler"
        event = events[row["scenario"]]
        assert row["sequence"] == event["sequence"] == SEQUENCES[row["scenario"]]
        assert [s["label"] for s in row["switches"]] == [s["label"] for s in event["switches"]]
        # Guards checked once per 2 ms step: the switches come late by a few steps at most.
        for s, e in zip(row["switches"], event["switches"], strict=True):
            assert 0.0 <= s["t"] - e["t"] <= 0.05
        # Its error is reported, and it is the fixed-step scheme's (orders above event detection).
        assert 1e-6 < row["max_position_error_m"] < 1e-2
        assert row["max_position_error_m"] > 100 * event["max_position_error_m"]
        assert 0 < row["max_orientation_error_rad"] < 1e-2
    assert "euler" in result.stdout


def test_reproduce_rejects_a_file_as_out(tmp_path: Path) -> None:
    target = tmp_path / "summary.json"
    target.write_text("{}")
    result = _hybrid(["reproduce", "--out", str(target), "--no-figures"], tmp_path / "cache")
    assert result.returncode == 2
    assert "exists and is not a directory" in result.stderr
    assert "Traceback" not in result.stderr
    assert target.read_text() == "{}"
