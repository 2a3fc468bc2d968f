"""Tests of the planar normalized screws and their convention."""

from __future__ import annotations

import numpy as np

from singularity_avoidance.twists import joint_twists, prismatic_twist, revolute_twist


def test_revolute_twist_convention() -> None:
    np.testing.assert_array_equal(revolute_twist([2.0, 3.0]), [1.0, 3.0, -2.0])
    np.testing.assert_array_equal(revolute_twist([2.0, 3.0], reference=[1.0, 1.0]),
                                  [1.0, 2.0, -1.0])
    np.testing.assert_array_equal(revolute_twist([2.0, 3.0], sign=-1), [1.0, -3.0, 2.0])


def test_revolute_twist_is_velocity_of_point_at_reference() -> None:
    # v_O = ω k × (O − p) for a unit rotation about p.
    p, o = np.array([0.7, -1.2]), np.array([2.0, 0.5])
    r = o - p
    np.testing.assert_allclose(revolute_twist(p, o)[1:], [-r[1], r[0]])


def test_prismatic_twist_ignores_reference() -> None:
    np.testing.assert_array_equal(prismatic_twist([0.6, 0.8]), [0.0, 0.6, 0.8])
    np.testing.assert_array_equal(prismatic_twist([0.6, 0.8], sign=-1), [0.0, -0.6, -0.8])


def test_joint_twists_matches_single_functions() -> None:
    rev = [True, False, True]
    points = np.array([[1.0, 2.0], [5.0, 5.0], [-1.0, 0.5]])
    axes = np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    out = joint_twists(rev, points, axes, reference=(0.5, 0.5), sign=-1)
    np.testing.assert_array_equal(out[:, 0], revolute_twist(points[0], (0.5, 0.5), -1))
    np.testing.assert_array_equal(out[:, 1], prismatic_twist(axes[1], -1))
    np.testing.assert_array_equal(out[:, 2], revolute_twist(points[2], (0.5, 0.5), -1))
