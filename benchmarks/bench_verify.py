"""Verification throughput: simulations per second of ``hybrid verify`` campaigns.

For each spec it first runs the campaign in this process (``jobs=1``) counting the
simulations it makes (every distinct example, shrinking included; properties share runs),
then times the same campaign with ``--jobs 1`` and ``--jobs 2`` (spawned processes; same
units, same simulations). The plain baseline is a minimal hand-written ``solve_ivp`` loop of
the bouncing ball (terminal event on impact, reset, restart; same tolerances and end
time) over the same drop heights, restitutions and numbers of impacts, in one process.
Medians of ``--repeat`` interleaved rounds.

Run: ``python benchmarks/bench_verify.py [--specs ball,case] [--examples 50] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

import hybrid_automata.verify.search as search_module
from hybrid_automata.verify import load_plan, run_campaign
from hybrid_automata.verify.search import clear_cache

SPECS = {"ball": "specs/bouncing_ball.yaml", "case": "specs/fig3_three_states.yaml"}


def count_simulations(
    path: str, examples: int, seed: int, batch_size: int | None
) -> list[tuple[float, float, int]]:
    """The campaign's simulations: ``(x0, e, jumps)`` of each (``x0``/``e`` NaN where the
    automaton has no such name)."""
    plan = load_plan(path)
    real = search_module.simulate
    runs: list[tuple[float, float, int]] = []

    def counting(automaton: Any, *a: Any, **k: Any) -> Any:
        traj = real(automaton, *a, **k)
        x0 = float(automaton.initial_state.get("x", np.nan))
        runs.append((x0, float(automaton.parameters.get("e", np.nan)), len(traj.jumps)))
        return traj

    search_module.simulate = counting  # type: ignore[assignment]
    try:
        clear_cache()
        run_campaign(plan, examples=examples, seed=seed, batch_size=batch_size)
    finally:
        search_module.simulate = real  # type: ignore[assignment]
    return runs


def campaign_time(path: str, examples: int, seed: int, batch_size: int | None, jobs: int) -> float:
    plan = load_plan(path)
    clear_cache()
    t0 = time.perf_counter()
    run_campaign(plan, examples=examples, seed=seed, jobs=jobs, batch_size=batch_size)
    return time.perf_counter() - t0


def hand_ball(h0: float, e: float, jumps_max: int, g: float = 9.81, t_end: float = 10.0) -> int:
    """The bouncing ball by hand: integrate to the impact, reset; ``jumps_max`` impacts (the
    project's run of the same drop: same work) or ``t_end``."""

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -g]

    def impact(_t: float, y: np.ndarray) -> float:
        return float(y[0])

    impact.terminal = True  # type: ignore[attr-defined]
    impact.direction = -1  # type: ignore[attr-defined]
    t, y, jumps = 0.0, np.array([h0, 0.0]), 0
    while t < t_end and jumps < jumps_max:
        sol = solve_ivp(rhs, (t, t_end), y, events=impact, rtol=1e-10, atol=1e-12, dense_output=True)
        if sol.status != 1:
            break
        t = float(sol.t_events[0][0])
        y = np.array([0.0, -e * sol.y_events[0][0][1]])
        jumps += 1
    return jumps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--specs", default="ball,case")
    parser.add_argument("--examples", type=int, default=50)
    parser.add_argument("--case-examples", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    for key in args.specs.split(","):
        path = SPECS[key]
        n = args.examples if key == "ball" else args.case_examples
        batch = max(1, n // 4)
        runs = count_simulations(path, n, args.seed, batch)
        sims = len(runs)
        times: dict[str, list[float]] = {"jobs 1": [], "jobs 2": [], "hand loop": []}
        for _ in range(args.repeat):
            times["jobs 1"].append(campaign_time(path, n, args.seed, batch, 1))
            times["jobs 2"].append(campaign_time(path, n, args.seed, batch, 2))
            if key == "ball":
                t0 = time.perf_counter()
                for h0, e, jumps in runs:
                    hand_ball(h0, e, jumps)
                times["hand loop"].append(time.perf_counter() - t0)
        print(f"{path}: --examples {n} --batch-size {batch} --seed {args.seed}: {sims} simulations, "
              f"{sum(r[2] for r in runs)} jumps")
        for name, ts in times.items():
            if ts:
                med = statistics.median(ts)
                print(f"  {name:10s} {med:7.2f} s  {sims / med:7.1f} simulations/s")


if __name__ == "__main__":
    main()
