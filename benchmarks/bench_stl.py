"""STL monitors compared: this package's grid evaluator vs rtamt 0.4.10 (discrete and dense time).

Accuracy: robustness at t = 0 of formulas on the piecewise-linear signal through
``(0, 1), (1, 0.5), (2, -1), (3, 2), (4, 3)``, against values computed by hand on the
continuous (linearly interpolated) signal. The grid evaluator is run on the 5 samples and on
the same signal resampled every 0.25 s (what ``resolution.max_dt`` does on a run).

Speed: one 25 s case-study run (``specs/fig3_three_states.yaml``, nominal values), three
formulas; the grid evaluator from the run itself (sample grid, signals, formula), rtamt
on the formula's input signals resampled every 10 ms (2501 samples; discrete time needs a
fixed sampling period and, like dense time, strictly increasing time stamps, so neither can
take the two samples of a jump instant). Medians of ``--repeat`` interleaved rounds.

Run: ``python benchmarks/bench_stl.py [--repeat 5]``
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import rtamt

from hybrid_automata.runtime import CompiledAutomaton
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec
from hybrid_automata.verify import RunSignals, SampleGrid, SignalTable, evaluate, parse_stl

T = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
X = np.array([1.0, 0.5, -1.0, 2.0, 3.0])

#: (formula, robustness at t = 0 on the linearly interpolated signal, how it is computed)
CASES: list[tuple[str, float, str]] = [
    ("always[0,2](x >= 0)", -1.0, "min x on [0,2] = x(2)"),
    ("always[0.5,1.5](x >= 0)", -0.25, "min x on [0.5,1.5] = x(1.5)"),
    ("eventually[2.5,3.5](x >= 0)", 2.5, "max x on [2.5,3.5] = x(3.5)"),
    ("eventually[0,4](x >= 2.5)", 0.5, "max x - 2.5 = x(4) - 2.5"),
    ("(x >= -2) until[1,3] (x >= 1.5)", 0.5, "t' = 3: min(x(3) - 1.5, min x on [0,3] + 2)"),
    ("always[0,1](eventually[0,1.5](x >= 1))", -0.5, "s = 1: max x on [1,2.5] - 1 = x(1) - 1"),
]


def _ball_ca() -> CompiledAutomaton:
    from hybrid_automata.model import HybridAutomaton, location_from_text

    m = HybridAutomaton(name="pl", variables=("x",), locations=(location_from_text("l", {"x": "0"}, True),),
                        edges=(), initial_location="l", initial_state={"x": 0.0})
    return CompiledAutomaton(m)


def grid_robustness(formula: str, t: np.ndarray, x: np.ndarray, ca: CompiledAutomaton) -> float:
    n = len(t)
    zeros = np.zeros(n, dtype=np.int64)
    tab = SignalTable(SampleGrid(t, x.reshape(-1, 1), zeros, zeros, zeros, ("l",)), ca)
    f = parse_stl(formula)
    return float(evaluate(f, tab, {}).run(f)[0][0])


def rtamt_discrete(formula: str, t: np.ndarray, signals: dict[str, np.ndarray], period: float) -> float:
    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    for name in signals:
        spec.declare_var(name, "float")
    spec.declare_var("out", "float")
    spec.set_sampling_period(period, "s", 0.1)
    spec.spec = f"out = {formula}"
    spec.parse()
    data: dict[str, Any] = {"time": t.tolist(), **{k: v.tolist() for k, v in signals.items()}}
    return float(spec.evaluate(data)[0][1])


def rtamt_dense(formula: str, t: np.ndarray, signals: dict[str, np.ndarray]) -> float:
    spec = rtamt.StlDenseTimeOfflineSpecification()
    for name in signals:
        spec.declare_var(name, "float")
    spec.declare_var("out", "float")
    spec.spec = f"out = {formula}"
    spec.parse()
    args = [[name, [[float(a), float(b)] for a, b in zip(t, v, strict=True)]] for name, v in signals.items()]
    out = spec.evaluate(*args)
    return float(out[0][1]) if out else math.nan


def _guard(fn: Callable[[], float]) -> float:
    try:
        return fn()
    except Exception as exc:  # report what the library does
        print(f"    rtamt: {type(exc).__name__}: {exc}")
        return math.nan


def accuracy() -> None:
    ca = _ball_ca()
    fine_t = np.arange(0.0, 4.0 + 1e-12, 0.25)
    fine_x = np.interp(fine_t, T, X)
    print("accuracy: robustness at t=0 on the piecewise-linear signal (0,1),(1,.5),(2,-1),(3,2),(4,3)")
    heads = ("exact", "grid 5", "grid .25", "rtamt dt", "rtamt ct")
    print(f"  {'formula':42s} " + " ".join(f"{h:>8s}" for h in heads))
    print("  (grid 5: the 5 samples; grid .25 and rtamt dt (discrete time): resampled every 0.25; "
          "rtamt ct: dense time on the 5 samples)")
    for formula, exact, _how in CASES:
        g5 = grid_robustness(formula, T, X, ca)
        g25 = grid_robustness(formula, fine_t, fine_x, ca)
        text = formula.replace(",", ":")
        rd = _guard(lambda text=text: rtamt_discrete(text, fine_t, {"x": fine_x}, 0.25))  # type: ignore[misc]
        rc = _guard(lambda text=text: rtamt_dense(text, T, {"x": X}))  # type: ignore[misc]
        print(f"  {formula:42s} " + " ".join(f"{v:8.3g}" for v in (exact, g5, g25, rd, rc)))


FORMULAS = [
    # (this package's formula, rtamt formula, {rtamt variable: expression})
    ("always (max(abs(qdot_x), abs(qdot_y), abs(qdot_phi), abs(qdot_q1), abs(qdot_q2), abs(qdot_q3)) <= 3)",
     "always (rate <= 3)",
     {"rate": "max(abs(qdot_x), abs(qdot_y), abs(qdot_phi), abs(qdot_q1), abs(qdot_q2), abs(qdot_q3))"}),
    ("always ((q2 >= -0.5) implies eventually[0,5] (position_error <= 1e-6))",
     "always ((q2 >= -0.5) implies eventually[0:5] (err <= 1e-6))", {"q2": "q2", "err": "position_error"}),
    # rtamt's bounded until is O(n w) in Python: until[0:25] on the 2501 samples did not finish
    # in 300 s; a 1 s window keeps the benchmark short
    ("(position_error <= 1e-6) until[0,1] (q2 >= -1.3)", "(err <= 1e-6) until[0:1] (q2 >= -1.3)",
     {"q2": "q2", "err": "position_error"}),
]


def _median_time(fn: Callable[[], Any], out: list[float]) -> Any:
    t0 = time.perf_counter()
    value = fn()
    out.append(time.perf_counter() - t0)
    return value


def speed(repeat: int) -> None:
    from hybrid_automata.expressions import parse_expression

    spec = load_spec("specs/fig3_three_states.yaml")
    traj = simulate(spec.automaton, spec.options)
    ca = CompiledAutomaton(spec.automaton)
    uniform = np.round(np.arange(0.0, traj.t_final + 1e-9, 0.01), 10)
    base = RunSignals(traj, ca).table()
    print(f"\nspeed: fig3 case study, t_final = {traj.t_final:g} s, {len(traj.jumps)} jumps, "
          f"{len(base.grid)} grid samples; rtamt on {len(uniform)} samples (10 ms)")
    for ours, theirs, inputs in FORMULAS:
        f = parse_stl(ours)
        # rtamt's input signals: the same expressions, from a grid table, resampled uniformly
        cols = {}
        for name, text in inputs.items():
            values = base.expression(parse_expression(text), {})
            keep = np.r_[np.diff(base.grid.t) > 0, True]
            cols[name] = np.interp(uniform, base.grid.t[keep], values[keep])
        times: dict[str, list[float]] = {"grid (whole)": [], "grid (formula only)": [], "rtamt discrete": [],
                                         "rtamt dense": []}
        results: dict[str, float] = {}
        for _ in range(repeat):
            results["grid (whole)"] = _median_time(
                lambda f=f: float(evaluate(f, RunSignals(traj, ca).table(), {}).run(f)[0][0]),
                times["grid (whole)"])
            results["grid (formula only)"] = _median_time(
                lambda f=f: float(evaluate(f, base, {}).run(f)[0][0]), times["grid (formula only)"])
            results["rtamt discrete"] = _median_time(
                lambda theirs=theirs, cols=cols: rtamt_discrete(theirs, uniform, cols, 0.01),
                times["rtamt discrete"])
            results["rtamt dense"] = _median_time(
                lambda theirs=theirs, cols=cols: rtamt_dense(theirs, uniform, cols), times["rtamt dense"])
        print(f"  {ours}")
        for name, ts in times.items():
            print(f"    {name:20s} {statistics.median(ts) * 1e3:9.1f} ms   robustness {results[name]:.6g}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    accuracy()
    speed(args.repeat)


if __name__ == "__main__":
    main()
