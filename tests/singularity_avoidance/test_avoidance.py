"""The singularity-avoidance automaton: structure, switch sequences, and the paper's claims
checked independently of the plug-in's own analysis (closed-form kinematics, finite
differences of the dense output, quintics solved from their end conditions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.expressions import condition_text
from hybrid_automata.spec import load_spec
from singularity_avoidance.analysis import case_study_of
from singularity_avoidance.avoidance import PLAN_FIELDS, AvoidanceDynamics, plan_name, quintic_rate

from .case_runs import (
    A1,
    A2,
    JOINTS,
    SPEC_FILES,
    CaseRun,
    event_run,
    one_sided_rate,
    quintic_position,
    tracking_errors,
)

SCENARIOS = ("three_states", "four_states")
LABELS = {"q0": "β", "q1": "α", "q2": "θ", "q3": "π"}
INITIAL = dict(zip(JOINTS, (1.0, 1.0, 0.0, 1.64, -1.39, 0.79), strict=True))


@pytest.fixture(params=SCENARIOS)
def run(request: pytest.FixtureRequest) -> CaseRun:
    return event_run(request.param)


@pytest.fixture
def three() -> CaseRun:
    return event_run("three_states")


@pytest.fixture
def four() -> CaseRun:
    return event_run("four_states")


# -- quintic maneuvers ------------------------------------------------------------------------


@pytest.mark.parametrize(("p0", "v0", "a0", "pf", "T"),
                         [(0.3, 0.0, 0.0, 1.0, 2.0), (-1.39, 0.21, -0.05, -1.39, 12.0),
                          (2.0, -1.0, 3.0, 0.5, 0.7)])
def test_quintic_rate_is_the_derivative_of_the_quintic(p0: float, v0: float, a0: float, pf: float,
                                                       T: float) -> None:
    t0, h = 1.5, 1e-6
    assert quintic_rate(t0, t0, p0, v0, a0, pf, T) == pytest.approx(v0, abs=1e-12)
    assert quintic_rate(t0 + T, t0, p0, v0, a0, pf, T) == 0.0
    assert quintic_rate(t0 + T + 1.0, t0, p0, v0, a0, pf, T) == 0.0
    assert quintic_position(t0 + T, t0, p0, v0, a0, pf, T) == pytest.approx(pf, abs=1e-12)
    for tau in np.linspace(0.0, T, 11)[1:-1]:
        t = t0 + float(tau)
        fd = (quintic_position(t + h, t0, p0, v0, a0, pf, T) - quintic_position(t - h, t0, p0, v0, a0, pf, T))
        assert quintic_rate(t, t0, p0, v0, a0, pf, T) == pytest.approx(fd / (2 * h), abs=1e-7)
    # The initial acceleration a0 and the rest at the end: differences of the rate.
    h = 1e-5
    ahead = [quintic_rate(t0 + m * h, t0, p0, v0, a0, pf, T) for m in range(3)]
    assert (-3 * ahead[0] + 4 * ahead[1] - ahead[2]) / (2 * h) == pytest.approx(a0, abs=1e-5)
    assert quintic_rate(t0 + T - h, t0, p0, v0, a0, pf, T) == pytest.approx(0.0, abs=1e-7)  # O(h²)


# -- structure --------------------------------------------------------------------------------


def test_three_state_automaton_structure() -> None:
    a = load_spec(SPEC_FILES["three_states"]).automaton
    assert [loc.name for loc in a.locations] == ["q0", "q1", "q3"]
    assert a.initial_location == "q0"
    assert {loc.name: condition_text(loc.invariant) for loc in a.locations} == {
        "q0": "gamma_q0 >= gamma_tol",
        "q1": "gamma_q1 >= gamma_tol",
        "q3": "gamma_q0 + gamma_q1 <= gamma_saf",
    }
    assert a.parameters == {"gamma_tol": 1.0, "gamma_saf": 2.2}
    assert len(a.edges) == 6
    guards = {(e.source, e.target): condition_text(e.guard) for e in a.edges}
    assert guards == {
        ("q0", "q1"): "gamma_q0 < gamma_tol and gamma_q1 >= gamma_q3",
        ("q0", "q3"): "gamma_q0 < gamma_tol and gamma_q3 >= gamma_q1",
        ("q1", "q0"): "gamma_q1 < gamma_tol and gamma_q0 >= gamma_q3",
        ("q1", "q3"): "gamma_q1 < gamma_tol and gamma_q3 >= gamma_q0",
        ("q3", "q0"): "gamma_q0 + gamma_q1 >= gamma_saf and gamma_q0 >= gamma_q1",
        ("q3", "q1"): "gamma_q0 + gamma_q1 >= gamma_saf and gamma_q1 >= gamma_q0",
    }
    assert all(e.label == LABELS[e.target] for e in a.edges)
    assert {e.target: e.priority for e in a.edges} == {"q0": 0, "q1": 1, "q3": 2}  # tie_break [q0, q1, q3]
    assert a.labels == ("β", "α", "π")
    assert a.variables[:6] == JOINTS
    assert a.variables[6:] == tuple(plan_name(j, f) for j in JOINTS for f in PLAN_FIELDS)


def test_four_state_automaton_structure() -> None:
    a = load_spec(SPEC_FILES["four_states"]).automaton
    names = ["q0", "q1", "q2", "q3"]
    assert [loc.name for loc in a.locations] == names
    invariants = {loc.name: condition_text(loc.invariant) for loc in a.locations}
    assert invariants == {"q0": "gamma_q0 >= gamma_tol", "q1": "gamma_q1 >= gamma_tol",
                          "q2": "gamma_q2 >= gamma_tol", "q3": "gamma_q0 + gamma_q1 + gamma_q2 <= gamma_saf"}
    assert len(a.edges) == 12
    assert {(e.source, e.target) for e in a.edges} == {(s, t) for s in names for t in names if s != t}
    for e in a.edges:
        leave = ("gamma_q0 + gamma_q1 + gamma_q2 >= gamma_saf" if e.source == "q3"
                 else f"gamma_{e.source} < gamma_tol")
        rivals = [k for k in names if k not in (e.source, e.target)]
        choose = [f"gamma_{e.target} >= gamma_{k}" for k in rivals]
        assert condition_text(e.guard) == " and ".join([leave, *choose])
        assert e.label == LABELS[e.target]
        assert e.priority == names.index(e.target)
    assert a.labels == ("β", "α", "θ", "π")
    signals = {s.name for s in a.signals}
    assert {"gamma_q0", "gamma_q1", "gamma_q2", "gamma_q3", "gamma_active", "position_error",
            "orientation_error", *(f"qdot_{j}" for j in JOINTS)} <= signals


def test_gamma_matches_the_closed_form_determinants() -> None:
    """γ0 = |sin q2| / sin 0.78 (det = a1 a2 sin q2) and γ2 = |cos(φ+q1)| / cos 1.15."""
    cs = case_study_of(load_spec(SPEC_FILES["four_states"]).automaton)
    dyn = AvoidanceDynamics(cs)
    rng = np.random.default_rng(0)
    for q in rng.uniform(-3, 3, size=(20, 6)):
        assert dyn.gamma("q0", q) == pytest.approx(abs(math.sin(q[4])) / math.sin(0.78), rel=1e-9, abs=1e-12)
        assert dyn.gamma("q2", q) == pytest.approx(abs(math.cos(q[2] + q[3])) / math.cos(1.15), rel=1e-9,
                                                   abs=1e-12)
        assert dyn.gamma("q3", q) == pytest.approx(1.0)
        det0 = dyn.kin.det(dyn.sec_idx["q0"], q)
        assert abs(det0) == pytest.approx(A1 * A2 * abs(math.sin(q[4])), abs=1e-9)


# -- the paper's claims -------------------------------------------------------------------------


def test_three_state_switch_sequence(three: CaseRun) -> None:
    jumps = three.trajectory.jumps
    assert [(j.source, j.target, j.label) for j in jumps] == [("q0", "q1", "α"), ("q1", "q3", "π"),
                                                              ("q3", "q0", "β")]
    assert [j.t for j in jumps] == pytest.approx([5.3688, 14.2133, 17.8939], abs=1e-3)
    assert three.trajectory.termination.cause == "t_end"
    assert three.trajectory.t_final == pytest.approx(25.0)


def test_four_state_switch_sequence(four: CaseRun) -> None:
    """Starts q0 → q1 → q2 (paper, Fig. 8); ours then returns to q0 (see docs/reconstruction.md)."""
    jumps = four.trajectory.jumps
    assert [(j.source, j.target) for j in jumps[:2]] == [("q0", "q1"), ("q1", "q2")]
    assert [(j.source, j.target, j.label) for j in jumps] == [("q0", "q1", "α"), ("q1", "q2", "θ"),
                                                              ("q2", "q0", "β")]
    assert [j.t for j in jumps] == pytest.approx([5.3688, 14.2133, 18.1913], abs=1e-3)
    assert four.trajectory.termination.cause == "t_end"


def test_tracking_error_below_1e6_over_25_s(run: CaseRun) -> None:
    pos, ori = tracking_errors(run)
    assert pos <= 1e-6
    assert ori <= 1e-6
    assert run.trajectory.segments[-1].t_end == pytest.approx(25.0)


def test_active_state_invariant_holds(run: CaseRun) -> None:
    """γ of the active state ≥ γ_tol − 1e-6; in the type-3 state Σ others ≤ γ_saf + 1e-6."""
    cs = run.analysis.case_study
    dyn = AvoidanceDynamics(cs)
    tol = cs.config.gamma_tol
    checked = 0
    for seg in run.trajectory.segments:
        for t in np.linspace(seg.t_start, seg.t_end, 400):
            q = seg.state_at(float(t))[:6]
            if cs.is_constant(seg.location):
                total = sum(dyn.gamma(s, q) for s in cs.locations if s != seg.location)
                assert total <= cs.config.gamma_saf + 1e-6, (t, seg.location, total)
            else:
                assert dyn.gamma(seg.location, q) >= tol - 1e-6, (t, seg.location)
            checked += 1
    assert checked == 400 * len(run.trajectory.segments)


def test_joint_velocities_continuous_by_finite_differences(run: CaseRun) -> None:
    """The rate of every joint just before a switch (dense output of the segment left) equals
    the rate just after it (dense output of the segment entered), within 1e-6."""
    segs = run.trajectory.segments
    cs = run.analysis.case_study
    dyn = AvoidanceDynamics(cs)
    assert len(run.trajectory.jumps) == len(segs) - 1 >= 3
    for k, jp in enumerate(run.trajectory.jumps):
        left = one_sided_rate(segs[k], jp.t, "left")[:6]
        right = one_sided_rate(segs[k + 1], jp.t, "right")[:6]
        assert np.max(np.abs(right - left)) <= 1e-6, (jp.source, jp.target, right - left)
        # The differences are accurate: they agree with the flow on each side.
        before = run.automaton.state_vector(jp.state_before)
        after = run.automaton.state_vector(jp.state_after)
        np.testing.assert_allclose(left, dyn.joint_rates(jp.source, jp.t, before), atol=1e-7)
        np.testing.assert_allclose(right, dyn.joint_rates(jp.target, jp.t, after), atol=1e-7)
        # Positions don't jump either.
        np.testing.assert_array_equal(after[:6], before[:6])
        # Some joint really moves at the switch (the check is not vacuous).
        assert np.max(np.abs(left)) > 1e-2


def test_velocity_jump_would_be_detected(three: CaseRun) -> None:
    """Control: restarting the new quintics from rest (v0 = a0 = 0) makes the rates jump."""
    cs = three.analysis.case_study
    dyn = AvoidanceDynamics(cs)
    jp = three.trajectory.jumps[0]
    before = three.automaton.state_vector(jp.state_before)
    after = three.automaton.state_vector(jp.state_after)
    j = JOINTS.index("q2")
    broken = after.copy()
    broken[dyn.plan_slice(j)][2:4] = 0.0
    jump = dyn.joint_rates(jp.target, jp.t, broken) - dyn.joint_rates(jp.source, jp.t, before)
    assert np.max(np.abs(jump)) > 1e-3


def _plan(state: dict[str, float], joint: str) -> tuple[float, ...]:
    return tuple(state[plan_name(joint, f)] for f in PLAN_FIELDS)


def test_resets_start_quintics_at_the_current_position_velocity_acceleration(run: CaseRun) -> None:
    cs = run.analysis.case_study
    dyn = AvoidanceDynamics(cs)
    segs = run.trajectory.segments
    for k, jp in enumerate(run.trajectory.jumps):
        if cs.is_constant(jp.target):
            continue  # recovery: see test_recovery_home_sends_the_arm_to_its_initial_posture
        sec_source, sec_target = set(cs.states[jp.source].secondary), set(cs.states[jp.target].secondary)
        newly_primary = [j for j in JOINTS if j in sec_source and j not in sec_target]
        assert newly_primary
        before = run.automaton.state_vector(jp.state_before)
        h = 1e-3
        for j in JOINTS:
            i = JOINTS.index(j)
            plan = _plan(jp.state_after, j)
            if j not in newly_primary:
                assert plan == _plan(jp.state_before, j)  # untouched
                continue
            t0, p0, v0, a0, pf, T = plan
            assert t0 == jp.t
            assert p0 == jp.state_before[j]
            assert v0 == pytest.approx(dyn.joint_rates(jp.source, jp.t, before)[i], abs=1e-12)
            # acceleration: backward difference of the rates along the segment left
            rates = [dyn.joint_rates(jp.source, jp.t - m * h, segs[k].state_at(jp.t - m * h))[i]
                     for m in range(3)]
            assert a0 == pytest.approx((3 * rates[0] - 4 * rates[1] + rates[2]) / (2 * h), abs=1e-5)
            # pf = α p with α = 1/γ_source at the switch (≈ 1: γ_source = γ_tol there); the base
            # joints keep their position (alpha_joints = arm joints).
            g = dyn.gamma(jp.source, before[:6])
            assert pf == pytest.approx(p0 / g if j in ("q1", "q2", "q3") else p0, rel=1e-12)
            assert g == pytest.approx(1.0, abs=1e-6)
            assert T == cs.config.maneuver.durations.get(j, cs.config.maneuver.duration) == 12.0


def test_primary_joints_follow_their_quintic(run: CaseRun) -> None:
    """On every segment after a switch, each primary joint's position is its quintic."""
    cs = run.analysis.case_study
    segs = run.trajectory.segments
    n_checked = 0
    for seg, jp in zip(segs[1:], run.trajectory.jumps, strict=True):
        primary = [j for j in JOINTS if j not in cs.states[seg.location].secondary]
        for j in primary:
            plan = _plan(jp.state_after, j)
            for t in np.linspace(seg.t_start, seg.t_end, 9):
                assert seg.state_at(float(t))[JOINTS.index(j)] == pytest.approx(
                    quintic_position(float(t), *plan), abs=1e-8)
                n_checked += 1
    assert n_checked > 0


def test_recovery_home_sends_the_arm_to_its_initial_posture(three: CaseRun) -> None:
    cs = three.analysis.case_study
    assert cs.config.recovery.mode == "home"
    jp = three.trajectory.jumps[1]
    assert (jp.source, jp.target) == ("q1", "q3")
    dyn = AvoidanceDynamics(cs)
    before = three.automaton.state_vector(jp.state_before)
    rates = dyn.joint_rates("q1", jp.t, before)
    for j in ("q1", "q2", "q3"):  # every arm joint is primary in q3
        t0, p0, v0, a0, pf, T = _plan(jp.state_after, j)
        assert (t0, p0, pf, T) == (jp.t, jp.state_before[j], INITIAL[j], 6.0)
        assert v0 == pytest.approx(rates[JOINTS.index(j)], abs=1e-12)
        # the recovery quintic ends at the initial posture, at rest
        assert quintic_position(t0 + T, t0, p0, v0, a0, pf, T) == pytest.approx(INITIAL[j])
    # The arm moves towards home while q3 is active.
    seg = three.trajectory.segments[2]
    arm = [JOINTS.index(j) for j in ("q1", "q2", "q3")]
    home = np.array([INITIAL[j] for j in ("q1", "q2", "q3")])
    d_start = np.linalg.norm(seg.state_at(seg.t_start)[arm] - home)
    d_end = np.linalg.norm(seg.state_at(seg.t_end)[arm] - home)
    assert d_end < 0.5 * d_start


def test_theta2_crosses_zero_while_q0_is_inactive(run: CaseRun) -> None:
    crossings: list[tuple[float, str]] = []
    i = JOINTS.index("q2")
    for seg in run.trajectory.segments:
        ts = np.linspace(seg.t_start, seg.t_end, 2000)
        q2 = np.array([seg.state_at(float(t))[i] for t in ts])
        crossings += [(float(ts[k]), seg.location) for k in np.nonzero(np.diff(np.sign(q2)))[0]]
    assert crossings
    assert all(loc != "q0" for _, loc in crossings)
    assert crossings[0][1] == "q1"  # θ2 passes q0's singular posture while q1 is active
