"""What a run keeps under each ``record`` mode, and the memory limit."""

from __future__ import annotations

import numpy as np
import pytest

from hybrid_automata.discrete import RunStop
from hybrid_automata.model import HybridAutomaton, location_from_text
from hybrid_automata.options import SimulationOptions
from hybrid_automata.recording import TrajectoryRecorder

AUTOMATON = HybridAutomaton("decay", ("x",), (location_from_text("a", {"x": "-x"}),), (), "a", {"x": 1.0})


def _pieces(record: str) -> TrajectoryRecorder:
    rec = TrajectoryRecorder(AUTOMATON, SimulationOptions(record=record), {"segments": 0})
    for lo in (0.0, 1.0):  # two pieces of segment 0 (a chunked solver call)
        ts = np.linspace(lo, lo + 1.0, 5)
        rec.append(0, "a", ts, np.exp(-ts).reshape(-1, 1), None)
    return rec


@pytest.mark.parametrize(("record", "points"), [("dense", 9), ("samples", 9), ("jumps", 2)])
def test_pieces_of_one_segment_are_merged_and_thinned(record: str, points: int) -> None:
    rec = _pieces(record)
    assert len(rec.segments) == 1 and rec.stats["segments"] == 2
    seg = rec.segments[0]
    assert (seg.t_start, seg.t_end) == (0.0, 2.0) and len(seg.ts) == points
    assert seg.ys[-1, 0] == pytest.approx(np.exp(-2.0))


def test_the_memory_limit_stops_the_run() -> None:
    rec = TrajectoryRecorder(AUTOMATON, SimulationOptions(max_memory_mb=1e-4), {"segments": 0})
    with pytest.raises(RunStop) as stop:
        rec.append(0, "a", np.linspace(0, 1, 100), np.zeros((100, 1)), None)
    assert stop.value.cause == "memory_limit"
