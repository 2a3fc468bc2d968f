"""The sample grid of a run (property checks): all segments at once, as one by one."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from examples import bouncing_ball, thermostat, water_tanks

from hybrid_automata.simulate import SimulationOptions, simulate
from hybrid_automata.trajectory import Trajectory
from hybrid_automata.verify.sample_grid import SampleGrid


def _reference(traj: Trajectory, points: int, max_dt: float | None) -> tuple[np.ndarray, np.ndarray]:
    """The grid segment by segment, written out: each segment's solver points and ``points``
    equally spaced times (and at most ``max_dt`` apart), its own end states exactly and its
    dense output (or the interpolated solver points) inside; the two sides of each jump."""
    ts, ys = [], []
    for k, seg in enumerate(traj.segments):
        if k >= 1 and k - 1 < len(traj.jumps):
            jp = traj.jumps[k - 1]
            ts += [jp.t, jp.t]
            ys += [[jp.state_before[v] for v in traj.variables], [jp.state_after[v] for v in traj.variables]]
        if not seg.t_end > seg.t_start:
            grid = np.array([seg.t_start])
        else:
            grid = np.union1d(seg.ts, np.linspace(seg.t_start, seg.t_end, points))
            if max_dt is not None:
                n = int(np.ceil((seg.t_end - seg.t_start) / max_dt)) + 1
                grid = np.union1d(grid, np.linspace(seg.t_start, seg.t_end, n))
            grid = grid[(grid >= seg.t_start) & (grid <= seg.t_end)]
        for t in grid:
            ts.append(t)
            if t <= seg.t_start or len(seg.ts) == 1:
                ys.append(seg.ys[0])
            elif t >= seg.t_end:
                ys.append(seg.ys[-1])
            elif seg.dense is not None:
                ys.append(np.asarray(seg.dense(np.array([t])), dtype=float)[:, 0])
            else:
                ys.append([np.interp(t, seg.ts, seg.ys[:, i]) for i in range(len(traj.variables))])
    return np.array(ts), np.array(ys, dtype=float).reshape(len(ts), len(traj.variables))


@pytest.mark.parametrize("record", ["dense", "samples", "jumps"])
@pytest.mark.parametrize(("points", "max_dt"), [(100, None), (5, None), (40, 0.05)])
def test_grid_of_all_segments_is_the_grid_segment_by_segment(
    record: str, points: int, max_dt: float | None
) -> None:
    runs = [
        simulate(bouncing_ball(), SimulationOptions(t_end=5.0, record=record)),  # many short segments, Zeno
        simulate(water_tanks(), SimulationOptions(t_end=3.0, record=record)),
        simulate(thermostat(), SimulationOptions(t_end=60.0, method="RK23", record=record)),
        simulate(thermostat(), SimulationOptions(t_end=60.0, method="DOP853", record=record)),
    ]
    for traj in runs:
        grid = SampleGrid.build(traj, points, max_dt)
        t, y = _reference(traj, points, max_dt)
        np.testing.assert_array_equal(grid.t, t)
        np.testing.assert_allclose(grid.y, y, rtol=1e-13, atol=1e-13)
        assert len(grid.j) == len(grid.seg) == len(grid.loc) == len(t)
        segment_points = grid.seg >= 0
        assert (np.diff(grid.seg[segment_points]) >= 0).all()  # segment order
        assert [grid.location(i) for i in range(len(t))][-1] == traj.segments[-1].location


def test_a_segment_of_no_duration_is_its_start() -> None:
    traj = simulate(bouncing_ball(), SimulationOptions(t_end=5.0))
    short = dataclasses.replace(traj.segments[1], t_end=traj.segments[1].t_start)
    traj = dataclasses.replace(traj, segments=[traj.segments[0], short, *traj.segments[2:]])
    grid = SampleGrid.build(traj, 10)
    np.testing.assert_array_equal(grid.t[grid.seg == 1], [short.t_start])
