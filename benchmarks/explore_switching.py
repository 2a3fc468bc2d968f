"""Screen a switching rule over the widened verify ranges: the 2^4 corners plus N random points.

For each point (q1 ∈ [1.3, 2.0], q2 ∈ [−1.8, −1.1] rad, x move ∈ [0.5, 3.0] m,
y move ∈ [0.5, 2.5] m; random points uniform, numpy seed 1) it simulates SPEC with the point
and the extra ``--set`` overrides, and checks: termination at t_end, peak |q̇| ≤ 3 (integrator
points plus 100 points per segment), tracking ≤ 1e-6 (m, rad) and the minimum γ of the active
non-constant state ≥ 1 − 1e-6. Prints the failing points and a summary line; 2 processes.
A screening tool (docs/robust-switching.md, "Remedies tried"); the campaigns use ``hybrid verify``.

Run: ``python benchmarks/explore_switching.py SPEC N [PATH=VALUE ...]``, e.g.
``python benchmarks/explore_switching.py specs/fig3_three_states.yaml 150 \
avoidance.maneuver.start_acceleration=zero``
"""

from __future__ import annotations

import itertools
import multiprocessing as mp
import sys
from typing import Any

import numpy as np

from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec
from singularity_avoidance.analysis import case_study_of
from singularity_avoidance.dynamics import AvoidanceDynamics

RANGES = {
    "robot.initial.q1": (1.3, 2.0),
    "robot.initial.q2": (-1.8, -1.1),
    "task.moves.0.displacement": (0.5, 3.0),
    "task.moves.1.displacement": (0.5, 2.5),
}


def run(args: tuple[str, dict[str, float], dict[str, str]]) -> tuple[dict[str, float], dict[str, Any]]:
    spec_path, point, extra = args
    spec = load_spec(spec_path, overrides={**{k: repr(v) for k, v in point.items()}, **extra})
    traj = simulate(spec.automaton, spec.options)
    cs = case_study_of(spec.automaton)
    dyn = AvoidanceDynamics(cs)
    peak, err, min_gamma = 0.0, 0.0, float("inf")
    for seg in traj.segments:
        for t in np.union1d(seg.ts, np.linspace(seg.t_start, seg.t_end, 100)):
            y = seg.state_at(float(t))
            peak = max(peak, float(np.max(np.abs(dyn.joint_rates(seg.location, float(t), y)))))
            e = cs.task.pose(float(t)) - dyn.kin.pose(y[: dyn.n])
            err = max(err, float(np.hypot(e[0], e[1])), abs(float(e[2])))
            if not cs.is_constant(seg.location):
                min_gamma = min(min_gamma, dyn.gamma(seg.location, y[: dyn.n]))
    jumps = [(j.source, j.target, round(j.t, 3)) for j in traj.jumps]
    return point, {"cause": traj.termination.cause, "t": traj.t_final, "peak": peak, "err": err,
                   "min_gamma": min_gamma, "jumps": jumps}


def main() -> int:
    spec_path, n_random = sys.argv[1], int(sys.argv[2])
    extra = dict(a.split("=", 1) for a in sys.argv[3:])
    points = [dict(zip(RANGES, c, strict=True)) for c in itertools.product(*RANGES.values())]
    rng = np.random.default_rng(1)
    points += [{k: round(float(rng.uniform(*v)), 4) for k, v in RANGES.items()} for _ in range(n_random)]
    with mp.Pool(2) as pool:
        results = pool.map(run, [(spec_path, p, extra) for p in points], chunksize=2)
    failing = 0
    for point, r in results:
        ok = r["cause"] == "t_end" and r["peak"] <= 3 and r["err"] <= 1e-6 and r["min_gamma"] >= 1 - 1e-6
        if not ok:
            failing += 1
            print("FAIL", list(point.values()), r["cause"], f"t={r['t']:.4g} peak={r['peak']:.3g}",
                  f"{len(r['jumps'])} jumps", r["jumps"][:8])
    print(f"{spec_path} {extra}: {len(results)} runs, {failing} failing; "
          f"max peak {max(r['peak'] for _, r in results):.3g}; "
          f"max jumps {max(len(r['jumps']) for _, r in results)}")
    return 1 if failing else 0


if __name__ == "__main__":
    raise SystemExit(main())
