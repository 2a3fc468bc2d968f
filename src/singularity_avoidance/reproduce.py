"""``hybrid reproduce``: the paper's case study (dos Santos et al., CCA 2006, §V), end to end.

Runs both scenarios — three kinematic states (Fig. 3: L = {q0, q1, q3}) and four (Fig. 2:
L = {q0, q1, q2, q3}) — from the case-study specs shipped with the package, and writes to
``--out`` (default ``results/``):

* ``summary.json``: one entry per scenario (switches, errors, velocity jumps, min active γ,
  whether θ2 crosses q0's singularity while q0 is inactive);
* PNG figures equivalent to the paper's Figs. 4-10 and an animated GIF per scenario;

and prints a summary table. ``--method euler`` uses the paper's fixed-step Euler at 2 ms
with guards checked once per step instead of event detection.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any

from hybrid_automata.io import atomic_write_text, check_output_dir, json_safe
from hybrid_automata.simulate import SimulationOptions, simulate
from hybrid_automata.spec import load_spec

from .analysis import RunAnalysis, analyse

__all__ = ["SCENARIOS", "Scenario", "case_study_spec", "register", "run", "run_scenario"]


@dataclass(frozen=True)
class Scenario:
    """A shipped case study: its ``summary.json`` name and its spec file."""

    name: str
    spec: str
    title: str


SCENARIOS: tuple[Scenario, ...] = (
    Scenario("three_states", "fig3_three_states.yaml", "three kinematic states (Fig. 3: q0, q1, q3)"),
    Scenario("four_states", "fig2_four_states.yaml", "four kinematic states (Fig. 2: q0, q1, q2, q3)"),
)


def case_study_spec(filename: str) -> Path:
    """Path of a case-study spec shipped inside the package."""
    return Path(str(files("singularity_avoidance").joinpath("case_studies", filename)))


def scenario_options(base: SimulationOptions, method: str, euler_dt: float) -> SimulationOptions:
    if method == "euler":
        return base.with_changes(method="Euler", euler_dt=euler_dt)
    if method == "event":
        return base
    return base.with_changes(method=method)


def run_scenario(
    scenario: Scenario, method: str = "event", euler_dt: float = 2e-3, spec_path: str | Path | None = None
) -> RunAnalysis:
    """Simulate one scenario and analyse it."""
    path = Path(spec_path) if spec_path is not None else case_study_spec(scenario.spec)
    spec = load_spec(path)
    options = scenario_options(spec.options, method, euler_dt)
    trajectory = simulate(spec.automaton, options)
    return analyse(spec.automaton, trajectory, scenario.name)


def _table(rows: Sequence[dict[str, Any]]) -> str:
    head = (
        f"{'scenario':<13} {'method':<6} {'sequence':<28} {'max pos err':>11} {'max ori err':>11} "
        f"{'max dv':>9} {'min γ':>10} {'θ2 crosses':>10} {'wall':>6}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        seq = " → ".join(r["sequence"])
        lines.append(
            f"{r['scenario']:<13} {r['method']:<6} {seq:<28} {r['max_position_error_m']:>11.2e} "
            f"{r['max_orientation_error_rad']:>11.2e} {r['max_joint_velocity_jump']:>9.1e} "
            f"{r['min_active_gamma']:>10.7f} {('yes' if r['q2_crosses_singularity'] else 'no'):>10} "
            f"{r['wall_time_s']:>5.1f}s"
        )
        for s in r["switches"]:
            lines.append(f"{'':<13} t = {s['t']:8.4f} s  {s['source']} → {s['target']}  ({s['label']})")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    check_output_dir("--out", out)  # before the (long) runs
    out.mkdir(parents=True, exist_ok=True)
    chosen = [s for s in SCENARIOS if not args.scenario or s.name in args.scenario]
    rows: list[dict[str, Any]] = []
    for scenario in chosen:
        print(f"reproduce: {scenario.title} ({args.method}) ...", file=sys.stderr)
        result = run_scenario(scenario, args.method, args.euler_dt)
        row = result.summary()
        row["method"] = args.method
        if not args.no_figures:
            from .figures import write_figures

            row["figures"] = [
                str(p.relative_to(out)) for p in write_figures(result, out, gif=not args.no_gif)
            ]
        rows.append(row)
    atomic_write_text(
        out / "summary.json", json.dumps(json_safe(rows), indent=2, allow_nan=False, default=str) + "\n"
    )
    print(_table(rows))
    print(f"\nwrote {out / 'summary.json'}" + ("" if args.no_figures else " and the figures"))
    failed = [r for r in rows if r["termination"]["cause"] not in ("t_end",)]
    return 1 if failed else 0


def plain_text(doc: str) -> str:
    """``doc`` without reStructuredText markup (``code``, :role:`target`), for ``--help``."""
    text = re.sub(r":\w+:`~?([^`]+)`", r"\1", doc)
    return text.replace("``", "")


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's case study (Figs. 4-10) from the shipped specs",
        description=plain_text(__doc__ or ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="results", help="output directory (default: results)")
    p.add_argument(
        "--method",
        default="event",
        choices=["event", "euler"],
        help="event: adaptive integration with event detection (default); "
        "euler: the paper's fixed-step Euler, guards checked once per step",
    )
    p.add_argument("--euler-dt", type=float, default=2e-3, help="Euler step (s), default 2e-3")
    p.add_argument(
        "--scenario",
        action="append",
        choices=[s.name for s in SCENARIOS],
        help="run only this scenario (repeatable)",
    )
    p.add_argument("--no-figures", action="store_true", help="write summary.json only")
    p.add_argument("--no-gif", action="store_true", help="skip the animated GIFs")
    p.set_defaults(handler=run)
