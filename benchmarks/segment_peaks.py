"""Peak joint rate of every flow segment of one run (the switching cascades of
docs/verification.md, "What the findings mean").

Simulates SPEC with the ``PATH=VALUE`` overrides and prints, per segment of positive duration,
its location, time span and the largest ``|qdot_*|`` (m/s or rad/s) over the run's sample grid
(``SampleGrid``, 200 points per segment plus the solver's own), then the termination.

Run: ``python benchmarks/segment_peaks.py SPEC [PATH=VALUE ...]``, e.g.
``python benchmarks/segment_peaks.py specs/fig2_four_states.yaml robot.initial.q1=1.5 \
robot.initial.q2=-1.5 task.moves.0.displacement=2.0 task.moves.1.displacement=2.0``
"""

from __future__ import annotations

import sys

import numpy as np

from hybrid_automata.runtime import CompiledAutomaton
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec
from hybrid_automata.verify.sample_grid import SampleGrid
from hybrid_automata.verify.sampling import SignalTable


def main() -> None:
    path, *pairs = sys.argv[1:]
    spec = load_spec(path, overrides=dict(p.split("=", 1) for p in pairs))
    compiled = CompiledAutomaton(spec.automaton)
    traj = simulate(spec.automaton, spec.options, compiled=compiled)
    grid = SampleGrid.build(traj, 200)
    table = SignalTable(grid, compiled)
    rates = [s.name for s in spec.automaton.signals if s.name.startswith("qdot_")]
    peak = np.max(np.abs(np.vstack([table.name(n) for n in rates])), axis=0)
    for k, seg in enumerate(traj.segments):
        mine = grid.seg == k
        if mine.any() and seg.t_end > seg.t_start:
            span = f"{seg.t_start:9.4f} .. {seg.t_end:9.4f} s"
            print(f"{seg.location:4s} {span}  peak |qdot| {peak[mine].max():.3g}")
    print(traj.termination)


if __name__ == "__main__":
    main()
