"""The robot drawn in the plane: its outline against the kinematics, from one real run of the
shipped spec."""

from __future__ import annotations

import numpy as np
import pytest

from singularity_avoidance.analysis import RunAnalysis
from singularity_avoidance.robot_drawing import robot_outline

from .figure_runs import three_states_run


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> RunAnalysis:
    """The three-state scenario, simulated once (symbolic cache kept out of the home)."""
    return three_states_run(tmp_path_factory)


def test_robot_outline_matches_the_kinematics(run: RunAnalysis) -> None:
    q = run.q[0]
    out = robot_outline(run, q)
    x, y = q[run.joints.index("x")], q[run.joints.index("y")]
    np.testing.assert_allclose(out.cart.mean(axis=0), [x, y], atol=1e-12)  # cart centred on the base
    np.testing.assert_allclose(out.arm[0], [x, y], atol=1e-12)  # the arm starts at the base
    np.testing.assert_allclose(out.end_effector, run.pose[0], atol=1e-12)
    np.testing.assert_allclose(out.arm[-1], run.pose[0][:2], atol=1e-12)
    # the arm's links have the chain's link lengths (the joint offsets after the base)
    chain = run.case_study.chain
    first = run.joints.index("q1")
    links = [float(np.hypot(*chain.offsets[k])) for k in range(first + 1, len(run.joints))]
    lengths = np.hypot(*np.diff(out.arm, axis=0).T)
    np.testing.assert_allclose(lengths[: len(links)], links, rtol=1e-12)
    assert min(links) > 0
