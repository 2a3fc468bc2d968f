"""Hypothesis tests of the avoidance automaton over random initial postures and task amplitudes.

The same strategies as ``hybrid verify`` (:func:`hybrid_automata.verify.strategy_for` of
``[low, high]`` ranges) draw the arm's initial posture near the nominal one and a scale of
the x displacement; each example is a 15 s run (cheaper than the full 25 s) of the
three-state case study. Properties: each location's invariant holds while it is active
(within the event tolerance), every joint velocity is continuous across every switch, and the
end-effector tracking error stays ≤ 1e-6 (m and rad).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid_automata.runtime import CompiledAutomaton
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec
from hybrid_automata.verify import Range, strategy_for
from singularity_avoidance.analysis import case_study_of
from singularity_avoidance.avoidance import AvoidanceDynamics

from .case_runs import JOINTS, SPEC_FILES, forward_kinematics, one_sided_rate

Q1 = Range(1.60, 1.70)  # rad; nominal 1.64
Q2 = Range(-1.50, -1.39)  # rad; nominal -1.39
X_SCALE = Range(0.8, 1.1)  # of the nominal 2 m along x
T_END = 15.0
TOL = 1e-6


@settings(max_examples=8, deadline=None)
@given(q1=strategy_for(Q1), q2=strategy_for(Q2), scale=strategy_for(X_SCALE), four=st.booleans())
def test_invariants_velocity_continuity_and_tracking(q1: float, q2: float, scale: float, four: bool) -> None:
    path = SPEC_FILES["four_states" if four else "three_states"]
    spec = load_spec(path, overrides={"robot.initial.q1": repr(q1), "robot.initial.q2": repr(q2),
                                      "task.moves.0.displacement": repr(2.0 * scale)}, t_end=T_END)
    automaton = spec.automaton
    cs = case_study_of(automaton)
    assert cs.posture[3:5] == (q1, q2) and cs.task.moves[0].displacement == 2.0 * scale
    traj = simulate(automaton, spec.options)
    assert traj.termination.cause == "t_end"
    assert traj.t_final == T_END
    ca = CompiledAutomaton(automaton)
    dyn = AvoidanceDynamics(cs)
    invariants = {loc.name: loc.invariant for loc in automaton.locations}

    # each location's invariant holds while it is active, and the tracking error is small
    for seg in traj.segments:
        ts = np.union1d(np.linspace(seg.t_start, seg.t_end, 300), seg.ts)
        ys = np.array([seg.state_at(float(t)) for t in ts])
        for t, y in zip(ts, ys, strict=True):
            assert ca.holds(seg.location, invariants[seg.location], float(t), y, TOL), (t, seg.location)
        err = np.array([cs.task.pose(float(t)) for t in ts]) - forward_kinematics(ys[:, : len(JOINTS)])
        assert np.max(np.hypot(err[:, 0], err[:, 1])) <= TOL, seg.location
        assert np.max(np.abs(err[:, 2])) <= TOL, seg.location

    # every joint velocity is continuous across every switch: the flows on both sides at the
    # jump, and (independently) differences of the dense output of the two segments
    for k, jp in enumerate(traj.jumps):
        before = automaton.state_vector(jp.state_before)
        after = automaton.state_vector(jp.state_after)
        jump = dyn.joint_rates(jp.target, jp.t, after) - dyn.joint_rates(jp.source, jp.t, before)
        assert np.max(np.abs(jump)) <= TOL, (jp.source, jp.target, jump)
        left, right = traj.segments[k], traj.segments[k + 1]
        if min(jp.t - left.t_start, right.t_end - jp.t) > 0.05:
            fd = one_sided_rate(right, jp.t, "right") - one_sided_rate(left, jp.t, "left")
            assert np.max(np.abs(fd[: len(JOINTS)])) <= TOL, (jp.source, jp.target, fd)
