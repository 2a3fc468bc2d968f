"""Wall time of the engine at another revision against the working tree, in alternating processes.

Two versions of the package cannot share one process, and this shared machine's speed
drifts by up to 2x over minutes, so each round runs one process on ``REV``'s ``src/`` (taken
with ``git archive``) and then one on the working tree's, each simulating one of
``bench_engine.py``'s systems 25 times after 3 warm-up runs (median of the 25). The ratio
new / old is printed per round and as the median over the rounds.

Run: ``python benchmarks/compare_revisions.py REV [--systems ball,thermostat] [--rounds 8]``
(system names as ``bench_engine.py --only`` takes them).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def child(system: str) -> None:
    """Time ``system`` in this process and print the median ms per run."""
    import gc

    sys.path.insert(0, str(ROOT / "benchmarks"))
    import bench_engine

    from hybrid_automata.simulate import simulate

    case = next(c for c in bench_engine.cases(False) if c.name.startswith(system) or system in c.name)
    for _ in range(3):
        simulate(case.automaton, case.options)
    gc.freeze()
    times = []
    for _ in range(25):
        t0 = time.perf_counter()
        simulate(case.automaton, case.options)
        times.append(time.perf_counter() - t0)
    print(statistics.median(times) * 1e3)


def run(src: Path, system: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(src))
    out = subprocess.run(
        [sys.executable, __file__, "--child", system], env=env, check=True, capture_output=True, text=True
    )
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", nargs="?", help="the revision to compare with (e.g. a commit)")
    parser.add_argument("--systems", default="ball,thermostat")
    parser.add_argument("--rounds", type=int, default=8)
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child)
        return
    if not args.rev:
        parser.error("a revision is required")
    names = {"ball": "bouncing ball"}
    with tempfile.TemporaryDirectory() as tmp:
        archive = Path(tmp) / "src.tar"
        subprocess.run(["git", "-C", str(ROOT), "archive", "-o", str(archive), args.rev, "src"], check=True)
        with tarfile.open(archive) as tar:
            tar.extractall(tmp, filter="data")
        old_src, new_src = Path(tmp) / "src", ROOT / "src"
        for system in args.systems.split(","):
            key = names.get(system, system)
            ratios = []
            for _ in range(args.rounds):
                old = run(old_src, key)
                new = run(new_src, key)
                ratios.append(new / old)
            shown = " ".join(f"{r:.3f}" for r in ratios)
            median = statistics.median(ratios)
            print(f"{system}: new / old per round {shown}; median {median:.3f}", flush=True)


if __name__ == "__main__":
    main()
