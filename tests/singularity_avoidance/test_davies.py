"""Tests of the Davies method: network matrix, split, solve_secondary, joint rates."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from hybrid_automata.errors import HybridAutomatonError
from singularity_avoidance.chain import PlanarChain
from singularity_avoidance.davies import (
    VIRTUAL_JOINTS,
    SingularSecondaryError,
    column_names,
    joint_rates,
    network_matrix,
    solve_secondary,
    split_network,
)
from singularity_avoidance.kinematics import end_effector_pose

from .sa_strategies import chains_and_postures


def test_network_matrix_of_2p4r(chain_2p4r: PlanarChain) -> None:
    q = chain_2p4r.initial_posture
    n = network_matrix(chain_2p4r, q)
    assert n.shape == (3, 9)
    assert column_names(chain_2p4r)[6:] == VIRTUAL_JOINTS
    np.testing.assert_array_equal(n[:, 0], [0, 1, 0])
    np.testing.assert_array_equal(n[:, 1], [0, 0, 1])
    np.testing.assert_array_equal(n[:, 2], [1, 1, -1])  # phi at (x, y) = (1, 1)
    np.testing.assert_array_equal(n[:, 3], n[:, 2])  # q1 on the base axis
    ee = end_effector_pose(chain_2p4r, q)
    np.testing.assert_allclose(n[:, 6], -np.array([1.0, ee[1], -ee[0]]))  # −$φe
    np.testing.assert_array_equal(n[:, 7], [0, 0, -1])  # −$ye
    np.testing.assert_array_equal(n[:, 8], [0, -1, 0])  # −$xe


def test_split_network_orders_columns() -> None:
    n = np.arange(27.0).reshape(3, 9)
    ns, np_, primary = split_network(n, [5, 3, 4])
    np.testing.assert_array_equal(ns, n[:, [5, 3, 4]])
    assert primary == [0, 1, 2, 6, 7, 8]
    np.testing.assert_array_equal(np_, n[:, primary])


def test_singular_secondary_names_state_and_posture(chain_2p4r: PlanarChain) -> None:
    q = chain_2p4r.posture({"q2": 0.0})
    with pytest.raises(SingularSecondaryError, match=r"state 'q0' \(secondary q1, q2, q3\)"
                       r" is singular at posture x=1, y=1, phi=0, q1=0\.3, q2=0") as info:
        joint_rates(chain_2p4r, q, ["q1", "q2", "q3"], {"x": 0, "y": 0, "phi": 0},
                    [0.1, 0.0, 0.0], state="q0")
    assert isinstance(info.value, HybridAutomatonError)
    assert info.value.state == "q0"
    assert info.value.posture["q2"] == 0.0


def test_always_singular_set_raises(chain_2p4r: PlanarChain) -> None:
    with pytest.raises(SingularSecondaryError, match="phi, q1, q2"):
        joint_rates(chain_2p4r, chain_2p4r.initial_posture, ["phi", "q1", "q2"],
                    {"x": 0, "y": 0, "q3": 0}, [0.0, 0.0, 0.0])


def test_solve_uses_solve_not_inv(chain_2p4r: PlanarChain, monkeypatch: pytest.MonkeyPatch
                                  ) -> None:
    def forbidden(*_: object) -> None:
        raise AssertionError("numpy.linalg.inv must not be used")

    monkeypatch.setattr(np.linalg, "inv", forbidden)
    rates = joint_rates(chain_2p4r, chain_2p4r.initial_posture, ["q1", "q2", "q3"],
                        {"x": 0.0, "y": 0.0, "phi": 0.0}, [0.1, 0.0, 0.0])
    assert rates.shape == (6,)


def test_primary_rates_must_match(chain_2p4r: PlanarChain) -> None:
    with pytest.raises(ValueError, match="missing"):
        joint_rates(chain_2p4r, chain_2p4r.initial_posture, ["q1", "q2", "q3"], {"x": 0.0},
                    [0.0, 0.0, 0.0])


def _fd_velocity(chain: PlanarChain, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    """d/dt of the end-effector pose along q + t·q̇ (5-point stencil, joint step ≈ 1e-3)."""
    h = 1e-3 / max(1.0, float(np.max(np.abs(qdot))))
    f = [end_effector_pose(chain, q + k * h * qdot) for k in (-2, -1, 1, 2)]
    return (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h)


rates = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(chains_and_postures(), st.data())
def test_davies_solution_closes_the_loop(case: tuple[PlanarChain, np.ndarray],
                                         data: st.DataObject) -> None:
    """N Ψ = 0 to 1e-10, and the end-effector velocity equals the imposed one to 1e-9."""
    chain, q = case
    secondary = data.draw(st.sampled_from(list(itertools.combinations(chain.names, 3))))
    network = network_matrix(chain, q)
    ns = network[:, chain.indices(secondary)]
    assume(np.linalg.cond(ns) < 1e3)
    primary = {n: data.draw(rates) for n in chain.names if n not in secondary}
    ee_rates = np.array([data.draw(rates) for _ in range(3)])
    qdot = joint_rates(chain, q, secondary, primary, ee_rates)
    psi = np.concatenate([qdot, ee_rates[::-1]])  # [Ψ_joints, Ψφe, Ψye, Ψxe]
    assert np.max(np.abs(network @ psi)) <= 1e-10 * max(1.0, np.max(np.abs(psi)))
    np.testing.assert_allclose(_fd_velocity(chain, q, qdot), ee_rates, rtol=0,
                               atol=1e-9 * max(1.0, float(np.max(np.abs(qdot)))))


@settings(max_examples=40, deadline=None)
@given(chains_and_postures(), st.data())
def test_solution_invariant_to_reference_and_sign(case: tuple[PlanarChain, np.ndarray],
                                                  data: st.DataObject) -> None:
    chain, q = case
    secondary = data.draw(st.sampled_from(list(itertools.combinations(chain.names, 3))))
    base = network_matrix(chain, q)
    sec = chain.indices(secondary)
    assume(np.linalg.cond(base[:, sec]) < 1e6)
    reference = (data.draw(st.floats(-5, 5)), data.draw(st.floats(-5, 5)))
    sign = data.draw(st.sampled_from([1.0, -1.0]))
    other = network_matrix(chain, q, reference=reference, sign=sign)
    assert abs(np.linalg.det(other[:, sec])) == pytest.approx(abs(np.linalg.det(base[:, sec])),
                                                              rel=1e-9, abs=1e-12)
    psi_p = np.array([data.draw(rates) for _ in range(chain.n)])
    np.testing.assert_allclose(solve_secondary(other, sec, psi_p),
                               solve_secondary(base, sec, psi_p), rtol=1e-8, atol=1e-9)
