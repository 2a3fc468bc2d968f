"""Verification throughput: simulations per second of ``hybrid verify`` campaigns.

For each spec it first runs each campaign in this process counting the simulations it
makes (every distinct example, shrinking included; properties share runs), then times:

* ``command``: the campaign as ``hybrid verify SPEC --examples N --seed S`` runs it (one
  process, no batches: each property's examples in one hypothesis search), the figure of
  issue 11's target; imports and the spec's first load are not timed;
* ``jobs 1`` and ``jobs 2``: the campaign split into batches of ``N // 4`` examples
  (``--batch-size``, the parallel units), on one process and on two worker processes (same
  units, same simulations).

The plain baseline is a minimal hand-written ``solve_ivp`` loop of the bouncing ball
(terminal event on impact, reset, restart; the spec's method and tolerances, the simulator's
default step bound ``t_end / 100``, dense output) over the same drop heights and
restitutions as each campaign, in one process: it stops after the project's number of
impacts where the project's run ended ``zeno``, and at ``t_end`` otherwise, as the project's
run did. The same hand loop also runs on two worker processes (``hand loop x2``: the runs
dealt alternately to two forked workers of a ``ProcessPoolExecutor`` started inside the
timing, as ``--jobs 2`` starts its pool), the ceiling a two-job campaign can approach on the
machine. Medians of ``--repeat`` interleaved rounds; the last line gives each rate as a
fraction of its hand loop's on as many processes, the figure that does not move with the
machine's speed.

Run: ``python benchmarks/bench_verify.py [--specs ball,case] [--examples 50] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

import hybrid_automata.verify.runs as runs_module
from hybrid_automata.spec import load_spec
from hybrid_automata.verify import load_plan, run_campaign
from hybrid_automata.verify.runs import clear_cache

SPECS = {"ball": "specs/bouncing_ball.yaml", "case": "specs/fig3_three_states.yaml"}


def count_simulations(
    path: str, examples: int, seed: int, batch_size: int | None
) -> list[tuple[float, float, int, bool]]:
    """The campaign's simulations: ``(x0, e, jumps, zeno)`` of each (``x0``/``e`` NaN where
    the automaton has no such name; ``zeno``: whether the run ended so)."""
    plan = load_plan(path)
    real = runs_module.simulate
    runs: list[tuple[float, float, int, bool]] = []

    def counting(automaton: Any, *a: Any, **k: Any) -> Any:
        traj = real(automaton, *a, **k)
        x0 = float(automaton.initial_state.get("x", np.nan))
        runs.append((x0, float(automaton.parameters.get("e", np.nan)), len(traj.jumps),
                     traj.termination.cause == "zeno"))
        return traj

    runs_module.simulate = counting  # type: ignore[assignment]
    try:
        clear_cache()
        run_campaign(plan, examples=examples, seed=seed, batch_size=batch_size)
    finally:
        runs_module.simulate = real  # type: ignore[assignment]
    return runs


def campaign_time(path: str, examples: int, seed: int, batch_size: int | None, jobs: int) -> float:
    plan = load_plan(path)
    clear_cache()
    t0 = time.perf_counter()
    run_campaign(plan, examples=examples, seed=seed, jobs=jobs, batch_size=batch_size)
    return time.perf_counter() - t0


def hand_ball(
    h0: float, e: float, stop_after: int | None, *, g: float, t_end: float, rtol: float, atol: float
) -> int:
    """The bouncing ball by hand: integrate to the impact, reset, restart; stop after
    ``stop_after`` impacts (the project's zeno run of the same drop: the same work) or at
    ``t_end``. The spec's tolerances and the simulator's default step bound, dense output."""

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -g]

    def impact(_t: float, y: np.ndarray) -> float:
        return float(y[0])

    impact.terminal = True  # type: ignore[attr-defined]
    impact.direction = -1  # type: ignore[attr-defined]
    t, y, jumps = 0.0, np.array([h0, 0.0]), 0
    while t < t_end and (stop_after is None or jumps < stop_after):
        sol = solve_ivp(rhs, (t, t_end), y, events=impact, rtol=rtol, atol=atol, max_step=t_end / 100,
                        dense_output=True)
        if sol.status != 1:
            break
        t = float(sol.t_events[0][0])
        y = np.array([0.0, -e * sol.y_events[0][0][1]])
        jumps += 1
    return jumps


Run = tuple[float, float, int, bool]


def hand_runs(runs: list[Run], nominal: dict[str, float]) -> int:
    """The hand loop over ``runs`` (:func:`count_simulations`' tuples); the jumps made."""
    return sum(hand_ball(h0, e, jumps if zeno else None, **nominal) for h0, e, jumps, zeno in runs)


def hand_time(runs: list[Run], nominal: dict[str, float], workers: int) -> float:
    """Wall time of the hand loop over ``runs`` in this process (``workers`` 1) or dealt
    alternately to ``workers`` forked processes (the pool's start included)."""
    t0 = time.perf_counter()
    if workers <= 1:
        hand_runs(runs, nominal)
    else:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
            list(pool.map(hand_runs, [runs[k::workers] for k in range(workers)], [nominal] * workers))
    return time.perf_counter() - t0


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
        plain = count_simulations(path, n, args.seed, None)  # the command as typed: no batches
        spec = load_spec(path)
        opt = spec.options
        nominal = {"g": float(spec.automaton.parameters.get("g", 9.81)), "t_end": opt.t_end,
                   "rtol": opt.rtol, "atol": opt.atol}
        ball = key == "ball"
        rows: dict[str, tuple[int, list[float]]] = {
            "command": (len(plain), []), "hand loop (command)": (len(plain), []),
            "jobs 1": (len(runs), []), "jobs 2": (len(runs), []),
            "hand loop": (len(runs), []), "hand loop x2": (len(runs), []),
        }
        for _ in range(args.repeat):
            rows["command"][1].append(campaign_time(path, n, args.seed, None, 1))
            if ball:
                rows["hand loop (command)"][1].append(hand_time(plain, nominal, 1))
            rows["jobs 1"][1].append(campaign_time(path, n, args.seed, batch, 1))
            if ball:
                rows["hand loop"][1].append(hand_time(runs, nominal, 1))
            rows["jobs 2"][1].append(campaign_time(path, n, args.seed, batch, 2))
            if ball:
                rows["hand loop x2"][1].append(hand_time(runs, nominal, 2))
        print(f"{path}: --examples {n} --seed {args.seed}: {len(plain)} simulations, "
              f"{sum(r[2] for r in plain)} jumps (command); --batch-size {batch}: {len(runs)} simulations, "
              f"{sum(r[2] for r in runs)} jumps (jobs 1, jobs 2)")
        for name, (sims, ts) in rows.items():
            if ts:
                med = statistics.median(ts)
                print(f"  {name:20s} {med:7.2f} s  {sims / med:7.1f} simulations/s")
        if ball:
            print("  rate / hand loop's: " + ", ".join(
                f"{name} {statistics.median(rows[hand][1]) / statistics.median(rows[name][1]):.2f}"
                for name, hand in (("command", "hand loop (command)"), ("jobs 1", "hand loop"),
                                   ("jobs 2", "hand loop x2"))))

if __name__ == "__main__":
    main()
