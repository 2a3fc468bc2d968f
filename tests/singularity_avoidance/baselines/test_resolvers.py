"""Rate resolvers of the baselines: damping laws, Jacobian, fixed state, DLS, pseudoinverse."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from singularity_avoidance.baselines.jacobian import (
    end_effector_jacobian,
    manipulability,
    network_about_end_effector,
)
from singularity_avoidance.baselines.resolvers import (
    DampedLeastSquares,
    FixedState,
    Pseudoinverse,
    manipulability_damping,
    sigma_damping,
)
from singularity_avoidance.chain import PlanarChain, UnknownJointError, paper_2p4r
from singularity_avoidance.davies import SingularSecondaryError, joint_rates, network_matrix
from singularity_avoidance.kinematics import end_effector_pose

ARM = ("q1", "q2", "q3")
angles = st.floats(-math.pi, math.pi, allow_nan=False)
postures = st.tuples(st.floats(-3, 3), st.floats(-3, 3), angles, angles, angles, angles)
rates3 = st.tuples(*(st.floats(-2, 2) for _ in range(3)))

OTHER_ROBOT = {
    "joints": [
        {"name": "s", "type": "prismatic", "axis": [0.866, 0.5]},
        {"name": "q1", "type": "revolute", "offset": [0.2, 0.3]},
        {"name": "q2", "type": "revolute", "offset": 1.5},
        {"name": "u", "type": "prismatic", "axis": [0.0, 1.0], "offset": 0.4},
        {"name": "q3", "type": "revolute", "offset": 1.0},
    ],
    "end_effector": {"offset": [0.3, -0.1]},
    "initial": {"s": 0.5, "q1": 0.9, "q2": -1.2, "u": 0.1, "q3": 0.6},
}


# -- damping laws ------------------------------------------------------------------------
def test_sigma_damping_is_zero_away_from_the_singularity() -> None:
    assert sigma_damping(0.8, 0.5, 0.64) == 0.0
    assert sigma_damping(0.64, 0.5, 0.64) == 0.0


def test_sigma_damping_values() -> None:
    assert sigma_damping(0.0, 0.5, 0.64) == pytest.approx(0.5)
    assert sigma_damping(0.32, 0.5, 0.64) == pytest.approx(0.5 * math.sqrt(0.75))


def test_sigma_damping_grows_as_sigma_min_falls() -> None:
    sigmas = np.linspace(0.64, 0.0, 50)
    lam = [sigma_damping(s, 0.5, 0.64) for s in sigmas]
    assert all(b > a for a, b in itertools.pairwise(lam))
    assert lam[-1] == pytest.approx(0.5)


def test_manipulability_damping() -> None:
    assert manipulability_damping(4.0, 0.3, 3.5) == 0.0
    assert manipulability_damping(0.0, 0.3, 3.5) == pytest.approx(0.3)
    assert manipulability_damping(1.75, 0.3, 3.5) == pytest.approx(0.15)


@pytest.mark.parametrize("args", [(0.1, -1.0, 0.5), (0.1, 0.5, 0.0), (0.1, 0.5, -1.0)])
def test_damping_rejects_bad_parameters(args: tuple[float, float, float]) -> None:
    with pytest.raises(ValueError):
        sigma_damping(*args)
    with pytest.raises(ValueError):
        manipulability_damping(*args)


# -- Jacobian ----------------------------------------------------------------------------
def _fd_jacobian(chain: PlanarChain, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = []
    for i in range(chain.n):
        dq = np.zeros(chain.n)
        dq[i] = h
        cols.append((end_effector_pose(chain, q + dq) - end_effector_pose(chain, q - dq)) / (2 * h))
    return np.column_stack(cols)


@given(postures)
def test_jacobian_matches_finite_differences_2p4r(q: tuple[float, ...]) -> None:
    chain = paper_2p4r()
    qq = np.array(q)
    np.testing.assert_allclose(end_effector_jacobian(chain, qq), _fd_jacobian(chain, qq), atol=1e-7)


@given(st.tuples(*(st.floats(-2, 2) for _ in range(5))))
def test_jacobian_matches_finite_differences_other_chain(q: tuple[float, ...]) -> None:
    chain = PlanarChain.from_dict(OTHER_ROBOT)
    qq = np.array(q)
    np.testing.assert_allclose(end_effector_jacobian(chain, qq), _fd_jacobian(chain, qq), atol=1e-7)


@given(postures)
def test_full_2p4r_jacobian_never_loses_rank(q: tuple[float, ...]) -> None:
    """The x, y, φ columns have det 1, so det(J Jᵀ) ≥ 1 (Cauchy–Binet)."""
    jac = end_effector_jacobian(paper_2p4r(), np.array(q))
    assert manipulability(jac) >= 1.0 - 1e-9
    assert abs(np.linalg.det(jac[:, :3])) == pytest.approx(1.0)


# -- resolvers ---------------------------------------------------------------------------
@given(postures, rates3)
def test_pseudoinverse_is_the_minimum_norm_solution(q: tuple[float, ...], xi: tuple[float, ...]) -> None:
    chain = paper_2p4r()
    qq, xi_dot = np.array(q), np.array(xi)
    rates = Pseudoinverse(chain).rates(qq, xi_dot)
    jac = end_effector_jacobian(chain, qq)
    expected = np.linalg.lstsq(jac, xi_dot, rcond=None)[0]
    np.testing.assert_allclose(rates, expected, atol=1e-10)
    np.testing.assert_allclose(jac @ rates, xi_dot, atol=1e-10)


@given(postures, rates3)
def test_fixed_state_is_the_davies_solution_with_held_primaries(
    q: tuple[float, ...], xi: tuple[float, ...]
) -> None:
    chain = paper_2p4r()
    qq, xi_dot = np.array(q), np.array(xi)
    if abs(math.sin(qq[4])) < 1e-3:  # q0's singularity, tested below
        return
    rates = FixedState(chain, ARM).rates(qq, xi_dot)
    expected = joint_rates(chain, qq, ARM, {"x": 0.0, "y": 0.0, "phi": 0.0}, xi_dot)
    np.testing.assert_allclose(rates, expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(end_effector_jacobian(chain, qq) @ rates, xi_dot, atol=1e-8)


def test_fixed_state_raises_at_its_singularity() -> None:
    chain = paper_2p4r()
    q = chain.posture({"q2": 0.0})
    with pytest.raises(SingularSecondaryError, match="q1, q2, q3"):
        FixedState(chain, ARM, name="q0").rates(q, np.array([0.1, 0.0, 0.0]))


def test_dls_equals_the_exact_solution_without_damping() -> None:
    chain = paper_2p4r()
    q, xi_dot = chain.posture({"q2": -1.39}), np.array([0.2, -0.1, 0.05])
    dls = DampedLeastSquares(chain, ARM, lambda_max=0.5, epsilon=0.1)
    assert dls.damping(q) == 0.0
    np.testing.assert_allclose(dls.rates(q, xi_dot), FixedState(chain, ARM).rates(q, xi_dot), atol=1e-12)


@pytest.mark.parametrize("variant", ["sigma", "manipulability"])
def test_dls_damps_and_stays_bounded_at_the_singularity(variant: str) -> None:
    chain = paper_2p4r()
    xi_dot = np.array([0.2, -0.1, 0.05])
    eps = 0.64 if variant == "sigma" else 3.5
    dls = DampedLeastSquares(chain, ARM, lambda_max=0.5, epsilon=eps, variant=variant)  # type: ignore[arg-type]
    lam = [dls.damping(chain.posture({"q2": th})) for th in (-0.5, -0.2, -0.05, 0.0)]
    assert all(b > a for a, b in itertools.pairwise(lam))
    assert lam[-1] == pytest.approx(0.5)
    rates = dls.rates(chain.posture({"q2": 0.0}), xi_dot)
    # σ/(σ² + λ²) ≤ 1/(2λ): the damped rates are bounded by ‖ξ̇‖/(2 λ_max) at the singularity
    assert np.linalg.norm(rates) <= np.linalg.norm(xi_dot) / (2 * 0.5) + 1e-12
    assert np.all(rates[:3] == 0.0)  # the base is held


def test_dls_rejects_an_unknown_variant() -> None:
    with pytest.raises(ValueError, match="variant"):
        DampedLeastSquares(paper_2p4r(), ARM, lambda_max=0.5, epsilon=0.5, variant="other")  # type: ignore[arg-type]


@given(postures)
def test_network_about_end_effector_is_the_davies_network_there(q: tuple[float, ...]) -> None:
    chain = paper_2p4r()
    qq = np.array(q)
    ee = end_effector_pose(chain, qq)
    expected = network_matrix(chain, qq, reference=ee[:2])
    np.testing.assert_allclose(
        network_about_end_effector(end_effector_jacobian(chain, qq)), expected, atol=1e-12
    )


@given(postures, rates3, st.floats(0.01, 1000.0))
def test_weighted_pseudoinverse_minimises_the_weighted_norm(
    q: tuple[float, ...], xi: tuple[float, ...], w: float
) -> None:
    """q̇ = W^{-1/2} (J W^{-1/2})⁺ ξ̇: the minimum of Σ w_i q̇_i² subject to J q̇ = ξ̇."""
    chain = paper_2p4r()
    qq, xi_dot = np.array(q), np.array(xi)
    weights = {"x": w, "y": w, "phi": w}
    rates = Pseudoinverse(chain, weights=weights).rates(qq, xi_dot)
    jac = end_effector_jacobian(chain, qq)
    scale = 1.0 / np.sqrt(np.array([w, w, w, 1.0, 1.0, 1.0]))
    expected = scale * np.linalg.lstsq(jac * scale, xi_dot, rcond=None)[0]
    np.testing.assert_allclose(rates, expected, atol=1e-9)
    np.testing.assert_allclose(jac @ rates, xi_dot, atol=1e-9)


def test_weighted_pseudoinverse_rejects_bad_weights() -> None:
    with pytest.raises(ValueError, match="positive"):
        Pseudoinverse(paper_2p4r(), weights={"x": 0.0})
    with pytest.raises(UnknownJointError, match="joints"):
        Pseudoinverse(paper_2p4r(), weights={"nope": 2.0})
