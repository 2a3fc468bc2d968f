"""Tests of forward kinematics."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from singularity_avoidance.chain import PlanarChain, paper_2p4r
from singularity_avoidance.kinematics import chain_geometry, end_effector_pose

postures = st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=6, max_size=6)


@settings(max_examples=30, deadline=None)
@given(postures)
def test_2p4r_closed_form(q: list[float]) -> None:
    chain = paper_2p4r()
    x, y, phi, q1, q2, q3 = q
    geometry = chain_geometry(chain, q)
    p2 = [x + 2.5 * np.cos(phi + q1), y + 2.5 * np.sin(phi + q1)]
    p3 = [p2[0] + 2.0 * np.cos(phi + q1 + q2), p2[1] + 2.0 * np.sin(phi + q1 + q2)]
    np.testing.assert_allclose(geometry.points[2:], [[x, y], [x, y], p2, p3], atol=1e-12)
    np.testing.assert_allclose(end_effector_pose(chain, q), [*p3, phi + q1 + q2 + q3],
                               atol=1e-12)


def test_prismatic_axis_and_offsets_are_in_the_moving_frame() -> None:
    chain = PlanarChain.from_dict({
        "joints": [
            {"name": "t", "type": "revolute"},
            {"name": "s", "type": "prismatic", "axis": [1, 0], "offset": [0.0, 1.0]},
            {"name": "u", "type": "revolute", "offset": 0.5},
        ],
        "end_effector": {"offset": [0.0, 0.25]},
        "initial": {"t": 0.0, "s": 0.0, "u": 0.0},
    })
    geometry = chain_geometry(chain, [np.pi / 2, 2.0, np.pi / 2])
    np.testing.assert_allclose(geometry.points[1], [-1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(geometry.axes[1], [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(geometry.points[2], [-1.0, 2.5], atol=1e-12)
    np.testing.assert_allclose(geometry.end_effector, [-1.0, 2.25, np.pi], atol=1e-12)
