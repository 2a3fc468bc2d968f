"""Benchmarks of the case study (specs/fig3_three_states.yaml, specs/fig2_four_states.yaml).

Three sections, all in one process:

* ``plain``: the project (``hybrid_automata.simulate`` on the three-state spec) against a
  plain single-file ``solve_ivp`` implementation of the same model
  (``benchmarks/plain_three_states.py``, no framework import), at the spec's tolerances and
  the same ``max_step``; CPU time (``time.process_time``), runs interleaved, medians of
  ``--repeat``; prints the ratio project/plain, the RHS evaluations, the largest tracking
  error and the switch times of both;
* ``max-step``: for each scenario and ``max_step`` in 0.02 … ∞: CPU time, RHS evaluations,
  largest tracking error, joint-position and switch-time differences from a reference run
  (DOP853, rtol 1e-13, atol 1e-14, max_step 0.01) -- the evidence behind the specs'
  ``max_step``;
* ``profile``: where the project's time goes: cProfile over 5 runs of the three-state spec, the
  share of the time spent in the plug-in's own functions (``singularity_avoidance``), the
  flow calls and the postures at which forward kinematics ran;
* ``euler``: the event-driven run against the paper's fixed-step Euler (2 ms) and a loose
  RK45, accuracy against the reference.

Run: ``python benchmarks/bench_case_study.py [--section plain|max-step|profile|euler] [--repeat 7]``;
``--runs N [--plain]`` simulates the three-state spec N times (``--plain``: the plain
implementation) after two warm-up runs of each and ``gc.freeze()``, for instruction counts::

    OPENBLAS_NUM_THREADS=1 PYTHONHASHSEED=0 valgrind --tool=callgrind \
        python benchmarks/bench_case_study.py --runs 3   # minus --runs 0, divided by 3
"""

from __future__ import annotations

import argparse
import gc
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hybrid_automata.simulate import SimulationOptions, simulate
from hybrid_automata.spec import load_spec
from hybrid_automata.trajectory import Trajectory
from singularity_avoidance.analysis import analyse
from singularity_avoidance.reproduce import SCENARIOS, case_study_spec

sys.path.insert(0, str(Path(__file__).resolve().parent))
import plain_three_states as plain

MAX_STEPS = (0.02, 0.05, 0.1, 0.25, 1.0, math.inf)


def _cpu(fn: Callable[[], object]) -> tuple[float, object]:
    t0 = time.process_time()
    out = fn()
    return time.process_time() - t0, out


def _reference(m: object, opt: SimulationOptions) -> Trajectory:
    return simulate(m, opt.with_changes(method="DOP853", rtol=1e-13, atol=1e-14, max_step=0.01))  # type: ignore[arg-type]


def _compare(run: Trajectory, ref: Trajectory, n_joints: int, t_end: float) -> tuple[float, float]:
    grid = np.arange(0.0, t_end, 0.01)
    a, _, _ = run.sample(grid)
    b, _, _ = ref.sample(grid)
    dq = float(np.max(np.abs(a[:, :n_joints] - b[:, :n_joints])))
    if [j.target for j in run.jumps] != [j.target for j in ref.jumps]:
        return float("nan"), dq
    dt = max((abs(j.t - k.t) for j, k in zip(run.jumps, ref.jumps, strict=True)), default=0.0)
    return dt, dq


def section_plain(repeat: int) -> None:
    spec = load_spec(case_study_spec("fig3_three_states.yaml"))
    m, opt = spec.automaton, spec.options
    max_step = opt.max_step if opt.max_step is not None else (opt.t_end - opt.t0) / 100
    project_t: list[float] = []
    plain_t: list[float] = []
    run: Trajectory | None = None
    base: tuple[list[tuple[str, str, float]], float, int] | None = None
    simulate(m, opt)  # warm-up: imports, compiled expressions
    plain.simulate(max_step)
    for _ in range(repeat):
        t, out = _cpu(lambda: simulate(m, opt))
        project_t.append(t)
        run = out  # type: ignore[assignment]
        t, out = _cpu(lambda: plain.simulate(max_step))
        plain_t.append(t)
        base = out  # type: ignore[assignment]
    assert run is not None and base is not None
    a = analyse(m, run, "three_states")
    p_med, b_med = statistics.median(project_t), statistics.median(plain_t)
    print(f"## project vs plain solve_ivp (three states, DOP853 rtol {opt.rtol:g} atol {opt.atol:g}, "
          f"max_step {max_step:g}; CPU s, median of {repeat}, interleaved)")
    print("| implementation | CPU (s) | RHS evaluations | max position error (m) | switches (s) |")
    print("|---|---|---|---|---|")
    print(f"| project (hybrid_automata + plug-in) | {p_med:.4f} | {run.stats['rhs_evaluations']} | "
          f"{float(np.max(a.position_error)):.2e} | {', '.join(f'{j.t:.10f}' for j in run.jumps)} |")
    print(f"| plain (benchmarks/plain_three_states.py) | {b_med:.4f} | {base[2]} | {base[1]:.2e} | "
          f"{', '.join(f'{s[2]:.10f}' for s in base[0])} |")
    print(f"ratio project/plain: {p_med / b_med:.2f}")
    dt = max(abs(j.t - s[2]) for j, s in zip(run.jumps, base[0], strict=True))
    print(f"largest switch-time difference project vs plain: {dt:.1e} s")


def section_max_step() -> None:
    print("## max_step: accuracy and cost (CPU s of one run; errors against the reference run)")
    print("| scenario | max_step | CPU (s) | RHS evaluations | max position error (m) | "
          "max orientation error (rad) | joint error vs ref | switch-time error vs ref (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for sc in SCENARIOS:
        spec = load_spec(case_study_spec(sc.spec))
        m, opt = spec.automaton, spec.options
        n = len(m.metadata["joints"])
        ref = _reference(m, opt)
        for ms in MAX_STEPS:
            o = opt.with_changes(max_step=ms)
            cpu, out = _cpu(lambda m=m, o=o: simulate(m, o))
            run: Trajectory = out  # type: ignore[assignment]
            dt, dq = _compare(run, ref, n, opt.t_end)
            a = analyse(m, run, sc.name)
            print(f"| {sc.name} | {ms:g} | {cpu:.3f} | {run.stats['rhs_evaluations']} | "
                  f"{float(np.max(a.position_error)):.2e} | {float(np.max(a.orientation_error)):.2e} | "
                  f"{dq:.2e} | {dt:.2e} |")


def section_profile() -> None:
    import cProfile
    import pstats

    spec = load_spec(case_study_spec("fig3_three_states.yaml"))
    m, opt = spec.automaton, spec.options
    simulate(m, opt)
    profiler = cProfile.Profile()
    profiler.enable()
    for _ in range(5):
        simulate(m, opt)
    profiler.disable()
    stats = pstats.Stats(profiler)
    raw: dict[tuple[str, int, str], tuple[int, int, float, float, object]] = stats.stats  # type: ignore[attr-defined]
    total = sum(v[2] for v in raw.values())
    plugin = sum(v[2] for k, v in raw.items() if "singularity_avoidance" in k[0])
    calls = {k[2]: v[1] for k, v in raw.items() if "singularity_avoidance" in k[0]}
    print("## where the time goes (cProfile, 5 runs of the three-state spec; profiler overhead included)")
    share = plugin / total
    print(f"plug-in share of the time: {share:.0%} (framework, scipy and numpy: {1 - share:.0%})")
    print(f"per run: {calls.get('f', 0) // 5} flow calls, {calls.get('columns', 0) // 5} forward-kinematics "
          f"postures, {calls.get('gamma', 0) // 5} gamma evaluations")


def section_euler(repeat: int) -> None:
    print("## event-driven vs fixed-step Euler (wall s, best of repeat; errors against the reference)")
    print("| scenario | method | wall (s) | ratio to event | switch-time error (s) | "
          "joint error vs ref | max position error (m) | max orientation error (rad) |")
    print("|---|---|---|---|---|---|---|---|")
    for sc in SCENARIOS:
        spec = load_spec(case_study_spec(sc.spec))
        m, opt = spec.automaton, spec.options
        n = len(m.metadata["joints"])
        ref = _reference(m, opt)
        variants = (
            ("event (spec)", opt),
            ("event (RK45, rtol 1e-6)", opt.with_changes(method="RK45", rtol=1e-6, atol=1e-8)),
            ("euler 2 ms", opt.with_changes(method="Euler", euler_dt=2e-3)),
        )
        walls: dict[str, float] = {}
        runs: dict[str, Trajectory] = {}
        for _ in range(repeat):
            for name, o in variants:
                t0 = time.perf_counter()
                runs[name] = simulate(m, o)
                walls[name] = min(walls.get(name, math.inf), time.perf_counter() - t0)
        for name, _ in variants:
            dt, dq = _compare(runs[name], ref, n, opt.t_end)
            a = analyse(m, runs[name], sc.name)
            print(f"| {sc.name} | {name} | {walls[name]:.2f} | {walls[name] / walls['event (spec)']:.2f} | "
                  f"{dt:.2e} | {dq:.2e} | {float(np.max(a.position_error)):.2e} | "
                  f"{float(np.max(a.orientation_error)):.2e} |")


def counted_runs(runs: int, plain_loop: bool) -> None:
    spec = load_spec(case_study_spec("fig3_three_states.yaml"))
    m, opt = spec.automaton, spec.options
    max_step = opt.max_step if opt.max_step is not None else (opt.t_end - opt.t0) / 100
    for _ in range(2):
        simulate(m, opt)
        plain.simulate(max_step)
    gc.freeze()
    for _ in range(runs):
        if plain_loop:
            plain.simulate(max_step)
        else:
            simulate(m, opt)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--section", choices=["plain", "max-step", "profile", "euler"], action="append")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--runs", type=int, help="only simulate N times (for instruction counts)")
    parser.add_argument("--plain", action="store_true", help="with --runs: the plain implementation")
    args = parser.parse_args()
    if args.runs is not None:
        counted_runs(args.runs, args.plain)
        return
    sections = args.section or ["plain", "max-step", "profile", "euler"]
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
          f"{platform.platform()}")
    if "plain" in sections:
        section_plain(args.repeat)
    if "max-step" in sections:
        section_max_step()
    if "profile" in sections:
        section_profile()
    if "euler" in sections:
        section_euler(min(args.repeat, 3))


if __name__ == "__main__":
    main()
