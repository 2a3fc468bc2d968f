"""Trajectories: sampling, hybrid time domain, the JSON contract, CSV, atomic writes."""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from hybrid_automata.io import atomic_path, atomic_write_text
from hybrid_automata.simulate import simulate
from hybrid_automata.trajectory import Trajectory

from .examples import bouncing_ball, water_tanks


@pytest.fixture(scope="module")
def tanks() -> Trajectory:
    return simulate(water_tanks(), t_end=6.0, rtol=1e-10, atol=1e-12)


def test_sample_is_right_continuous_at_jumps(tanks: Trajectory) -> None:
    t1, t2 = (jp.t for jp in tanks.jumps)
    assert t1 == pytest.approx(2.0, abs=1e-9) and t2 == pytest.approx(5.0, abs=1e-9)
    states, locs, js = tanks.sample([0.0, 1.0, t1, 3.5, t2, 6.0])
    assert locs == ["q1", "q1", "q2", "q2", "q1", "q1"]
    assert list(js) == [0, 0, 1, 1, 2, 2]
    np.testing.assert_allclose(states[1], [1.25, 0.5], atol=1e-9)
    np.testing.assert_allclose(states[3], [0.75, 0.375], atol=1e-9)
    _, left_locs, left_js = tanks.sample([t1, t2], side="left")
    assert left_locs == ["q1", "q2"] and list(left_js) == [0, 1]
    # Outside the run: the first/last state.
    out, out_locs, _ = tanks.sample([-1.0, 7.0])
    assert out_locs == ["q1", "q1"]
    np.testing.assert_allclose(out[0], [1.0, 1.0])


def test_sample_left_and_right_differ_across_a_reset() -> None:
    tr = simulate(bouncing_ball(), t_end=1.0, rtol=1e-10, atol=1e-12)
    t_hit = tr.jumps[0].t
    right, _, jr = tr.sample([t_hit])
    left, _, jl = tr.sample([t_hit], side="left")
    assert jl[0] == 0 and jr[0] == 1
    assert left[0, 1] == pytest.approx(tr.jumps[0].state_before["v"])
    assert right[0, 1] == pytest.approx(tr.jumps[0].state_after["v"])
    assert right[0, 1] == pytest.approx(-0.8 * left[0, 1])


def test_sample_uses_dense_output_between_points(tanks: Trajectory) -> None:
    ts = np.linspace(0.0, 2.0, 37)
    states, _, _ = tanks.sample(ts)
    np.testing.assert_allclose(states[:, 0], 1.0 + 0.25 * ts, atol=1e-9)
    np.testing.assert_allclose(states[:, 1], 1.0 - 0.5 * ts, atol=1e-9)


def test_hybrid_time_domain(tanks: Trajectory) -> None:
    dom = tanks.hybrid_time_domain()
    assert [j for _, _, j in dom] == list(range(len(dom)))
    assert dom[0][0] == 0.0 and dom[-1][1] == 6.0
    for (a0, a1, _), (b0, _, _) in itertools.pairwise(dom):
        assert a0 <= a1 == b0
    assert [d[1] for d in dom[:-1]] == [jp.t for jp in tanks.jumps]
    assert tanks.locations_visited == ["q1", "q2", "q1"]


def test_points_and_dense_points(tanks: Trajectory) -> None:
    ts, js, ys, locs = tanks.points()
    assert len(ts) == len(js) == len(ys) == len(locs)
    assert np.all(np.diff(ts) >= 0)
    dts, djs, _dys, _dlocs = tanks.dense_points(per_segment=50)
    assert len(dts) >= 50 * len(tanks.segments) - 10
    assert np.all(np.diff(djs) >= 0)


def test_json_contract(tanks: Trajectory) -> None:
    doc = json.loads(tanks.to_json())
    assert {"automaton", "termination", "jumps", "final"} <= set(doc)
    assert doc["automaton"] == "water_tanks"
    assert set(doc["termination"]) == {"cause", "t", "location", "message"}
    assert doc["termination"]["cause"] == "t_end"
    assert isinstance(doc["termination"]["t"], float)
    assert len(doc["jumps"]) == 2
    for k, jp in enumerate(doc["jumps"], start=1):
        assert {"t", "j", "source", "target", "label", "state_before", "state_after"} <= set(jp)
        assert jp["j"] == k and isinstance(jp["t"], float)
        assert set(jp["state_before"]) == set(jp["state_after"]) == {"x1", "x2"}
    assert doc["jumps"][0]["label"] == "to2" and doc["jumps"][0]["source"] == "q1"
    assert set(doc["final"]) == {"t", "location", "state"}
    assert doc["final"]["t"] == 6.0 and doc["final"]["location"] == "q1"
    assert set(doc["final"]["state"]) == {"x1", "x2"}


def test_json_null_label_and_non_finite_values() -> None:
    from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text

    m = HybridAutomaton(
        "nolabel",
        ("x",),
        (location_from_text("a", {"x": "1"}), location_from_text("b", {"x": "0"})),
        (edge_from_text("a", "b", None, "x >= 1"),),
        "a",
        {"x": 0.0},
    )
    tr = simulate(m, t_end=2.0)
    doc = json.loads(tr.to_json())
    assert doc["jumps"][0]["label"] is None
    tr.stats["weird"] = math.inf
    assert json.loads(tr.to_json())["stats"]["weird"] == "inf"  # stays standard JSON


def test_csv_round_trip(tanks: Trajectory) -> None:
    text = tanks.to_csv()
    rows = list(csv.DictReader(io.StringIO(text)))
    ts, js, ys, locs = tanks.points()
    assert list(rows[0]) == ["t", "j", "location", "x1", "x2"]
    assert len(rows) == len(ts)
    np.testing.assert_array_equal([float(r["t"]) for r in rows], ts)  # repr round-trips exactly
    np.testing.assert_array_equal([[float(r["x1"]), float(r["x2"])] for r in rows], ys)
    assert [int(r["j"]) for r in rows] == list(js) and [r["location"] for r in rows] == locs
    times = [0.0, 1.5, 2.0, 4.0]
    rows = list(csv.DictReader(io.StringIO(tanks.to_csv(times))))
    states, slocs, _ = tanks.sample(times)
    assert [float(r["t"]) for r in rows] == times and [r["location"] for r in rows] == slocs
    np.testing.assert_array_equal([[float(r["x1"]), float(r["x2"])] for r in rows], states)


def test_write_json_and_csv(tanks: Trajectory, tmp_path: Path) -> None:
    jpath = tmp_path / "out" / "run.json"
    tanks.write_json(str(jpath))
    assert json.loads(jpath.read_text()) == json.loads(tanks.to_json())
    cpath = tmp_path / "run.csv"
    tanks.write_csv(str(cpath), times=[0.0, 1.0])
    assert cpath.read_text() == tanks.to_csv([0.0, 1.0])
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["out", "run.csv", "run.json"]


def test_atomic_write_failure_leaves_no_file(tmp_path: Path) -> None:
    target = tmp_path / "fig.png"
    with pytest.raises(RuntimeError, match="writer failed"), atomic_path(target) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("writer failed")
    assert list(tmp_path.iterdir()) == []
    # An existing file is kept intact when a rewrite fails.
    atomic_write_text(target, "old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path
        tmp.write_text("new, half")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]


def test_atomic_write_text_failing_encoding_leaves_no_file(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    with pytest.raises(UnicodeEncodeError):
        atomic_write_text(target, "é", encoding="ascii")
    assert list(tmp_path.iterdir()) == []


def test_trajectory_write_failure_leaves_no_file(
    tanks: Trajectory, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(self: Trajectory, indent: int | None = 2) -> str:
        raise ValueError("serialisation failed")

    monkeypatch.setattr(Trajectory, "to_json", broken)
    with pytest.raises(ValueError):
        tanks.write_json(str(tmp_path / "run.json"))
    assert list(tmp_path.iterdir()) == []
