"""Post-processing of a case-study run: the summary.json contract and the figures of merit."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hybrid_automata.spec import load_spec
from singularity_avoidance.analysis import RunAnalysis, case_study_of

from .case_runs import SPECS, CaseRun, event_run, forward_kinematics

#: The contract of issue 6: key -> type of its value.
CONTRACT: dict[str, type | tuple[type, ...]] = {
    "scenario": str,
    "switches": list,
    "max_position_error_m": float,
    "max_orientation_error_rad": float,
    "max_joint_velocity_jump": float,
    "min_active_gamma": float,
    "q2_crosses_singularity": bool,
}
SWITCH_KEYS = {"t": float, "source": str, "target": str, "label": str}


def check_summary_entry(entry: dict[str, object], scenario: str) -> None:
    """Check one ``summary.json`` entry against the contract (shared with test_reproduce): every
    contract key present with exactly its type; extra keys are allowed."""
    assert set(CONTRACT) <= set(entry), sorted(set(CONTRACT) - set(entry))
    for key, kind in CONTRACT.items():
        assert type(entry[key]) is kind, (key, type(entry[key]))
    assert entry["scenario"] == scenario
    switches = entry["switches"]
    assert isinstance(switches, list) and switches
    for s in switches:
        assert set(SWITCH_KEYS) <= set(s)  # extra keys may be added (e.g. "gamma"), never removed
        for key, kind in SWITCH_KEYS.items():
            assert type(s[key]) is kind, (key, s)
    for key in ("max_position_error_m", "max_orientation_error_rad", "max_joint_velocity_jump",
                "min_active_gamma"):
        assert math.isfinite(entry[key])  # type: ignore[arg-type]


@pytest.fixture(params=["three_states", "four_states"])
def run(request: pytest.FixtureRequest) -> CaseRun:
    return event_run(request.param)


def test_summary_contract_keys_and_types(run: CaseRun) -> None:
    summary = run.analysis.summary()
    check_summary_entry(summary, run.analysis.scenario)
    # It survives the JSON round trip unchanged (as reproduce writes it).
    assert json.loads(json.dumps(summary, allow_nan=False)) == summary


def test_summary_values_meet_the_issue(run: CaseRun) -> None:
    s = run.analysis.summary()
    assert s["max_position_error_m"] <= 1e-6
    assert s["max_orientation_error_rad"] <= 1e-6
    assert s["max_joint_velocity_jump"] <= 1e-6
    assert s["min_active_gamma"] >= 1 - 1e-6
    assert s["q2_crosses_singularity"] is True
    expected = {"three_states": ["q0", "q1", "q3", "q0"], "four_states": ["q0", "q1", "q2", "q0"]}
    assert s["sequence"] == expected[run.analysis.scenario]
    assert [(w["source"], w["target"]) for w in s["switches"]] == list(
        zip(s["sequence"], s["sequence"][1:], strict=False))
    assert [w["t"] for w in s["switches"]] == [j.t for j in run.trajectory.jumps]
    assert s["termination"]["cause"] == "t_end"


def test_switches_and_velocity_jumps_follow_the_trajectory(run: CaseRun) -> None:
    a = run.analysis
    assert len(a.velocity_jumps) == len(a.switches) == len(run.trajectory.jumps)
    assert [w["label"] for w in a.switches] == [j.label for j in run.trajectory.jumps]
    assert all(0.0 <= v <= 1e-6 for v in a.velocity_jumps)


def test_sampled_series_are_consistent(run: CaseRun) -> None:
    a = run.analysis
    n = len(a.t)
    assert a.q.shape == (n, 6) and a.qdot.shape == (n, 6) and a.pose.shape == (n, 3)
    assert a.gamma.shape == (n, len(a.states)) and len(a.location) == n
    assert np.all(np.diff(a.t) >= 0)  # hybrid-time order (equal times at jumps)
    assert np.all(np.diff(a.j) >= 0)
    # pose: the closed-form kinematics; errors: from pose and the task
    np.testing.assert_allclose(a.pose, forward_kinematics(a.q), atol=1e-12)
    e = a.pose_d - forward_kinematics(a.q)
    np.testing.assert_allclose(a.position_error, np.hypot(e[:, 0], e[:, 1]), atol=1e-14)
    np.testing.assert_allclose(a.orientation_error, np.abs(e[:, 2]), atol=1e-14)
    # γ0 = |sin q2| / sin 0.78
    np.testing.assert_allclose(a.gamma_of("q0"), np.abs(np.sin(a.q[:, 4])) / math.sin(0.78), rtol=1e-9)
    # rates: central differences of the dense output at the sampled times of every segment
    h = 1e-4
    for seg in run.trajectory.segments:
        idx = np.nonzero((a.j == seg.j) & (a.t > seg.t_start + h) & (a.t < seg.t_end - h))[0][::40]
        assert idx.size > 5
        for k in idx:
            fd = (seg.state_at(a.t[k] + h)[:6] - seg.state_at(a.t[k] - h)[:6]) / (2 * h)
            np.testing.assert_allclose(a.qdot[k], fd, atol=1e-6)


def test_min_active_gamma_ignores_the_constant_state() -> None:
    a = event_run("three_states").analysis
    rated = np.array([loc != "q3" for loc in a.location])
    assert a.summary()["min_active_gamma"] == pytest.approx(float(np.min(a.active_gamma[rated])))
    # in q3 the active γ is the constant 1 (det Ns = 1)
    np.testing.assert_allclose(a.active_gamma[~rated], 1.0)
    assert (~rated).any()


def test_crossings_of_the_initial_singularity(run: CaseRun) -> None:
    crossings = run.analysis.crossings_of_initial_singularity()
    assert crossings
    assert all(loc != "q0" for _, loc in crossings)
    assert crossings[0][1] == "q1"
    assert run.analysis.summary()["initial_singularity_crossings"][0]["location"] == "q1"


def test_case_study_of_rejects_other_automata() -> None:
    other = load_spec(SPECS / "bouncing_ball.yaml").automaton
    with pytest.raises(TypeError, match="not built by the singularity_avoidance plug-in"):
        case_study_of(other)
    assert isinstance(event_run("three_states").analysis, RunAnalysis)
