"""Peak memory of a long run with bounded recording (issue 11).

A harmonic oscillator ``x' = v, v' = -x`` (one location, no jumps) is simulated for
``--t-end`` seconds with ``simulation.record`` = ``jumps`` (or ``--record``), RK45 at
``--rtol``. With ``jumps`` (or ``samples``) the solver is restarted every ~2000 steps and only
what is asked is kept, so memory stays flat; with ``dense`` every step and its interpolant are
kept. Prints the peak resident memory of this process (``ru_maxrss``), the run time and the
final state against the closed form ``x = cos t``.

Run: ``python benchmarks/bench_memory.py --t-end 1e6 --record jumps``.
"""

from __future__ import annotations

import argparse
import math
import resource
import time

from hybrid_automata.model import HybridAutomaton, location_from_text
from hybrid_automata.simulate import simulate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=1e6)
    ap.add_argument("--record", choices=["dense", "samples", "jumps"], default="jumps")
    ap.add_argument("--rtol", type=float, default=1e-6)
    args = ap.parse_args()
    flow = location_from_text("a", {"x": "v", "v": "-x"})
    m = HybridAutomaton("oscillator", ("x", "v"), (flow,), (), "a", {"x": 1.0, "v": 0.0})
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0 = time.perf_counter()
    tr = simulate(m, t_end=args.t_end, record=args.record, rtol=args.rtol, atol=args.rtol * 1e-2)
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"t_end={args.t_end:g} record={args.record} rtol={args.rtol:g}: {tr.termination.cause}, "
        f"{tr.stats['solver_calls']:.0f} solver calls, {tr.stats['rhs_evaluations']:.0f} RHS evaluations, "
        f"{wall:.1f} s; peak RSS {peak:.0f} MB (after imports {before:.0f} MB); "
        f"x(t_end) = {tr.final_state['x']:.6f} vs cos(t_end) = {math.cos(args.t_end):.6f}"
    )


if __name__ == "__main__":
    main()
