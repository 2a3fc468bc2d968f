"""Baselines run through the framework's simulator: tracking away from singularities, and
what each one does at the 2P4R's θ2 = 0."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from hybrid_automata.spec import load_spec
from singularity_avoidance.analysis import case_study_of
from singularity_avoidance.baselines.compare import BASELINES, CompareOptions, default_epsilon, run_baseline
from singularity_avoidance.baselines.metrics import RunSeries

ROOT = Path(__file__).resolve().parents[3]
RAIL_3R = Path(__file__).resolve().parent / "data" / "rail_3r.yaml"
FIG3 = ROOT / "specs" / "fig3_three_states.yaml"


def _run(spec_path: Path, method: str, t_end: float, **overrides: object) -> RunSeries:
    spec = load_spec(spec_path, overrides=overrides or None)
    cs = case_study_of(spec.automaton)
    sim = spec.options.with_changes(t_end=t_end)
    series, _ = run_baseline(method, cs, sim, cs.name, CompareOptions())
    return series


@pytest.mark.parametrize("method", BASELINES)
def test_each_baseline_tracks_away_from_singularities_other_robot(method: str) -> None:
    m = _run(RAIL_3R, method, 2.0).metrics
    assert m["termination"]["cause"] == "t_end"
    assert m["max_position_error_m"] < 1e-9
    assert m["max_orientation_error_rad"] < 1e-9
    assert m["max_damping"] == 0.0


@pytest.mark.parametrize("method", BASELINES)
def test_each_baseline_tracks_on_the_2p4r_before_the_singularity(method: str) -> None:
    """The case study's own task over its first 3 s: θ2 goes from −1.39 to about −0.9."""
    m = _run(FIG3, method, 3.0).metrics
    assert m["termination"]["cause"] == "t_end"
    assert m["max_position_error_m"] < 1e-9
    assert abs(m["final_posture"]["q2"]) > 0.5


@pytest.fixture(scope="module")
def fixed_run() -> RunSeries:
    return _run(FIG3, "fixed state", 8.0)


def test_fixed_state_fails_at_theta2_zero(fixed_run: RunSeries) -> None:
    m = fixed_run.metrics
    assert m["termination"]["cause"] in ("solver_failure", "non_finite")
    assert 5.0 < m["termination"]["t"] < 8.0
    assert abs(m["final_posture"]["q2"]) < 1e-3  # at the singularity
    assert m["min_det_active"] < 1e-3
    assert m["peak_joint_rate"] > 1e3  # the rates blow up
    assert m["peak_joint"] in ("q1", "q2", "q3")
    assert m["initial_primaries_at_rest_until_s"] == pytest.approx(m["t_final_s"])  # base held


def test_dls_keeps_rates_bounded_through_the_singular_region() -> None:
    m = _run(FIG3, "DLS", 8.0).metrics
    assert m["termination"]["cause"] == "t_end"
    assert m["peak_joint_rate"] < 3.0
    assert m["max_damping"] > 0.0
    assert m["max_position_error_m"] > 1e-3  # the damping (and the reach) costs tracking


def test_default_epsilon_is_the_vicinity_sigma_min() -> None:
    cs = case_study_of(load_spec(FIG3).automaton)
    assert 0.0 < default_epsilon(cs, "sigma") < 1.0
    # |det J_s(q_sv)| = a1 a2 |sin 0.78|
    assert default_epsilon(cs, "manipulability") == pytest.approx(5.0 * abs(math.sin(0.78)))


def test_baselines_are_shared_only_between_specs_with_the_same_task() -> None:
    from singularity_avoidance.baselines.compare import compare

    same = load_spec(RAIL_3R)
    other = load_spec(RAIL_3R, overrides={"task.moves.0.displacement": "-0.1"})
    options = CompareOptions(t_end=0.5, per_segment=50, hybrid_analysis=False)
    rows = compare([same, load_spec(RAIL_3R), other], options, log=lambda _: None).rows
    assert [r["method"] for r in rows] == ["hybrid"] * 3 + [*BASELINES, *BASELINES]
    assert all(r["scenarios"] == ["rail_3r", "rail_3r"] for r in rows[3:6])
    assert all(r["scenarios"] == ["rail_3r"] for r in rows[6:])
