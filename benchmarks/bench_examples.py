"""What a campaign pays per example besides the simulation itself.

Each example of ``hybrid verify`` loads the spec with its own ``--set`` values and simulates a
model that differs from the last one only in those numbers. This benchmark draws ``--runs``
such examples (uniform over ``--range`` for every name in ``--vary``) and times, per example:
loading the spec with the overrides, the first simulation of the new model (with whatever it
compiles) and a second simulation of the same model (nothing left to compile). The difference
of the two simulations is the per-example setup cost. Medians over the examples.

``--campaign N`` instead runs N in-process campaigns of the spec (``run_campaign``, the
spec's own ``verify:`` section, ``--examples``, seed 0), for a deterministic instruction count
under valgrind, e.g.::

    PYTHONHASHSEED=0 valgrind --tool=callgrind python benchmarks/bench_examples.py \\
        specs/bouncing_ball.yaml --campaign 1 --examples 50 --batch-size 12

(subtract the count of ``--campaign 0``: the imports).

Run: ``python benchmarks/bench_examples.py specs/thermostat.yaml --vary k --range 0.05 0.15``
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec


def per_example(path: str, names: list[str], low: float, high: float, runs: int) -> None:
    spec = load_spec(path)
    simulate(spec.automaton, spec.options)  # warm-up: imports, the nominal model's code
    rng = np.random.default_rng(0)
    loads, first, again = [], [], []
    for _ in range(runs):
        overrides = {n: repr(float(rng.uniform(low, high))) for n in names}
        t0 = time.perf_counter()
        example = load_spec(path, overrides=overrides)
        t1 = time.perf_counter()
        simulate(example.automaton, example.options)
        t2 = time.perf_counter()
        simulate(example.automaton, example.options)
        t3 = time.perf_counter()
        loads.append(t1 - t0)
        first.append(t2 - t1)
        again.append(t3 - t2)
    load, sim1, sim2 = (1e3 * statistics.median(x) for x in (loads, first, again))
    print(f"{path} --vary {','.join(names)} in [{low:g}, {high:g}], {runs} examples (medians):")
    print(f"  load {load:.2f} ms, first simulation {sim1:.2f} ms, again {sim2:.2f} ms: "
          f"setup {sim1 - sim2:+.2f} ms per example")


def campaigns(path: str, n: int, examples: int | None, batch_size: int | None) -> None:
    from hybrid_automata.verify import load_plan, run_campaign
    from hybrid_automata.verify.search import clear_cache

    plan = load_plan(path)
    for _ in range(n):
        clear_cache()
        t0 = time.perf_counter()
        run_campaign(plan, examples=examples, seed=0, batch_size=batch_size)
        print(f"campaign {time.perf_counter() - t0:.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("spec")
    parser.add_argument("--vary", default="", help="comma-separated names given to --set")
    parser.add_argument("--range", nargs=2, type=float, default=(0.5, 0.95), metavar=("LOW", "HIGH"))
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--campaign", type=int, default=None, help="run N in-process campaigns instead")
    parser.add_argument("--examples", type=int, default=None, help="examples per property (campaigns)")
    parser.add_argument("--batch-size", type=int, default=None, help="examples per unit (campaigns)")
    args = parser.parse_args()
    if args.campaign is not None:
        campaigns(args.spec, args.campaign, args.examples, args.batch_size)
        return
    names = [n for n in args.vary.split(",") if n]
    if not names:
        parser.error("--vary needs at least one name")
    per_example(args.spec, names, args.range[0], args.range[1], args.runs)


if __name__ == "__main__":
    main()
