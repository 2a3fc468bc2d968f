"""Verification throughput: simulations per second of ``hybrid verify`` campaigns.

For each spec it first runs the campaign in this process (``jobs=1``) counting the
simulations it makes (every distinct example, shrinking included; properties share runs),
then times the same campaign with ``--jobs 1`` and ``--jobs 2`` (spawned processes; same
units, same simulations). The plain baseline is a minimal hand-written ``solve_ivp`` loop of
the bouncing ball (terminal event on impact, reset, restart; same tolerances and end time)
over the same number of drop heights, in one process. Medians of ``--repeat`` interleaved
rounds.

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


def count_simulations(path: str, examples: int, seed: int, batch_size: int | None) -> int:
    plan = load_plan(path)
    real = search_module.simulate
    calls = {"n": 0}

    def counting(*a: Any, **k: Any) -> Any:
        calls["n"] += 1
        return real(*a, **k)

    search_module.simulate = counting  # type: ignore[assignment]
    try:
        clear_cache()
        run_campaign(plan, examples=examples, seed=seed, batch_size=batch_size)
    finally:
        search_module.simulate = real  # type: ignore[assignment]
    return calls["n"]


def campaign_time(path: str, examples: int, seed: int, batch_size: int | None, jobs: int) -> float:
    plan = load_plan(path)
    clear_cache()
    t0 = time.perf_counter()
    run_campaign(plan, examples=examples, seed=seed, jobs=jobs, batch_size=batch_size)
    return time.perf_counter() - t0


def hand_ball(h0: float, e: float, g: float = 9.81, t_end: float = 10.0) -> int:
    """The bouncing ball by hand: integrate to the impact, reset, until Zeno or ``t_end``."""

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -g]

    def impact(_t: float, y: np.ndarray) -> float:
        return float(y[0])

    impact.terminal = True  # type: ignore[attr-defined]
    impact.direction = -1  # type: ignore[attr-defined]
    t, y, jumps = 0.0, np.array([h0, 0.0]), 0
    while t < t_end and jumps < 1000:
        sol = solve_ivp(rhs, (t, t_end), y, events=impact, rtol=1e-10, atol=1e-12, dense_output=True)
        if sol.status != 1:
            break
        t = float(sol.t_events[0][0])
        y = np.array([0.0, -e * sol.y_events[0][0][1]])
        jumps += 1
        if abs(y[1]) < 1e-6:
            break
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
        sims = count_simulations(path, n, args.seed, batch)
        times: dict[str, list[float]] = {"jobs 1": [], "jobs 2": [], "hand loop": []}
        rng = np.random.default_rng(0)
        drops = rng.uniform(0.5, 3.0, sims)
        for _ in range(args.repeat):
            times["jobs 1"].append(campaign_time(path, n, args.seed, batch, 1))
            times["jobs 2"].append(campaign_time(path, n, args.seed, batch, 2))
            if key == "ball":
                t0 = time.perf_counter()
                for h in drops:
                    hand_ball(float(h), 0.8)
                times["hand loop"].append(time.perf_counter() - t0)
        print(f"{path}: --examples {n} --batch-size {batch} --seed {args.seed}: {sims} simulations")
        for name, ts in times.items():
            if ts:
                med = statistics.median(ts)
                print(f"  {name:10s} {med:7.2f} s  {sims / med:7.1f} simulations/s")


if __name__ == "__main__":
    main()
