"""The engine against a minimal hand-written ``solve_ivp`` loop (issue 11).

Three systems, each run by the project's :func:`~hybrid_automata.simulate.simulate` and by a
plain loop of ``scipy.integrate.solve_ivp`` calls with one terminal event and a hand-coded
reset (numpy functions, no framework), with the same method, tolerances, ``max_step``
(the project's default, ``(t_end - t0) / 100``), end time and number of jumps:

* the bouncing ball of ``specs/bouncing_ball.yaml`` (g = 9.81, e = 0.8) to its Zeno time;
* the thermostat of ``specs/thermostat.yaml`` (18 switches in 30 minutes);
* the N-chain ``x_i' = -x_i + x_{i+1}`` (``x_{N+1} = 1``), guard ``x_N >= 0.5``, reset
  ``x_N := 0``: 10 jumps (every ln 2) in ``t_end = 7``, for N = 2, 8, 32, 128.

Runs are interleaved (hand loop, project, hand loop, ...) and the medians are reported, with
the ratio project / hand loop (the median over adjacent pairs of runs: a shared machine's
slow phases last seconds, so both runs of a pair see the same one) and the RHS evaluations
of each (the project's count is
``trajectory.stats["rhs_evaluations"]``; the loop's counts its calls of the right-hand
side). Both runs must give the same jump times to 1e-6, or the benchmark stops.

Run: ``python benchmarks/bench_engine.py [--repeat 7] [--quick]``; ``--only ball --runs N``
simulates one system N times after two warm-up runs and ``gc.freeze()`` (``--hand``: runs its
hand loop instead), for instruction counts under valgrind, which this shared machine's wall
clock cannot give for small changes::

    OPENBLAS_NUM_THREADS=1 PYTHONHASHSEED=0 valgrind --tool=callgrind \
        python benchmarks/bench_engine.py --only ball --runs 5   # minus --runs 0, divided by 5

(one BLAS thread: OpenBLAS's idle threads made counts vary by 4 % from run to run);
``--no-scan`` with ``--only`` skips the missed-crossing scan and its skip rule (not sound: it
prices them);
``--per-call`` instead
times one evaluation of a location's flow and of all its atoms against the loop's RHS;
``--split`` shows where a project run's time goes (solver loop, scan, segment events, rest).
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import statistics
import time
import timeit
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy
import scipy.integrate
import sympy
from hand_loops import HandRun, chain_rhs, hand_ball, hand_chain, hand_thermostat

from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.simulate import SimulationOptions, simulate
from hybrid_automata.spec import load_spec

SPECS = Path(__file__).resolve().parent.parent / "specs"
JUMP_TIME_TOL = 1e-6


@dataclass
class Case:
    name: str
    automaton: HybridAutomaton
    options: SimulationOptions
    hand: Callable[[int], HandRun]  # argument: the number of jumps to make
    hand_rhs: Callable[[float, np.ndarray], np.ndarray]  # the loop's RHS in the initial location


# -- the same systems for the project -----------------------------------------------------


def chain_automaton(n: int) -> HybridAutomaton:
    """``x_i' = -x_i + x_{i+1}`` (``x_{N+1} = 1``); edge ``x_N >= 0.5`` with ``x_N := 0``."""
    names = [f"x{i + 1}" for i in range(n)]
    flow = {v: f"-{v} + {names[i + 1]}" for i, v in enumerate(names[:-1])}
    flow[names[-1]] = f"-{names[-1]} + 1"
    last = names[-1]
    return HybridAutomaton(
        name=f"chain{n}",
        variables=tuple(names),
        locations=(location_from_text("run", flow),),
        edges=(edge_from_text("run", "run", None, f"{last} >= 0.5", {last: "0"}),),
        initial_location="run",
        initial_state={v: 0.0 for v in names},
    )


def cases(quick: bool) -> list[Case]:
    ball = load_spec(SPECS / "bouncing_ball.yaml")
    thermo = load_spec(SPECS / "thermostat.yaml")
    bp, tp = ball.automaton.parameters, thermo.automaton.parameters
    out = [
        Case(
            "bouncing ball",
            ball.automaton,
            ball.options,
            hand_ball(
                ball.options,
                bp["g"],
                bp["e"],
                ball.automaton.initial_state["x"],
                ball.automaton.initial_state["v"],
            ),
            lambda t, y: np.array([y[1], -bp["g"]]),
        ),
        Case(
            "thermostat",
            thermo.automaton,
            thermo.options,
            hand_thermostat(
                thermo.options,
                tp["heat"],
                tp["k"],
                tp["low"],
                tp["high"],
                thermo.automaton.initial_state["x"],
            ),
            lambda t, y: tp["heat"] - tp["k"] * y,
        ),
    ]
    chain_opt = SimulationOptions(t_end=7.0, method="RK45", rtol=1e-8, atol=1e-10)
    for n in (2, 8) if quick else (2, 8, 32, 128):
        out.append(
            Case(f"N-chain, N={n}", chain_automaton(n), chain_opt, hand_chain(chain_opt, n), chain_rhs)
        )
    return out


# -- measurement -------------------------------------------------------------------------


@dataclass
class Result:
    name: str
    hand_s: float
    project_s: float
    hand_rhs: int
    project_rhs: int
    jumps: int
    max_dt: float
    paired_ratio: float  # the median of project / hand loop over adjacent pairs of runs


def measure(case: Case, repeat: int) -> Result:
    traj = simulate(case.automaton, case.options)  # warm-up; fixes the number of jumps
    n_jumps = len(traj.jumps)
    hand = case.hand(n_jumps)
    project_times = [jp.t for jp in traj.jumps]
    if len(hand.jump_times) != n_jumps:
        raise SystemExit(
            f"{case.name}: the hand loop made {len(hand.jump_times)} jumps, the project {n_jumps}"
        )
    max_dt = max((abs(a - b) for a, b in zip(hand.jump_times, project_times, strict=True)), default=0.0)
    if max_dt > JUMP_TIME_TOL:
        raise SystemExit(f"{case.name}: jump times differ by {max_dt:.3g} > {JUMP_TIME_TOL:g}")
    hand_times: list[float] = []
    proj_times: list[float] = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        case.hand(n_jumps)
        hand_times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        traj = simulate(case.automaton, case.options)
        proj_times.append(time.perf_counter() - t0)
    return Result(
        case.name,
        statistics.median(hand_times),
        statistics.median(proj_times),
        hand.rhs_evaluations,
        int(traj.stats["rhs_evaluations"]),
        n_jumps,
        max_dt,
        statistics.median(p / h for p, h in zip(proj_times, hand_times, strict=True)),
    )


def _per_call_us(fn: Callable[[], object], number: int = 2000) -> float:
    """Best of 5 timings of ``number`` calls, in microseconds per call."""
    return 1e6 * min(timeit.repeat(fn, number=number, repeat=5)) / number


def per_call(quick: bool) -> None:
    """Cost of one evaluation of the compiled runtime at a point, against the hand loop's RHS.

    *flow*: ``CompiledLocation.flow``; *all atoms*: the signed functions of every atom of the
    location's guards and invariant at a new point (``atom_values`` where the runtime has it,
    else one ``atom_value`` call per atom, as the simulator of commit 7e75e1c evaluates them)."""

    print("| system | hand RHS (µs) | flow (µs) | atoms | all atoms at a new point (µs) |")
    print("|---|---|---|---|---|")
    for case in cases(quick):
        hand_us, flow_us, n_atoms, atoms_us = _per_call_case(case)
        print(f"| {case.name} | {hand_us:.2f} | {flow_us:.2f} | {n_atoms} | {atoms_us:.2f} |", flush=True)


def _per_call_case(case: Case) -> tuple[float, float, int, float]:
    from hybrid_automata.expressions import condition_atoms
    from hybrid_automata.runtime import CompiledAutomaton

    m = case.automaton
    loc = CompiledAutomaton(m).locations[m.initial_location]
    y1 = m.state_vector(m.initial_state) + 0.25
    ys = [y1, y1 + 0.125]  # alternate points: no memo can answer
    k = [0]
    atoms = [a for _, e in loc.edges for a in condition_atoms(e.guard)] + list(loc.invariant_atoms)
    if hasattr(loc, "atom_values"):
        n_atoms = len(loc.atoms)

        def all_atoms() -> None:
            k[0] += 1
            loc.atom_values(0.5, ys[k[0] % 2])
    else:
        n_atoms = len(atoms)

        def all_atoms() -> None:
            k[0] += 1
            y = ys[k[0] % 2]
            for a in atoms:
                loc.atom_value(a, 0.5, y)

    loc.flow(0.5, y1)
    all_atoms()
    return (
        _per_call_us(lambda: case.hand_rhs(0.5, y1)),
        _per_call_us(lambda: loc.flow(0.5, y1)),
        n_atoms,
        _per_call_us(all_atoms),
    )


def split(quick: bool, runs: int = 50) -> None:
    """Where a run's wall time goes: the solver loop with its event roots
    (``stepping.integrate_flow``), the missed-crossing scan, building a segment's events,
    and the rest (the discrete phase at each jump, recording, setup); timers wrapped
    around the simulator's calls of each, ``runs`` runs per system."""
    import hybrid_automata.simulate as sim_module

    names = ("integrate_flow", "first_hidden_crossing", "segment_events")
    print("| system | ms/run | integrate_flow | scan | segment_events | rest |")
    print("|---|---|---|---|---|---|")
    real = {n: getattr(sim_module, n) for n in names}
    spent = dict.fromkeys(names, 0.0)

    def timed(name: str) -> Callable[..., object]:
        fn = real[name]

        def wrapper(*a: object, **k: object) -> object:
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                spent[name] += time.perf_counter() - t0

        return wrapper

    for case in cases(quick):
        for n in names:
            setattr(sim_module, n, timed(n))
        try:
            simulate(case.automaton, case.options)
            spent.update(dict.fromkeys(names, 0.0))
            t0 = time.perf_counter()
            for _ in range(runs):
                simulate(case.automaton, case.options)
            total = (time.perf_counter() - t0) / runs * 1e3
        finally:
            for n in names:
                setattr(sim_module, n, real[n])
        parts = [spent[n] / runs * 1e3 for n in names]
        print(f"| {case.name} | {total:.2f} | " + " | ".join(f"{p:.2f}" for p in parts)
              + f" | {total - sum(parts):.2f} |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeat", type=int, default=7, help="interleaved runs per system (default 7)")
    parser.add_argument("--quick", action="store_true", help="3 repeats, N-chain with N = 2, 8 only")
    parser.add_argument("--per-call", action="store_true", help="cost of one flow / atoms evaluation instead")
    parser.add_argument("--split", action="store_true", help="where a project run's time goes instead")
    parser.add_argument(
        "--only", metavar="SYSTEM", help="only simulate this system (a name prefix, e.g. ball) --runs times"
    )
    parser.add_argument("--runs", type=int, default=1, help="with --only: the number of simulations")
    parser.add_argument("--hand", action="store_true", help="with --only: run the hand loop instead")
    parser.add_argument(
        "--no-scan", action="store_true",
        help="with --only: skip the missed-crossing scan and its skip rule (NOT sound: prices the scan)",
    )
    args = parser.parse_args()
    if args.no_scan:
        import hybrid_automata.simulate as sim_module

        sim_module.first_hidden_crossing = lambda *a, **k: None  # type: ignore[assignment]
    if args.only:  # instruction counts: see the module docstring
        chosen = [c for c in cases(False) if c.name.startswith(args.only) or args.only in c.name]
        if not chosen:
            parser.error(f"no system named {args.only!r}")
        case = chosen[0]
        for _ in range(2):  # warm-up: compilation, caches
            n_jumps = len(simulate(case.automaton, case.options).jumps)
        gc.collect()
        gc.freeze()  # the counted runs do not traverse the compiled code's objects
        for _ in range(args.runs):
            if args.hand:
                case.hand(n_jumps)
            else:
                simulate(case.automaton, case.options)
        return
    repeat = 3 if args.quick else max(1, args.repeat)
    print(
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs; Python {platform.python_version()}, "
        f"numpy {np.__version__}, scipy {scipy.__version__}, sympy {sympy.__version__}. "
        + ("Best of 5 timings.\n" if args.per_call else f"Medians of {repeat} interleaved runs.\n")
    )
    if args.per_call:
        per_call(args.quick)
        return
    if args.split:
        split(args.quick)
        return
    print(
        "| system | method, rtol, atol | jumps | hand loop (ms/run) | project (ms/run) | ratio "
        "| RHS evals hand / project | max jump-time difference |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for case in cases(args.quick):
        r = measure(case, repeat)
        o = case.options
        print(
            f"| {r.name} | {o.method}, {o.rtol:g}, {o.atol:g} | {r.jumps} | {1e3 * r.hand_s:.2f} "
            f"| {1e3 * r.project_s:.2f} | {r.paired_ratio:.2f}× | {r.hand_rhs} / {r.project_rhs} "
            f"| {r.max_dt:.1e} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
