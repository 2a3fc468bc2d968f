"""Runs to the first counterexample: random (hypothesis) vs guided (dual annealing on
robustness) vs PSY-TaLiRo 3.2.0, on

* ``ball``: ``specs/bouncing_ball.yaml``, property "impact speed below 6 m/s" (``v >= -6``;
  false for drop heights above 1.835 m, 47 % of the range);
* ``case``: ``specs/fig3_three_states.yaml``, property "joint rates stay below 3" over its
  ``verify:`` ranges (4 plug-in values; a switching cascade near a corner of the box).

For each seed (interleaved: seed 0 of every method, then seed 1, ...) it counts the
simulations until the first violation (at most ``--budget``) and the wall time, without
shrinking. Every method starts with an empty run cache. PSY-TaLiRo gets the same cost
function (simulate, then this package's robustness of the property) and its own
``DualAnnealing`` optimizer (scipy's, without local search) with ``min_cost=0``, over the
same box, ``iterations=budget``.

Run: ``python benchmarks/bench_falsify.py [--systems ball,case] [--methods random,guided,taliro]
[--seeds 5] [--budget 200]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import OrderedDict
from typing import Any

from hybrid_automata.verify import load_plan, search_property
from hybrid_automata.verify.campaign import Plan
from hybrid_automata.verify.search import check_run, clear_cache, run_example
from hybrid_automata.verify.section import Range

SYSTEMS = {
    "ball": ("specs/bouncing_ball.yaml", "impact speed below 6 m/s"),
    "case": ("specs/fig3_three_states.yaml", "joint rates stay below 3"),
}


class _Falsified(Exception):
    pass


def taliro(plan: Plan, prop: Any, seed: int, budget: int) -> tuple[int | None, int]:
    """PSY-TaLiRo's DualAnnealing on the same cost function: (runs to the first violation or
    None, runs made)."""
    import staliro
    from staliro.optimizers import DualAnnealing

    calls = {"n": 0, "first": None}
    names = [(v.group, v.name) for v in plan.varied]

    @staliro.costfunc
    def cost(inputs: Any) -> float:
        calls["n"] += 1
        values = {key: float(inputs.static[f"{key[0]}:{key[1]}"]) for key in names}
        res = check_run(prop, run_example(plan.builder, values, plan.section.constants))
        if not res.holds and calls["first"] is None:
            calls["first"] = calls["n"]
            raise _Falsified
        r = res.robustness
        return float(r) if r is not None else 1e300

    bounds: OrderedDict[str, tuple[float, float]] = OrderedDict()
    for v in plan.varied:
        assert isinstance(v.domain, Range)
        bounds[f"{v.group}:{v.name}"] = (v.domain.low, v.domain.high)
    options = staliro.TestOptions(static_inputs=bounds, iterations=budget, runs=1, seed=seed + 1)
    try:
        staliro.staliro(cost, DualAnnealing(min_cost=0.0), options)
    except _Falsified:
        pass
    except Exception as exc:  # the library may wrap our exception
        if calls["first"] is None:
            raise
        del exc
    return calls["first"], calls["n"]


def ours(
    plan: Plan, prop: Any, seed: int, budget: int, search: str, verbose: bool = False
) -> tuple[int | None, int]:
    count = {"n": 0}

    def tick() -> None:
        count["n"] += 1
        if verbose and count["n"] % 10 == 0:
            print(f"    ... {count['n']} runs", flush=True)

    res = search_property(prop, plan.builder, plan.varied, examples=budget, seed=seed,
                          constants=plan.section.constants, search=search, shrink=False, progress=tick)
    return (None if res.holds else res.examples), res.examples


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--systems", default="ball,case")
    parser.add_argument("--methods", default="random,guided,taliro")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--budget", type=int, default=200)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--verbose", action="store_true", help="print every 10th run")
    args = parser.parse_args()
    for system in args.systems.split(","):
        path, name = SYSTEMS[system]
        plan = load_plan(path)
        prop = next(p for p in plan.properties if p.name == name)
        print(f"{system}: {path} / {name!r}, budget {args.budget} runs, seeds 0..{args.seeds - 1}",
              flush=True)
        table: dict[str, list[tuple[int | None, float]]] = {m: [] for m in args.methods.split(",")}
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            for method in table:
                clear_cache()
                t0 = time.perf_counter()
                if method == "taliro":
                    first, _n = taliro(plan, prop, seed, args.budget)
                else:
                    first, _n = ours(plan, prop, seed, args.budget, method, args.verbose)
                dt = time.perf_counter() - t0
                table[method].append((first, dt))
                print(f"  seed {seed} {method:7s} first counterexample at run {first} ({dt:.1f} s)",
                      flush=True)
        for method, rows in table.items():
            found = [f for f, _ in rows if f is not None]
            med = statistics.median(found) if found else None
            print(f"  {method:7s} found in {len(found)}/{len(rows)} seeds; runs to first: "
                  f"{[f for f, _ in rows]}; median {med}; wall {sum(d for _, d in rows):.0f} s", flush=True)


if __name__ == "__main__":
    main()
