"""One-at-a-time sensitivity of the case-study reconstruction.

Each variant changes one reconstruction choice of the shipped case-study specs (through the
same ``--set`` overrides as ``hybrid simulate``) and reports, for both scenarios, the switch
sequence, whether it meets the target (three states: exactly q0→q1→q3→q0; four states: starts
q0→q1→q2), the minimum active γ and the maximum position error.

Run: ``python benchmarks/sensitivity.py [--jobs 2]`` (about 2-4 s per run).
"""

from __future__ import annotations

import argparse
import os
import platform
from concurrent.futures import ProcessPoolExecutor

from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec
from singularity_avoidance.analysis import analyse
from singularity_avoidance.reproduce import SCENARIOS, case_study_spec

VARIANTS: list[tuple[str, dict[str, str]]] = [
    ("shipped", {}),
    *(
        (f"maneuver T = {v} s", {"avoidance.maneuver.duration": v})
        for v in ("6", "8", "10", "11", "14", "15", "16")
    ),
    *((f"recovery T = {v} s", {"avoidance.recovery.duration": v}) for v in ("2", "3", "4", "8", "9", "10")),
    ("recovery: hold (eq. 9 literally)", {"avoidance.recovery.mode": "hold"}),
    ("alpha at the target", {"avoidance.maneuver.alpha": "target"}),
    ("alpha = 1", {"avoidance.maneuver.alpha": "one"}),
    *((f"initial q1 = {v}", {"robot.initial.q1": v}) for v in ("1.55", "1.60", "1.70", "1.75")),
    *((f"initial q2 = {v}", {"robot.initial.q2": v}) for v in ("-1.57", "-1.50", "-1.30")),
    *((f"gamma_saf = {v}", {"avoidance.gamma_saf": v}) for v in ("2.0", "2.1", "2.3")),
    *((f"CLIK K = {v}", {"avoidance.clik_gain": v}) for v in ("0.5", "10")),
    ("x move over [0, 8] s", {"task.moves.0.end": "8"}),
    ("x move over [0, 12] s", {"task.moves.0.end": "12"}),
    ("phi_e move over [12.5, 22.5] s", {"task.moves.2.start": "12.5", "task.moves.2.end": "22.5"}),
    ("phi_e move over [0, 10] s", {"task.moves.2.end": "10"}),
    ("rtol = 1e-6", {"simulation.rtol": "1e-6", "simulation.atol": "1e-8"}),
]

TARGETS = {"three_states": ["q0", "q1", "q3", "q0"], "four_states": ["q0", "q1", "q2"]}


def run_one(job: tuple[str, str, dict[str, str]]) -> tuple[str, str, list[str], float, float, str]:
    scenario, spec_file, overrides = job
    spec = load_spec(case_study_spec(spec_file), overrides=overrides)
    traj = simulate(spec.automaton, spec.options)
    s = analyse(spec.automaton, traj, scenario, per_segment=100).summary()
    return (
        scenario,
        spec_file,
        s["sequence"],
        s["min_active_gamma"],
        s["max_position_error_m"],
        traj.termination.cause,
    )


def meets(scenario: str, seq: list[str]) -> bool:
    target = TARGETS[scenario]
    return seq == target if scenario == "three_states" else seq[: len(target)] == target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}")
    jobs = [(sc.name, sc.spec, ov) for _, ov in VARIANTS for sc in SCENARIOS]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_one, jobs))
    print("| variant | scenario | sequence | meets target | min active γ | max position error (m) | end |")
    print("|---|---|---|---|---|---|---|")
    for (name, _), (res_a, res_b) in zip(
        VARIANTS, zip(results[::2], results[1::2], strict=True), strict=True
    ):
        for scenario, _, seq, g, err, cause in (res_a, res_b):
            ok = "yes" if meets(scenario, seq) else "**no**"
            print(f"| {name} | {scenario} | {' → '.join(seq)} | {ok} | {g:.6f} | {err:.1e} | {cause} |")


if __name__ == "__main__":
    main()
