"""Benchmark: a network simulated on the fly vs flattened first, against a plain solve_ivp loop.

Run: ``python benchmarks/bench_network.py [--repeat N]``. The network is ``n`` independent
two-location toggles (instance i flips every ``1.1 + 0.2 i`` time units: 2**n product
locations, of which a run to t = 2.4 visits a handful). Three ways, interleaved, medians of
``--repeat`` rounds, each from scratch (composition and compilation included):

* *on the fly*: ``simulate`` on :class:`~hybrid_automata.network.ProductAutomaton`;
* *flatten + simulate*: :func:`~hybrid_automata.network.flatten` (every reachable product
  location, guards ignored), then ``simulate``;
* *baseline*: a hand-written ``scipy.integrate.solve_ivp`` loop with one terminal event per
  clock (the same tolerances), no automaton at all.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np
import scipy.integrate

from hybrid_automata.network import (
    Component,
    ComponentEdge,
    ComponentLocation,
    Instance,
    Network,
    ProductAutomaton,
    flatten,
    instantiate,
    simulate_network,
)
from hybrid_automata.simulate import simulate

OPTS = {"t_end": 2.4, "rtol": 1e-10, "atol": 1e-12}


def toggles(periods: list[float]) -> Network:
    """Independent two-location toggles: instance i flips every periods[i] (a local label)."""
    toggle = Component(
        "toggle",
        ("c",),
        (ComponentLocation("on", {"c": "1"}, "c <= P"), ComponentLocation("off", {"c": "1"}, "c <= P")),
        (
            ComponentEdge("on", "off", "flip", "c >= P", {"c": "0"}),
            ComponentEdge("off", "on", "flip", "c >= P", {"c": "0"}),
        ),
        ("flip",),
        {"P": None},
    )
    comps = tuple(
        instantiate(Instance(f"s{i}", toggle, {"c": f"c{i}"}, {"P": p})) for i, p in enumerate(periods)
    )
    names = tuple(f"c{i}" for i in range(len(periods)))
    return Network("toggles", comps, names, {}, {c.name: "on" for c in comps}, dict.fromkeys(names, 0.0))


def periods(n: int) -> list[float]:
    return [1.1 + 0.2 * i for i in range(n)]


def on_the_fly(n: int) -> int:
    return len(simulate_network(ProductAutomaton(toggles(periods(n))), **OPTS).jumps)


def flattened(n: int) -> int:
    return len(simulate(flatten(toggles(periods(n))), **OPTS).jumps)


def baseline(n: int) -> int:
    ps = np.array(periods(n))
    t, y, jumps = 0.0, np.zeros(n), 0
    while t < OPTS["t_end"]:
        events = []
        for i in range(n):

            def ev(tt: float, yy: np.ndarray, i: int = i) -> float:
                return float(yy[i] - ps[i])

            ev.terminal = True  # type: ignore[attr-defined]
            ev.direction = 1  # type: ignore[attr-defined]
            events.append(ev)
        sol = scipy.integrate.solve_ivp(
            lambda tt, yy: np.ones(n),
            (t, OPTS["t_end"]),
            y,
            events=events,
            rtol=OPTS["rtol"],
            atol=OPTS["atol"],
            max_step=OPTS["t_end"] / 100,
        )
        t, y = float(sol.t[-1]), sol.y[:, -1].copy()
        if sol.status == 1:
            for i, te in enumerate(sol.t_events):
                if len(te):
                    y[i] = 0.0
                    jumps += 1
        else:
            break
    return jumps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    ways: dict[str, Callable[[int], int]] = {
        "on the fly": on_the_fly,
        "flatten + simulate": flattened,
        "baseline solve_ivp": baseline,
    }
    print("| toggles | product locations | jumps | " + " | ".join(f"{w} (s)" for w in ways) + " |")
    print("|---|---|---|" + "---|" * len(ways))
    for n in (4, 8, 10):
        times: dict[str, list[float]] = {w: [] for w in ways}
        counts = {w: fn(n) for w, fn in ways.items()}  # warm-up (imports, lambdify caches)
        for _ in range(args.repeat):
            for w, fn in ways.items():
                t0 = time.perf_counter()
                fn(n)
                times[w].append(time.perf_counter() - t0)
        assert len(set(counts.values())) == 1, counts
        cells = " | ".join(f"{statistics.median(times[w]):.3f}" for w in ways)
        print(f"| {n} | {2**n} | {counts['on the fly']} | {cells} |")


if __name__ == "__main__":
    main()
