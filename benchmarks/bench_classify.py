"""Benchmark of the symbolic classification of kinematic states (robot plug-in).

Run: ``python benchmarks/bench_classify.py [--repeat N]``. Prints a Markdown table:
the paper's 2P4R (6 joints, 20 secondary sets) and a 10-joint planar chain (2 prismatic +
8 revolute, 120 sets), each *cold* (no cache, sympy caches cleared), *warm (disk)*
(in-memory cache cleared, the JSON file on disk read back) and *warm (memory)* (the
in-process cache). Times are the best of ``--repeat`` runs, in a temporary cache directory.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from sympy.core.cache import clear_cache

from singularity_avoidance.cache import DeterminantCache
from singularity_avoidance.chain import PlanarChain, paper_2p4r
from singularity_avoidance.states import classify

__all__ = ["chain_2p4r", "chain_10_joints", "main"]


def chain_2p4r() -> PlanarChain:
    """The paper's 2P4R."""
    return paper_2p4r()


def chain_10_joints() -> PlanarChain:
    """A mobile base (x, y, phi) carrying a 7R arm: 10 joints, C(10, 3) = 120 sets."""
    joints: list[dict[str, object]] = [
        {"name": "x", "type": "prismatic", "axis": [1, 0]},
        {"name": "y", "type": "prismatic", "axis": [0, 1]},
        {"name": "phi", "type": "revolute"},
        {"name": "q1", "type": "revolute", "offset": [0.2, 0.1]},
    ]
    joints += [{"name": f"q{k}", "type": "revolute", "offset": 1.0 + 0.25 * k} for k in range(2, 8)]
    return PlanarChain.from_dict({"joints": joints, "initial": {str(j["name"]): 0.1 for j in joints}})


def _best(fn: Callable[[], object], repeat: int, before: Callable[[], None]) -> float:
    best = float("inf")
    for _ in range(repeat):
        before()
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def measure(
    chain: PlanarChain, initial: list[str], repeat: int, directory: Path
) -> tuple[float, float, float]:
    """(cold, warm disk, warm memory) seconds for classifying ``chain``."""
    cache = DeterminantCache(directory)

    def wipe() -> None:
        clear_cache()  # sympy's own memoization, so that every cold run is cold
        DeterminantCache.clear_memory()
        for f in directory.glob("*.json"):
            f.unlink()

    cold = _best(lambda: classify(chain, initial, cache=cache), repeat, wipe)
    disk = _best(lambda: classify(chain, initial, cache=cache), repeat, DeterminantCache.clear_memory)
    memory = _best(lambda: classify(chain, initial, cache=cache), repeat, lambda: None)
    return cold, disk, memory


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (best kept)")
    args = parser.parse_args(argv)
    import sympy

    print(
        f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} CPUs; Python {platform.python_version()}, sympy {sympy.__version__}"
    )
    print(f"command: python benchmarks/bench_classify.py --repeat {args.repeat}")
    print()
    print("| chain | joints | sets | cold (s) | warm, disk (s) | warm, memory (s) |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        cases = [
            ("2P4R (paper)", chain_2p4r(), ["q1", "q2", "q3"]),
            ("2P1R base + 7R arm", chain_10_joints(), ["q5", "q6", "q7"]),
        ]
        for label, chain, initial in cases:
            cold, disk, memory = measure(chain, initial, args.repeat, Path(tmp))
            n_sets = len(classify(chain, initial, cache=DeterminantCache(Path(tmp))))
            print(f"| {label} | {chain.n} | {n_sets} | {cold:.3f} | {disk:.4f} | {memory:.5f} |")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
