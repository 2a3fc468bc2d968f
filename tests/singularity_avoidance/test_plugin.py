"""The spec plug-in: case-study specs load, and every bad input is a located error."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from hybrid_automata.errors import SpecError
from hybrid_automata.spec import load_spec
from singularity_avoidance.analysis import case_study_of
from singularity_avoidance.plugin import PLUGIN

from .case_runs import ROOT, SPEC_FILES

FIG3 = SPEC_FILES["three_states"].read_text()

#: (name, original text, replacement, expected error lines with the file name left out). The
#: plug-in locates a problem at the offending value (for an unknown key: the value under it).
BAD = {
    "location": (
        "locations: [q0, q1, q3]          # Fig. 3",
        "locations: [q0, q1, q7]          # Fig. 3",
        ["45:23: avoidance.locations[2]: unknown state 'q7'; states: q0, q1, q2, q3",
         "50:23: avoidance.tie_break[2]: unknown location 'q3'; locations: q0, q1, q7"],
    ),
    "duration_joint": (
        "    duration: 12.0 ",
        "    durations: {q1: 5.0, elbow: 3.0}\n    duration: 12.0 ",
        ["52:33: avoidance.maneuver.durations.elbow: unknown joint 'elbow'; "
         "joints: phi, q1, q2, q3, x, y"],
    ),
    "initial_posture": (
        "q2: -1.39, q3: 0.79}",
        "q2: -0.30, q3: 0.79}",
        ["25:12: robot.initial: the initial posture gives gamma_q0 = 0.420203 < gamma_tol = 1: "
         "it violates the invariant of 'q0'"],
    ),
    "unknown_key": (
        "  clik_gain: 1.0 ",
        "  clik_gian: 1.0 ",
        ["49:14: avoidance.clik_gian: unknown key 'clik_gian'; allowed keys: accel_step, clik_gain, "
         "gamma_saf, gamma_tol, initial, locations, maneuver, recovery, switching, tie_break"],
    ),
    "unknown_maneuver_key": (
        "    alpha: source ",
        "    alpah: source ",
        ["53:12: avoidance.maneuver.alpah: unknown key 'alpah'; allowed keys: alpha, alpha_joints, "
         "duration, durations, start_acceleration"],
    ),
}


def _bad_spec(tmp_path: Path, name: str) -> Path:
    old, new, _ = BAD[name]
    assert FIG3.count(old) == 1, old
    path = tmp_path / f"{name}.yaml"
    path.write_text(FIG3.replace(old, new))
    return path


def test_case_studies_load_through_the_plugin() -> None:
    for scenario, path in SPEC_FILES.items():
        spec = load_spec(path)
        assert spec.plugin is PLUGIN
        assert spec.automaton.name == scenario
        assert spec.automaton.metadata["plugin"] == "singularity_avoidance"
        cs = case_study_of(spec.automaton)
        assert cs.posture == (1.0, 1.0, 0.0, 1.64, -1.39, 0.79)
        assert cs.types == {"q0": "initial", "q1": "type1", "q2": "type2", "q3": "type3"}
        assert spec.options.t_end == 25.0
        assert spec.options.method == "DOP853"
    assert set(PLUGIN.sections) == {"robot", "states", "task", "avoidance"}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_spec_errors_are_located_by_load_spec(tmp_path: Path, name: str) -> None:
    path = _bad_spec(tmp_path, name)
    with pytest.raises(SpecError) as info:
        load_spec(path)
    assert info.value.errors == [f"{path}:{line}" for line in BAD[name][2]]


def test_hybrid_validate_reports_every_bad_spec(tmp_path: Path) -> None:
    paths = [_bad_spec(tmp_path, name) for name in sorted(BAD)]
    exe = shutil.which("hybrid")
    cmd = [exe] if exe else [sys.executable, "-m", "hybrid_automata.cli"]
    good = [str(p) for p in SPEC_FILES.values()]
    result = subprocess.run([*cmd, "validate", *good, *map(str, paths)], capture_output=True,
                            text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 2
    assert result.stdout.splitlines() == [f"OK {p}" for p in good]
    expected = [f"{p}:{line}" for p, name in zip(paths, sorted(BAD), strict=True) for line in BAD[name][2]]
    assert result.stderr.splitlines() == expected
    assert "Traceback" not in result.stderr


def test_overrides_reach_the_case_study() -> None:
    spec = load_spec(SPEC_FILES["three_states"], overrides={
        "robot.initial.q2": "-1.45", "task.moves.0.displacement": "1.8", "avoidance.gamma_saf": "2.1"},
        t_end=15.0)
    cs = case_study_of(spec.automaton)
    assert cs.posture[4] == -1.45
    assert cs.task.moves[0].displacement == 1.8
    assert spec.automaton.parameters == {"gamma_tol": 1.0, "gamma_saf": 2.1}
    assert spec.automaton.initial_state["q2"] == -1.45
    assert spec.options.t_end == 15.0


def test_tie_break_sets_edge_priorities(tmp_path: Path) -> None:
    path = tmp_path / "tie.yaml"
    path.write_text(FIG3.replace("tie_break: [q0, q1, q3]", "tie_break: [q3, q1, q0]"))
    edges = load_spec(path).automaton.edges
    assert {(e.source, e.target): e.priority for e in edges} == {
        ("q0", "q1"): 1, ("q0", "q3"): 0, ("q1", "q0"): 2, ("q1", "q3"): 0, ("q3", "q0"): 2, ("q3", "q1"): 1}
    # Without a tie-break the order of `locations` decides.
    path.write_text(FIG3.replace("  tie_break: [q0, q1, q3]", "  # no tie-break"))
    edges = load_spec(path).automaton.edges
    assert {e.target: e.priority for e in edges} == {"q0": 0, "q1": 1, "q3": 2}


def test_shipped_verify_sections_load() -> None:
    from hybrid_automata.verify import Range, load_plan

    for path in SPEC_FILES.values():
        plan = load_plan(str(path))
        assert [(v.group, v.name, v.domain) for v in plan.varied] == [
            ("plugin", "robot.initial.q1", Range(1.4, 1.9)),
            ("plugin", "robot.initial.q2", Range(-1.7, -1.2)),
            ("plugin", "task.moves.0.displacement", Range(1.0, 2.5)),
            ("plugin", "task.moves.1.displacement", Range(1.0, 2.0)),
        ]
        assert [(p.name, p.kind) for p in plan.properties] == [
            ("joint velocities continuous", "continuous"),
            ("minimum active gamma", "always"),
            ("location invariants", "invariants"),
            ("tracking error bound", "always"),
            ("reaches t_end", "termination"),
            ("joint rates stay below 3", "always"),
            ("at most the paper's three switches", "max_jumps"),
            ("elbow passes the singular posture", "eventually"),
        ]
        assert plan.section.examples == 20 and plan.section.seed == 0
