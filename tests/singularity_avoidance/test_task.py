"""End-effector task profiles: minimum-jerk and cubic moves, targets, sums of moves."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from singularity_avoidance.task import EndEffectorTask, MoveSpec, TaskSpec, profile

PAPER_TASK = TaskSpec.model_validate({
    "duration": 25.0,
    "moves": [
        {"coordinate": "xe", "displacement": 2.0, "start": 0.0, "end": 10.0},
        {"coordinate": "ye", "displacement": 1.5, "start": 12.5, "end": 22.5},
        {"coordinate": "phie", "target": 0.52, "start": 0.0, "end": 25.0},
    ],
})
XI0 = (3.5, 4.0, 1.04)


def test_minimum_jerk_profile_values() -> None:
    assert profile("quintic", 0.0) == (0.0, 0.0, 0.0)
    assert profile("quintic", 1.0) == (1.0, 0.0, 0.0)
    assert profile("quintic", -0.3) == (0.0, 0.0, 0.0)
    assert profile("quintic", 1.7) == (1.0, 0.0, 0.0)
    p, dp, ddp = profile("quintic", 0.5)
    assert p == pytest.approx(0.5)
    assert dp == pytest.approx(1.875)  # the minimum-jerk peak speed 15/8
    assert ddp == pytest.approx(0.0, abs=1e-15)
    p, dp, ddp = profile("quintic", 0.25)
    assert p == pytest.approx(10 * 0.25**3 - 15 * 0.25**4 + 6 * 0.25**5)
    assert profile("cubic", 0.5) == pytest.approx((0.5, 1.5, 0.0))


@pytest.mark.parametrize("kind", ["quintic", "cubic"])
def test_profile_derivatives_match_finite_differences(kind: str) -> None:
    h = 1e-6
    for s in np.linspace(0.01, 0.99, 23):
        _, dp, ddp = profile(kind, float(s))  # type: ignore[arg-type]
        ahead, behind = profile(kind, s + h), profile(kind, s - h)  # type: ignore[arg-type]
        assert dp == pytest.approx((ahead[0] - behind[0]) / (2 * h), abs=1e-8)
        assert ddp == pytest.approx((ahead[1] - behind[1]) / (2 * h), abs=1e-7)


def test_minimum_jerk_is_rest_to_rest_and_smooth_at_the_ends() -> None:
    for s in (1e-9, 1 - 1e-9):
        _, dp, ddp = profile("quintic", s)
        assert abs(dp) < 1e-12 and abs(ddp) < 1e-6
    _, _, ddp_cubic = profile("cubic", 1e-9)
    assert ddp_cubic == pytest.approx(6.0)  # the cubic's acceleration jumps at the start


def test_paper_task_pose_velocity_acceleration() -> None:
    task = EndEffectorTask.from_spec(PAPER_TASK, XI0)
    p, v, a = task.evaluate(0.0)
    np.testing.assert_allclose(p, XI0)
    np.testing.assert_allclose(v, 0.0, atol=1e-15)
    p, v, _ = task.evaluate(5.0)  # mid-way along x; y not yet started
    assert p[0] == pytest.approx(3.5 + 1.0)
    assert v[0] == pytest.approx(2.0 * 1.875 / 10.0)
    assert p[1] == 4.0 and v[1] == 0.0
    p, v, _ = task.evaluate(11.0)  # the steady state between the two moves
    assert p[:2] == pytest.approx([5.5, 4.0]) and v[:2] == pytest.approx([0.0, 0.0], abs=1e-15)
    p, v, a = task.evaluate(25.0)
    assert p == pytest.approx([5.5, 5.5, 0.52])
    np.testing.assert_allclose(v, 0.0, atol=1e-15)
    np.testing.assert_allclose(a, 0.0, atol=1e-15)


def test_task_derivatives_match_finite_differences() -> None:
    task = EndEffectorTask.from_spec(PAPER_TASK, XI0)
    h = 1e-5
    for t in np.linspace(0.1, 24.9, 37):
        _, v, a = task.evaluate(float(t))
        p1, v1, _ = task.evaluate(float(t) + h)
        p0, v0, _ = task.evaluate(float(t) - h)
        np.testing.assert_allclose(v, (p1 - p0) / (2 * h), atol=1e-8)
        # 1e-6: at a move's start (t = 12.5 is on the grid) the jerk jumps, the difference is O(h).
        np.testing.assert_allclose(a, (v1 - v0) / (2 * h), atol=1e-6)


def test_target_versus_displacement() -> None:
    task = EndEffectorTask.from_spec(PAPER_TASK, XI0)
    phi_move = task.moves[2]
    assert phi_move.coordinate == 2
    assert phi_move.displacement == pytest.approx(0.52 - 1.04)
    by_displacement = TaskSpec.model_validate({
        "duration": 25.0,
        "moves": [{"coordinate": "phie", "displacement": -0.52, "start": 0.0, "end": 25.0}],
    })
    other = EndEffectorTask.from_spec(by_displacement, XI0)
    for t in (0.0, 3.0, 12.5, 25.0):
        assert other.pose(t)[2] == pytest.approx(task.pose(t)[2])
    # A target does not depend on the start value, a displacement does.
    shifted = EndEffectorTask.from_spec(PAPER_TASK, (0.0, 0.0, 0.3))
    assert shifted.pose(25.0)[2] == pytest.approx(0.52)
    assert EndEffectorTask.from_spec(by_displacement, (0.0, 0.0, 0.3)).pose(25.0)[2] == pytest.approx(-0.22)


def test_scaled_task_and_knots() -> None:
    task = EndEffectorTask.from_spec(PAPER_TASK, XI0)
    half = task.scaled(0.5)
    assert half.pose(25.0)[:2] == pytest.approx([4.5, 4.75])
    assert half.xi0 == task.xi0 and half.duration == 25.0
    assert task.knots == (0.0, 10.0, 12.5, 22.5, 25.0)


@pytest.mark.parametrize(
    ("move", "message"),
    [
        ({"coordinate": "xe", "displacement": 1.0, "start": 3.0, "end": 3.0}, "must be after start"),
        ({"coordinate": "xe", "start": 0.0, "end": 1.0}, "exactly one of displacement or target"),
        ({"coordinate": "xe", "displacement": 1.0, "target": 2.0, "start": 0.0, "end": 1.0},
         "exactly one of displacement or target"),
        ({"coordinate": "ze", "displacement": 1.0, "start": 0.0, "end": 1.0}, "coordinate"),
        ({"coordinate": "xe", "displacement": 1.0, "start": 0.0, "end": 1.0, "speed": 2}, "speed"),
    ],
)
def test_invalid_moves_are_rejected(move: dict[str, object], message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        MoveSpec.model_validate(move)


def _overlapping_moves(kind: str) -> tuple[EndEffectorTask, np.ndarray]:
    """A task of three moves (two of them overlapping on x_e) and times before, inside and
    after them, the moves' ends included."""
    spec = TaskSpec.model_validate({
        "duration": 25.0,
        "moves": [
            {"coordinate": "xe", "displacement": 2.0, "start": 0.0, "end": 10.0, "profile": kind},
            {"coordinate": "ye", "displacement": -1.5, "start": 12.5, "end": 22.5, "profile": kind},
            {"coordinate": "xe", "displacement": 0.3, "start": 5.0, "end": 7.0, "profile": kind},
        ],
    })
    times = np.concatenate([np.linspace(-1.0, 26.0, 541), [0.0, 5.0, 7.0, 10.0, 12.5, 22.5, 25.0]])
    return EndEffectorTask.from_spec(spec, XI0), times


@pytest.mark.parametrize("kind", ["quintic", "cubic"])
def test_hot_path_pose_and_rate_equal_evaluate_bit_for_bit(kind: str) -> None:
    task, times = _overlapping_moves(kind)
    for t in times:
        p, v = task.pose_and_rate(float(t))
        want_p, want_v, _ = task.evaluate(float(t))
        assert p == want_p.tolist() and v == want_v.tolist()


@pytest.mark.parametrize("kind", ["quintic", "cubic"])
def test_pose_and_rate_grid_equals_the_point_version(kind: str) -> None:
    """The grid version over times before, inside and after overlapping moves, the moves'
    ends included: the point version's values to round-off (numpy's ``**`` is not C's
    ``pow``), exactly where a move has not started or has ended."""
    task, times = _overlapping_moves(kind)
    p, v = task.pose_and_rate_grid(times)
    assert p.shape == v.shape == (3, len(times))
    want = [task.pose_and_rate(float(t)) for t in times]
    want_p = np.array([w[0] for w in want]).T
    want_v = np.array([w[1] for w in want]).T
    np.testing.assert_allclose(p, want_p, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(v, want_v, rtol=1e-14, atol=1e-15)
    resting = (times <= 0.0) | (times >= 22.5)
    np.testing.assert_array_equal(p[:, resting], want_p[:, resting])
    np.testing.assert_array_equal(v[:, resting], want_v[:, resting])
