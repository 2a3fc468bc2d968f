"""Event-driven simulation vs the paper's fixed-step Euler (2 ms) on the case study.

For each scenario (three and four kinematic states) it runs, in one process:

* ``event``: adaptive RK45 with event detection, at the spec's tolerances;
* ``euler``: fixed-step explicit Euler, dt = 2 ms, guards checked once per step;
* ``event (RK45, rtol 1e-6)``: event detection at loose tolerances;
* ``reference``: DOP853 at rtol = 1e-12, atol = 1e-13 with event detection;

and reports wall time (best of ``--repeat``), the ratio euler/event, and the accuracy of both
against the reference: the largest switch-time difference and the largest joint-position
difference on a common 10 ms grid, plus each run's own end-effector tracking error.

Run: ``python benchmarks/bench_case_study.py [--repeat 3]``
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec
from hybrid_automata.trajectory import Trajectory
from singularity_avoidance.analysis import analyse
from singularity_avoidance.reproduce import SCENARIOS, case_study_spec


def _timed(fn, repeat: int) -> tuple[float, Trajectory]:
    best = float("inf")
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    assert result is not None
    return best, result


def _compare(run: Trajectory, ref: Trajectory, n_joints: int, t_end: float) -> tuple[float, float]:
    grid = np.arange(0.0, t_end, 0.01)
    a, _, _ = run.sample(grid)
    b, _, _ = ref.sample(grid)
    dq = float(np.max(np.abs(a[:, :n_joints] - b[:, :n_joints])))
    ts = [j.t for j in run.jumps]
    tr = [j.t for j in ref.jumps]
    if [j.target for j in run.jumps] != [j.target for j in ref.jumps]:
        return float("nan"), dq
    dt = max((abs(x - y) for x, y in zip(ts, tr, strict=True)), default=0.0)
    return dt, dq


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
        f"{platform.platform()}"
    )
    header = (
        "| scenario | method | wall (s) | ratio to event | switch-time error (s) | "
        "joint error vs ref | max position error (m) | max orientation error (rad) |"
    )
    print(header)
    print("|---|---|---|---|---|---|---|---|")
    for sc in SCENARIOS:
        spec = load_spec(case_study_spec(sc.spec))
        m, opt = spec.automaton, spec.options
        n = len(m.metadata["joints"])
        ref = simulate(m, opt.with_changes(method="DOP853", rtol=1e-12, atol=1e-13))
        t_event, ev = _timed(lambda m=m, opt=opt: simulate(m, opt), args.repeat)
        t_euler, eu = _timed(
            lambda m=m, opt=opt: simulate(m, opt.with_changes(method="Euler", euler_dt=2e-3)), args.repeat
        )
        loose = opt.with_changes(method="RK45", rtol=1e-6, atol=1e-8)
        t_loose, lo = _timed(lambda m=m, loose=loose: simulate(m, loose), args.repeat)
        runs = (
            ("event (spec: DOP853, rtol 1e-11)", t_event, ev),
            ("event (RK45, rtol 1e-6)", t_loose, lo),
            ("euler 2 ms", t_euler, eu),
        )
        for name, wall, run in runs:
            dt, dq = _compare(run, ref, n, opt.t_end)
            a = analyse(m, run, sc.name)
            print(
                f"| {sc.name} | {name} | {wall:.2f} | {wall / t_event:.2f} | {dt:.2e} | {dq:.2e} | "
                f"{float(np.max(a.position_error)):.2e} | {float(np.max(a.orientation_error)):.2e} |"
            )


if __name__ == "__main__":
    main()
