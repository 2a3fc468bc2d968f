"""Property checks per run: what ``hybrid verify`` pays per example besides the simulation.

Simulates ``--runs`` examples of the spec's ``verify:`` ranges (uniform draws, numpy seed 0,
as a campaign's ``run_example`` builds them), then checks every property on each run, each
time with fresh signal tables (``RunSignals``: nothing sampled yet), and prints the median
over ``--repeat`` rounds of the time per run: each property alone, and all of them sharing
one table per run (as a campaign does).

Run: ``python benchmarks/bench_checks.py specs/fig3_three_states.yaml --runs 30``
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np

from hybrid_automata.verify import load_plan
from hybrid_automata.verify.search import Run, RunSignals, check_run, run_example
from hybrid_automata.verify.section import Range


def _fresh(runs: list[Run]) -> list[Run]:
    return [Run(r.automaton, r.compiled, r.trajectory, r.constants, r.error, r.t0,
                RunSignals(r.trajectory, r.compiled) if r.trajectory is not None and r.compiled is not None
                else None) for r in runs]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("spec")
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    plan = load_plan(args.spec)
    rng = np.random.default_rng(0)
    runs = []
    for _ in range(args.runs):
        values: dict[tuple[str, str], Any] = {}
        for v in plan.varied:
            d = v.domain
            values[(v.group, v.name)] = (float(rng.uniform(d.low, d.high)) if isinstance(d, Range)
                                         else d.values[int(rng.integers(len(d.values)))])
        run = run_example(plan.builder, values, plan.section.constants)
        if run.trajectory is not None:
            runs.append(run)
    print(f"{args.spec}: {len(runs)} runs; ms per run (median of {args.repeat}):")
    for prop in plan.properties:
        times = []
        for _ in range(args.repeat):
            fresh = _fresh(runs)
            t0 = time.perf_counter()
            for run in fresh:
                check_run(prop, run)
            times.append(time.perf_counter() - t0)
        print(f"  {prop.name:38s} [{prop.kind}] {1e3 * statistics.median(times) / len(runs):8.3f}")
    times = []
    for _ in range(args.repeat):
        fresh = _fresh(runs)
        t0 = time.perf_counter()
        for run in fresh:
            for prop in plan.properties:
                check_run(prop, run)
        times.append(time.perf_counter() - t0)
    shared = 1e3 * statistics.median(times) / len(runs)
    print(f"  {'all properties, one table per run':38s} {'':10s}{shared:8.3f}")


if __name__ == "__main__":
    main()
