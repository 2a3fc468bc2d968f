"""The missed-crossing scan's skip rule on and off (docs/semantics.md, "Skip rule").

Each system runs with the rule as shipped and with it off (every step of every segment
sampled), interleaved in one process: medians of ``--repeat`` rounds, the steps the scan
sampled, and the jump times compared (they must be equal).

* ``ball``, ``thermostat``, ``chain32``: the systems of ``bench_engine.py`` (short segments:
  up to ``crossing_scan.SKIP_MIN_STEPS`` steps get the rule in scalar code,
  ``step_bounds.short_segment_steps``, and are skipped only when every step is decided);
* ``peaks``: a rotation ``x = sin t`` switching at ``x = 0.5`` with ``max_step`` 0.05 (long
  segments of affine atoms: most steps provably hold no crossing);
* ``sine``: the same switching on ``sin(5 x) = 0`` (non-affine atoms: the rule cannot decide,
  its cost is the check that it cannot).

Run: ``python benchmarks/bench_skip_rule.py [--repeat 7]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import hybrid_automata.crossing_scan as crossing_scan
from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.simulate import SimulationOptions, simulate

sys.path.insert(0, str(Path(__file__).parent))
import bench_engine


def peaks() -> HybridAutomaton:
    rot = {"x": "v", "v": "-x"}
    return HybridAutomaton(
        name="peaks",
        variables=("x", "v"),
        locations=(location_from_text("low", rot, "x <= 0.5"), location_from_text("high", rot, "x >= 0.5")),
        edges=(
            edge_from_text("low", "high", None, "x >= 0.5"),
            edge_from_text("high", "low", None, "x <= 0.5"),
        ),
        initial_location="low",
        initial_state={"x": 0.0, "v": 1.0},
    )


def sine() -> HybridAutomaton:
    return HybridAutomaton(
        name="sin5x",
        variables=("x",),
        locations=(
            location_from_text("pos", {"x": "1"}, "sin(5*x) >= 0"),
            location_from_text("neg", {"x": "1"}, "sin(5*x) <= 0"),
        ),
        edges=(
            edge_from_text("pos", "neg", None, "sin(5*x) < 0"),
            edge_from_text("neg", "pos", None, "sin(5*x) > 0"),
        ),
        initial_location="pos",
        initial_state={"x": 0.0},
    )


def systems() -> list[tuple[str, HybridAutomaton, SimulationOptions]]:
    engine = {c.name: c for c in bench_engine.cases(False)}
    names = (("ball", "bouncing ball"), ("thermostat", "thermostat"), ("chain32", "N-chain, N=32"))
    out = [(name, engine[key].automaton, engine[key].options) for name, key in names]
    out.append(("peaks", peaks(), SimulationOptions(t_end=60.0, max_step=0.05, rtol=1e-9, atol=1e-11)))
    out.append(("sine", sine(), SimulationOptions(t_end=20.0, max_step=0.05, rtol=1e-9, atol=1e-11)))
    return out


def _sampled(automaton: HybridAutomaton, options: SimulationOptions) -> tuple[int, int, list[float]]:
    """Steps in all, steps the scan sampled, and the jump times of one run."""
    counts = [0, 0]
    real = crossing_scan.steps_to_scan

    def spy(events: Any, sol: Any) -> Any:
        need, kept = real(events, sol)
        counts[0] += len(sol.t) - 1
        counts[1] += len(sol.t) - 1 if need is None else int(need.sum())
        return need, kept

    crossing_scan.steps_to_scan = spy  # type: ignore[assignment]
    try:
        tr = simulate(automaton, options)
    finally:
        crossing_scan.steps_to_scan = real  # type: ignore[assignment]
    return counts[0], counts[1], [j.t for j in tr.jumps]


def _off(events: Any, sol: Any) -> Any:
    return None, events


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    real = crossing_scan.steps_to_scan
    threshold = crossing_scan.SKIP_MIN_STEPS
    print(f"Medians of {args.repeat} interleaved rounds (ms per run); SKIP_MIN_STEPS = {threshold}.")
    print()
    print("| system | steps | sampled with the rule | rule on (ms) | rule off (ms) | on / off | same jumps |")
    print("|---|---|---|---|---|---|---|")
    for name, automaton, options in systems():
        steps, sampled, jumps_on = _sampled(automaton, options)
        crossing_scan.steps_to_scan = _off  # type: ignore[assignment]
        jumps_off = [j.t for j in simulate(automaton, options).jumps]
        crossing_scan.steps_to_scan = real  # type: ignore[assignment]
        times: dict[bool, list[float]] = {True: [], False: []}
        for _ in range(args.repeat):
            for on in (True, False):
                crossing_scan.steps_to_scan = real if on else _off  # type: ignore[assignment]
                t0 = time.perf_counter()
                simulate(automaton, options)
                times[on].append((time.perf_counter() - t0) * 1e3)
        crossing_scan.steps_to_scan = real  # type: ignore[assignment]
        on, off = statistics.median(times[True]), statistics.median(times[False])
        same = jumps_on == jumps_off
        print(f"| {name} | {steps} | {sampled} | {on:.2f} | {off:.2f} | {on / off:.2f} | {same} |")


if __name__ == "__main__":
    main()
