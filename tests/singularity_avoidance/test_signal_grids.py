"""The robot's signals over a grid (``Signal.grid``) against their point functions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from singularity_avoidance.avoidance import AvoidanceDynamics
from singularity_avoidance.chain import PlanarChain, paper_2p4r
from singularity_avoidance.davies import SingularSecondaryError
from singularity_avoidance.signal_grids import SignalGrids

from .sa_strategies import chains_and_postures
from .test_fast_kinematics import _case_study, _random_state


@settings(max_examples=25, deadline=None)
@given(chains_and_postures(), st.lists(st.floats(-1.0, 1.0), min_size=24, max_size=24), st.data())
def test_signal_grids_equal_their_point_functions(
    case: tuple[PlanarChain, np.ndarray], plan_values: list[float], data: st.DataObject
) -> None:
    """``Signal.grid`` of every robot signal (vectorised kinematics, Cramer per column) gives
    the point function's value at each column: the same operations, so the same floats up
    to numpy's elementwise sin/cos."""
    chain, q = case
    _, _, dyn = _random_state(chain, data)
    n, N = chain.n, 5
    ts = np.linspace(0.0, 3.0, N)
    Q = q[:, None] + np.linspace(-0.3, 0.3, N)[None, :] * (1 + np.arange(n))[:, None] / n
    plans = np.array([(plan_values * 2)[(4 * j) % 24: (4 * j) % 24 + 6] for j in range(n)])
    plans[:, 5] = 1.0 + np.abs(plans[:, 5])
    Y = np.vstack([Q, np.repeat(plans.reshape(-1, 1), N, axis=1)])
    for sig in dyn.signals():
        if sig.grid is None:
            continue
        try:
            grid = sig.grid(ts, Y, "s")
        except ValueError:  # Ns singular at a column: the framework falls back to the points
            with pytest.raises(SingularSecondaryError):
                for j in range(N):
                    sig.fn(float(ts[j]), np.ascontiguousarray(Y[:, j]), "s")
            continue
        points = np.array([sig.fn(float(ts[j]), np.ascontiguousarray(Y[:, j]), "s") for j in range(N)])
        np.testing.assert_allclose(grid, points, rtol=1e-9, atol=1e-9)


def test_joint_rates_grid_refuses_a_singular_column() -> None:
    chain = paper_2p4r()
    dyn = AvoidanceDynamics(_case_study(chain, ("q1", "q2", "q3")))
    plans = np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], chain.n)
    Y = np.column_stack([np.concatenate([chain.initial_posture, plans]),
                         np.concatenate([chain.posture({"q2": 0.0}), plans])])
    with pytest.raises(ValueError, match="singular"):
        SignalGrids(dyn).joint_rates("s", np.array([0.1, 0.2]), Y)


def test_joint_rates_are_kept_for_several_grids() -> None:
    """A property asks for the rates one joint at a time, each over every location's samples
    in turn: the rates of each of a run's grids are computed once, and equal a fresh
    computation."""
    chain = paper_2p4r()
    dyn = AvoidanceDynamics(_case_study(chain, ("q1", "q2", "q3")))
    plans = np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], chain.n)
    y0 = np.concatenate([chain.initial_posture, plans])
    grids = [(np.array([0.1 * k, 0.1 * k + 0.05]), np.column_stack([y0, y0 + 1e-3 * k])) for k in range(3)]
    grids_fn = SignalGrids(dyn)
    first = [grids_fn.joint_rates("s", ts, Y) for ts, Y in grids]
    again = [grids_fn.joint_rates("s", ts.copy(), Y.copy()) for ts, Y in grids]  # equal content
    assert all(a is b for a, b in zip(first, again, strict=True))
    for (ts, Y), rates in zip(grids, first, strict=True):
        np.testing.assert_array_equal(SignalGrids(dyn).joint_rates("s", ts, Y), rates)
