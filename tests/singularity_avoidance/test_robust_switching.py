"""The robust switching options (docs/robust-switching.md) against the paper's rule.

* the defaults are the paper's rule: same guards, no extra parameter, quintics from the
  current acceleration;
* a cascade start: at a corner of the widened ranges the paper's rule switches q0 ↔ q1 with
  joint rates growing past 3; with ``maneuver.start_acceleration: zero`` (and the robust
  specs) the same task runs with a handful of switches and rates below 1;
* ``start_acceleration: zero`` starts the quintics at the current velocity (so the joint
  velocities stay continuous) with a0 = 0;
* the hysteresis rule enables exactly the admissible target of largest γ whenever an
  invariant fails (a property over random γ values), and never re-enters below γ_entry;
* the robust specs keep the paper's nominal switch sequences.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid_automata.expressions import Condition, condition_text, evaluate_condition, parse_condition
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec
from hybrid_automata.trajectory import Trajectory
from singularity_avoidance.analysis import case_study_of
from singularity_avoidance.avoidance import AvoidanceDynamics
from singularity_avoidance.config import AvoidanceSpec
from singularity_avoidance.switching import SwitchingRule

from .case_runs import SPEC_FILES

ROOT = Path(__file__).resolve().parents[2]
ROBUST = {"three_states": ROOT / "specs" / "fig3_robust.yaml",
          "four_states": ROOT / "specs" / "fig2_robust.yaml"}
#: A corner of the widened ranges where the paper's rule cascades (docs/verification.md).
CASCADE = {"robot.initial.q1": "1.4", "robot.initial.q2": "-1.7",
           "task.moves.0.displacement": "2.5", "task.moves.1.displacement": "2.0"}
ROBUST_OPTIONS = {"avoidance.maneuver.start_acceleration": "zero", "avoidance.maneuver.duration": "14"}
CASCADE_T_END = 21.7  # s: the paper's rule has switched 5 times by then, rates above 10


def _peak(path: Path, overrides: dict[str, str], t_end: float) -> tuple[Trajectory, float]:
    spec = load_spec(path, overrides=overrides, t_end=t_end)
    traj = simulate(spec.automaton, spec.options)
    dyn = AvoidanceDynamics(case_study_of(spec.automaton))
    peak = 0.0
    for seg in traj.segments:
        for t in np.union1d(seg.ts, np.linspace(seg.t_start, seg.t_end, 50)):
            rates = dyn.joint_rates(seg.location, float(t), seg.state_at(float(t)))
            peak = max(peak, float(np.max(np.abs(rates))))
    return traj, peak


def test_defaults_are_the_papers_rule() -> None:
    cfg = AvoidanceSpec(locations=["q0"])
    assert cfg.maneuver.start_acceleration == "current"
    assert cfg.switching.entry_margin is None
    automaton = load_spec(SPEC_FILES["three_states"]).automaton
    assert set(automaton.parameters) == {"gamma_tol", "gamma_saf"}
    rule = SwitchingRule.of(["q0", "q1", "q3"], lambda s: s == "q3", None)
    assert rule.guard("q0", "q1") == "gamma_q0 < gamma_tol and gamma_q1 >= gamma_q3"
    assert rule.guard("q3", "q0") == "gamma_q0 + gamma_q1 >= gamma_saf and gamma_q0 >= gamma_q1"
    assert rule.invariant("q3") == "gamma_q0 + gamma_q1 <= gamma_saf"
    known = [*automaton.parameters, *(s.name for s in automaton.signals)]
    assert len(automaton.edges) == 6
    for edge in automaton.edges:
        expected = parse_condition(rule.guard(edge.source, edge.target), known)
        assert condition_text(edge.guard) == condition_text(expected)
    for loc in automaton.locations:
        expected = parse_condition(rule.invariant(loc.name), known)
        assert condition_text(loc.invariant) == condition_text(expected)


def test_the_papers_rule_cascades_where_the_robust_rule_does_not() -> None:
    paper, paper_peak = _peak(SPEC_FILES["three_states"], CASCADE, CASCADE_T_END)
    robust, robust_peak = _peak(SPEC_FILES["three_states"], {**CASCADE, **ROBUST_OPTIONS}, CASCADE_T_END)
    # the paper's rule: q0 <-> q1 ping-pong from 17.76 s on, rates growing at every switch
    targets = [j.target for j in paper.jumps]
    assert targets[:2] == ["q3", "q0"]
    assert targets[2:] == ["q1", "q0", "q1", "q0", "q1", "q0"][: len(targets) - 2]
    assert len(paper.jumps) >= 6
    assert paper_peak > 10.0
    # the robust options: the same task, no ping-pong, rates below 1
    assert robust.termination.cause == "t_end"
    assert len(robust.jumps) <= 4
    assert robust_peak < 1.0


def test_zero_start_acceleration_keeps_the_velocity_and_drops_the_acceleration() -> None:
    spec = load_spec(ROBUST["three_states"])
    traj = simulate(spec.automaton, spec.options)
    dyn = AvoidanceDynamics(case_study_of(spec.automaton))
    assert len(traj.jumps) == 3
    for jp in traj.jumps:
        before = spec.automaton.state_vector(jp.state_before)
        after = spec.automaton.state_vector(jp.state_after)
        rates_before = dyn.joint_rates(jp.source, jp.t, before)
        rates_after = dyn.joint_rates(jp.target, jp.t, after)
        assert np.max(np.abs(rates_after - rates_before)) <= 1e-9  # velocity continuous
        changed = [j for j in dyn.names if jp.state_after[f"plan_{j}_t0"] == jp.t]
        assert changed
        for j in changed:
            assert jp.state_after[f"plan_{j}_a0"] == 0.0
            assert jp.state_after[f"plan_{j}_T"] in (14.0, 6.0)  # maneuver or recovery


@pytest.mark.parametrize("scenario", ["three_states", "four_states"])
def test_robust_specs_keep_the_papers_nominal_sequences(scenario: str) -> None:
    traj = simulate(*(lambda s: (s.automaton, s.options))(load_spec(ROBUST[scenario])))
    expected = {"three_states": [("q0", "q1", "α"), ("q1", "q3", "π"), ("q3", "q0", "β")],
                "four_states": [("q0", "q1", "α"), ("q1", "q2", "θ"), ("q2", "q0", "β")]}[scenario]
    assert [(j.source, j.target, j.label) for j in traj.jumps] == expected
    assert traj.termination.cause == "t_end"


# -- hysteresis: the rule's logic over random γ values ------------------------------------


def _holds(cond: Condition, values: dict[str, float], parameters: dict[str, float]) -> bool:
    def truth(atom: object) -> bool:
        args, fn = atom.s.compile(parameters)  # type: ignore[attr-defined]
        return bool(atom.holds(float(fn(*[values[a] for a in args])), 0.0))  # type: ignore[attr-defined]

    return evaluate_condition(cond, truth)


LOCATIONS = ("q0", "q1", "q2", "q3")


@settings(deadline=None)
@given(st.lists(st.floats(0.0, 3.0), min_size=3, max_size=3), st.floats(0.0, 0.5),
       st.sampled_from(LOCATIONS))
def test_hysteresis_enables_the_admissible_target_of_largest_gamma(
    gammas: list[float], h: float, source: str
) -> None:
    rule = SwitchingRule.of(LOCATIONS, lambda s: s == "q3", h)
    params = {"gamma_tol": 1.0, "gamma_saf": 2.2, "gamma_entry": 1.0 + h}
    values = {"gamma_q0": gammas[0], "gamma_q1": gammas[1], "gamma_q2": gammas[2], "gamma_q3": 1.0}
    known = [*params, *values]
    invariant = parse_condition(rule.invariant(source), known)
    enabled = [t for t in LOCATIONS if t != source
               and _holds(parse_condition(rule.guard(source, t), known), values, params)]
    if _holds(invariant, values, params):
        assert enabled == [] or source == "q3"  # the type-3 state may stay or leave at the sum
        if source != "q3":
            return
    admissible = [t for t in LOCATIONS if t != source and (t == "q3" or values[f"gamma_{t}"] >= 1.0 + h)]
    if not _holds(invariant, values, params):
        assert enabled, (source, values)  # never blocked: q3 is the fallback
    for t in enabled:
        assert t in admissible
        assert values[f"gamma_{t}"] == max(values[f"gamma_{k}"] for k in admissible)


def test_entry_margin_adds_the_entry_parameter_and_guards() -> None:
    spec = load_spec(SPEC_FILES["three_states"], overrides={"avoidance.switching.entry_margin": "0.25"})
    assert spec.automaton.parameters["gamma_entry"] == pytest.approx(1.25)
    rule = SwitchingRule.of(["q0", "q1", "q3"], lambda s: s == "q3", 0.25)
    assert rule.guard("q1", "q0") == (
        "gamma_q1 < gamma_tol and gamma_q0 >= gamma_entry and gamma_q0 >= gamma_q3")
    assert rule.guard("q1", "q3") == (
        "gamma_q1 < gamma_tol and (gamma_q0 < gamma_entry or gamma_q3 >= gamma_q0)")
    assert rule.invariant("q3") == (
        "min(gamma_q0 + gamma_q1 - gamma_saf, max(gamma_q0, gamma_q1) - gamma_entry) <= 0")


def test_negative_entry_margin_is_rejected() -> None:
    with pytest.raises(ValueError, match="greater than or equal to 0"):
        AvoidanceSpec.model_validate({"locations": ["q0"], "switching": {"entry_margin": -0.1}})
    with pytest.raises(ValueError, match="start_acceleration"):
        AvoidanceSpec.model_validate({"locations": ["q0"], "maneuver": {"start_acceleration": "half"}})
