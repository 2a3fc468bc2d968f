"""The float-level kinematics of the hot path against the numpy reference (the oracle).

Random planar chains (offsets scalar or 2-vector, arbitrary prismatic axes, end-effector
offsets): the fast forward kinematics, network columns, closed-form determinants, Cramer's
rule and the automaton's joint rates equal :mod:`.kinematics` / :mod:`.davies` to 1e-12
(relative to the scale of the quantities compared).
"""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from singularity_avoidance.avoidance import AvoidanceDynamics, CaseStudy
from singularity_avoidance.chain import PlanarChain, paper_2p4r
from singularity_avoidance.config import AvoidanceSpec
from singularity_avoidance.davies import (
    SingularSecondaryError,
    joint_rates,
    network_matrix,
    solve_secondary,
)
from singularity_avoidance.fast_kinematics import FastChain, det3, solve3
from singularity_avoidance.kinematics import end_effector_pose
from singularity_avoidance.states import KinematicState, secondary_determinant
from singularity_avoidance.task import EndEffectorTask, TaskSpec

from .sa_strategies import chains_and_postures

TOL = 1e-12


def _scale(chain: PlanarChain, q: np.ndarray) -> float:
    """A length scale of the posture: 1 + the largest world coordinate involved."""
    lengths = [abs(c) for j in chain.joints for c in j.offset] + [abs(v) for v in q]
    return 1.0 + chain.n * max(lengths, default=0.0)


@settings(deadline=None)
@given(chains_and_postures())
def test_fast_network_and_pose_equal_numpy(case: tuple[PlanarChain, np.ndarray]) -> None:
    chain, q = case
    fast = FastChain(chain)
    scale = _scale(chain, q)
    np.testing.assert_allclose(fast.network(q.tolist()), network_matrix(chain, q), rtol=0, atol=TOL * scale)
    np.testing.assert_allclose(fast.pose(q.tolist()), end_effector_pose(chain, q), rtol=0, atol=TOL * scale)


@settings(deadline=None)
@given(chains_and_postures())
def test_closed_form_determinants_equal_numpy(case: tuple[PlanarChain, np.ndarray]) -> None:
    chain, q = case
    _, cols = FastChain(chain).columns(q.tolist())
    scale = _scale(chain, q)
    for secondary in combinations(range(chain.n), 3):
        names = [chain.names[i] for i in secondary]
        reference = secondary_determinant(chain, names, q)
        assert det3(*(cols[i] for i in secondary)) == pytest.approx(reference, rel=1e-9, abs=TOL * scale**2)


@settings(deadline=None)
@given(chains_and_postures(), st.lists(st.floats(-2.0, 2.0), min_size=9, max_size=9))
def test_cramer_solution_equals_numpy_solve(case: tuple[PlanarChain, np.ndarray], rates: list[float]) -> None:
    """Where Ns is well conditioned Cramer's rule gives numpy's solution to 1e-12."""
    chain, q = case
    network = network_matrix(chain, q)
    cols = [tuple(c) for c in network.T.tolist()]
    for secondary in combinations(range(chain.n), 3):
        ns = network[:, list(secondary)]
        if np.linalg.cond(ns) > 1e3:
            continue
        primary = [c for c in range(network.shape[1]) if c not in secondary]
        psi_p = np.array(rates[: len(primary)] + [0.0] * (len(primary) - len(rates)))
        rhs = -(network[:, primary] @ psi_p)
        got = solve3(cols[secondary[0]], cols[secondary[1]], cols[secondary[2]], tuple(rhs.tolist()), 1e-12)
        assert got is not None
        expected = solve_secondary(network, secondary, psi_p)
        scale = 1.0 + float(np.max(np.abs(expected)))  # both solvers err by ~ cond(Ns) x eps
        np.testing.assert_allclose(got, expected, rtol=0, atol=TOL * scale * np.linalg.cond(ns))


def test_cramer_declares_singular_matrices() -> None:
    """Dependent columns (exactly, or to round-off) give ``None``; a nearly singular but
    resolvable matrix (det = 1e-6 of unit columns) is solved."""
    a, b = (1.0, 2.0, 3.0), (0.0, 1.0, -1.0)
    assert solve3(a, b, (1.0, 3.0, 2.0), (1.0, 1.0, 1.0), 1e-12) is None  # c = a + b
    assert solve3(a, a, b, (1.0, 1.0, 1.0), 1e-12) is None
    assert solve3((0.0, 0.0, 0.0), a, b, (1.0, 1.0, 1.0), 1e-12) is None
    tiny = solve3((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1e-6), (1.0, 1.0, 1.0), 1e-12)
    assert tiny == pytest.approx((1.0, 1.0, 1e6))


def _case_study(chain: PlanarChain, secondary: tuple[str, ...]) -> CaseStudy:
    state = KinematicState.build(chain, "s", secondary)
    task = EndEffectorTask.from_spec(
        TaskSpec.model_validate({"duration": 4.0, "moves": [
            {"coordinate": "xe", "displacement": 0.7, "start": 0.0, "end": 3.0},
            {"coordinate": "phie", "displacement": -0.4, "start": 1.0, "end": 4.0},
        ]}),
        [float(v) for v in end_effector_pose(chain, chain.initial_posture)],
    )
    return CaseStudy("random", chain, {"s": state}, {"s": "initial"}, {}, task,
                     AvoidanceSpec(locations=["s"], clik_gain=0.7), chain.initial)


@settings(deadline=None)
@given(chains_and_postures(), st.floats(0.0, 4.0), st.lists(st.floats(-1.0, 1.0), min_size=24, max_size=24),
       st.data())
def test_automaton_joint_rates_equal_the_davies_oracle(
    case: tuple[PlanarChain, np.ndarray], t: float, plan_values: list[float], data: st.DataObject
) -> None:
    """The flow's joint rates (floats, Cramer) equal :func:`davies.joint_rates` (numpy,
    SVD check, ``numpy.linalg.solve``) with the primaries on their quintics and the CLIK
    end-effector rates, on random chains and secondary sets."""
    chain, q = case
    secondary, cs, dyn = _random_state(chain, data)
    plans = np.zeros(6 * chain.n)
    for j in range(chain.n):  # t0, p0, v0, a0, pf, T (T > 0)
        t0, p0, v0, a0, pf, T = (plan_values * 2)[(4 * j) % 24: (4 * j) % 24 + 6]
        plans[6 * j: 6 * j + 6] = (t0, p0, v0, a0, pf, 1.0 + abs(T))
    y = np.concatenate([q, plans])
    net = network_matrix(chain, q)
    sec_idx = chain.indices(secondary)
    cond = float(np.linalg.cond(net[:, sec_idx]))
    assume(cond < 1e6)
    primary_rates = {n: dyn.primary_rate(j, t, y) for j, n in enumerate(chain.names) if j not in sec_idx}
    xi_d, xi_d_dot, _ = cs.task.evaluate(t)
    ee = xi_d_dot + 0.7 * (xi_d - end_effector_pose(chain, q))
    expected = joint_rates(chain, q, secondary, primary_rates, ee)
    got = dyn.joint_rates("s", t, y)
    scale = 1.0 + float(np.max(np.abs(expected)))  # both solvers err by ~ cond(Ns) x eps
    np.testing.assert_allclose(got, expected, rtol=0, atol=TOL * scale * cond)
    assert not got.flags.writeable  # the memoised array cannot be changed by a caller


def _random_state(
    chain: PlanarChain, data: st.DataObject
) -> tuple[tuple[str, ...], CaseStudy, AvoidanceDynamics]:
    """A random secondary set of ``chain`` (nonsingular at its initial posture) as state
    ``s`` of a one-state case study, and its dynamics."""
    secondary = data.draw(st.sampled_from(list(combinations(chain.names, 3))))
    try:
        cs = _case_study(chain, secondary)
    except SingularSecondaryError:
        assume(False)
    return secondary, cs, AvoidanceDynamics(cs)


def test_singular_state_names_the_state_and_posture() -> None:
    chain = paper_2p4r()
    cs = _case_study(chain, ("q1", "q2", "q3"))
    dyn = AvoidanceDynamics(cs)
    y = np.concatenate([chain.posture({"q2": 0.0}), np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], chain.n)])
    with pytest.raises(SingularSecondaryError, match=r"state 's'.*q1, q2, q3.*q2=0"):
        dyn.joint_rates("s", 0.5, y)


def test_memo_follows_the_point() -> None:
    """Rates and γ are recomputed when the point changes (also in place), not served stale."""
    chain = paper_2p4r()
    cs = _case_study(chain, ("q1", "q2", "q3"))
    dyn = AvoidanceDynamics(cs)
    y = np.concatenate([chain.initial_posture, np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], chain.n)])
    first = dyn.joint_rates("s", 0.5, y).copy()
    g_first = dyn.gamma("s", y[:6])
    y[4] += 0.1
    assert not np.allclose(dyn.joint_rates("s", 0.5, y), first)
    assert dyn.gamma("s", y[:6]) == pytest.approx(abs(math.sin(y[4])) / math.sin(chain.initial[4]))
    assert dyn.gamma("s", y[:6]) != g_first
    assert not np.allclose(dyn.joint_rates("s", 0.6, y), dyn.joint_rates("s", 0.5, y))


def test_columns_grid_equals_columns_per_posture() -> None:
    chain = paper_2p4r()
    fast = FastChain(chain)
    Q = chain.initial_posture[:, None] + np.linspace(-1.0, 1.0, 4)[None, :]
    pose, cols = fast.columns_grid(Q)
    for j in range(4):
        p, c = fast.columns(Q[:, j])
        # numpy's vectorised sin/cos may differ from math's by an ulp
        np.testing.assert_allclose([v[j] for v in pose], p, rtol=1e-15, atol=1e-15)
        np.testing.assert_allclose([[u[j] for u in col] for col in cols], c, rtol=1e-15, atol=1e-15)
