"""``hybrid simulate SPEC``: run a spec and write JSON, CSV and a plot.

Exit codes: 0 when the run ends normally, that is with ``t_end``, ``zeno`` or ``max_jumps``
(a Zeno model such as the bouncing ball legitimately ends with ``zeno``); 1 when it fails
(``blocked``, ``solver_failure``, ``non_finite``); 2 for invalid input (spec, options, output
paths). Output files are written atomically and also after a failed run (they describe it).
Every output path is checked before the run; either all output files are written or none.
A one-paragraph summary goes to stdout, or to stderr when ``--json -`` or ``--csv -`` writes
to stdout.
A progress bar (tqdm) is shown on stderr only when stderr is a terminal.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

from ..errors import InvalidOptionError, SpecError, known_list
from ..io import StagedOutputs, check_outputs
from ..model import HybridAutomaton
from ..simulate import SOLVE_IVP_METHODS
from ..trajectory import Trajectory

__all__ = ["FAILED_CAUSES", "register", "run", "summary"]

#: Termination causes that make ``hybrid simulate`` exit with 1.
FAILED_CAUSES = frozenset({"blocked", "solver_failure", "non_finite", "memory_limit"})


def _plotted_names(option: str, text: str, automaton: HybridAutomaton) -> list[str]:
    """The comma-separated variables or signals of ``--plot-vars`` / ``--phase``."""
    names = [v.strip() for v in text.split(",") if v.strip()]
    known = [*automaton.variables, *(s.name for s in automaton.signals)]
    unknown = [v for v in names if v not in known]
    if unknown:
        raise InvalidOptionError(
            f"{option}: unknown variable or signal {unknown[0]!r}; variables: "
            f"{known_list(automaton.variables)}; signals: {known_list(s.name for s in automaton.signals)}"
        )
    return names


def _plot_signals(automaton: HybridAutomaton, names: list[str] | None) -> dict[str, Any]:
    """The signal functions among ``names`` (variables are in the trajectory already)."""
    wanted = set(names or ())
    return {s.name: s.fn for s in automaton.signals if s.name in wanted}


def _phase(args: argparse.Namespace, automaton: HybridAutomaton) -> tuple[str, str] | None:
    text = getattr(args, "phase", None)
    if not text:
        return None
    if not args.plot:
        raise InvalidOptionError("--phase draws into the --plot file; give --plot PATH too")
    names = _plotted_names("--phase", text, automaton)
    if len(names) != 2:
        raise InvalidOptionError(f"--phase takes two names X,Y (horizontal, vertical axis), got {text!r}")
    return names[0], names[1]


def _plot_variables(args: argparse.Namespace, automaton: HybridAutomaton) -> list[str] | None:
    """``--plot-vars`` if given, else the automaton's ``metadata["plot_variables"]``, else all.
    Signals (``HybridAutomaton.signals``) may be named like variables."""
    requested = getattr(args, "plot_vars", None)
    if requested:
        return _plotted_names("--plot-vars", requested, automaton)
    chosen = automaton.metadata.get("plot_variables")
    return [str(v) for v in chosen] if chosen else None


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "simulate",
        help="simulate a spec; write JSON, CSV, plot",
        description=(
            "Simulate a spec file. Exit code 0 for a run ending with t_end, zeno or max_jumps, "
            "1 for blocked, solver_failure or non_finite, 2 for invalid input."
        ),
        epilog=(
            "examples:\n"
            "  hybrid simulate specs/bouncing_ball.yaml --plot ball.png\n"
            "  hybrid simulate specs/bouncing_ball.yaml --set e=0.5 --json -\n"
            "  hybrid simulate specs/thermostat.yaml --set x=19 --t-end 60 --csv run.csv\n"
            "  hybrid simulate specs/water_tanks.yaml --set simulation.zeno.jumps=20"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("spec", metavar="SPEC", help="spec file")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter, an initial value or a dotted path (repeatable)",
    )
    parser.add_argument("--t-end", type=float, metavar="T", help="end time (replaces simulation.t_end)")
    parser.add_argument("--method", choices=(*SOLVE_IVP_METHODS, "Euler"), help="integration method")
    parser.add_argument("--json", metavar="PATH|-", help="write the run as JSON (- for stdout)")
    parser.add_argument("--csv", metavar="PATH|-", help="write the integrator points as CSV (- for stdout)")
    parser.add_argument("--plot", metavar="PATH", help="draw the run (png, svg, pdf, ...)")
    parser.add_argument(
        "--plot-vars",
        metavar="A,B,...",
        help="variables or signals to draw with --plot (default: the automaton's metadata "
        "'plot_variables', else every variable)",
    )
    parser.add_argument(
        "--phase",
        metavar="X,Y",
        help="draw the phase plane Y against X (variables or signals) into the --plot file",
    )
    parser.add_argument("--sample", type=int, metavar="N",
                        help="simulate N points drawn from the initial set (initial.box); docs/spaceex.md")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of --sample (default 0)")
    parser.set_defaults(handler=run)


def summary(traj: Trajectory) -> str:
    """A short human-readable summary of a run."""
    term = traj.termination
    state = ", ".join(f"{k} = {v:.6g}" for k, v in traj.final_state.items())
    hint = f"\n  hint: {term.hint}" if term.hint else ""
    return (
        f"{traj.automaton}: {term.cause} at t = {term.t:.9g} in {term.location!r} "
        f"after {len(traj.jumps)} jump(s)\n"
        f"  {term.message}\n"
        f"  final state: {state}{hint}"
    )


def _progress(t0: float, t_end: float) -> tuple[Callable[[float], None] | None, Callable[[], None]]:
    if not sys.stderr.isatty():
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=max(t_end - t0, 0.0), unit="t", file=sys.stderr, leave=False,
               bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} [{elapsed}]")

    def update(t: float) -> None:
        bar.n = min(max(t - t0, 0.0), bar.total)
        bar.refresh()

    return update, bar.close


def _check_outputs(args: argparse.Namespace, filename: str) -> None:
    problems: list[str] = []
    if args.plot:
        from ..plot import supported_formats

        fmt = Path(args.plot).suffix.lstrip(".").lower()
        if fmt not in supported_formats():
            problems.append(
                f"hybrid simulate: --plot {args.plot}: unknown format {fmt!r}; "
                f"supported: {', '.join(supported_formats())}"
            )
    if problems:
        raise SpecError(problems)
    check_outputs([(f"--{opt}", getattr(args, opt, None)) for opt in ("json", "csv", "plot")])


def run(args: argparse.Namespace) -> int:
    from ..simulate import simulate
    from ..spec import load_spec
    from ..spec.overrides import parse_assignment

    overrides: dict[str, str] = {}
    for item in args.overrides:
        try:
            name, value = parse_assignment(item)
        except ValueError as exc:
            raise SpecError([f"hybrid simulate: --set: {exc}"]) from None
        overrides[name] = value
    _check_outputs(args, args.spec)
    spec = load_spec(args.spec, overrides=overrides, t_end=args.t_end, flatten_network=False)
    plot_vars = _plot_variables(args, spec.automaton) if args.plot else None
    phase = _phase(args, spec.automaton)
    options = spec.options
    if args.method:
        try:
            options = options.with_changes(method=args.method)
        except InvalidOptionError as exc:  # pragma: no cover - argparse checks the choices
            raise SpecError([f"hybrid simulate: --method: {exc}"]) from None
    from .sampling import automaton_for_run, run_samples

    if getattr(args, "sample", None) is not None:
        return run_samples(args, spec, options, FAILED_CAUSES)
    progress, close = _progress(options.t0, options.t_end)
    try:
        traj = simulate(automaton_for_run(spec), options, progress=progress)
    finally:
        close()
    out: TextIO = sys.stderr if "-" in (args.json, args.csv) else sys.stdout
    with StagedOutputs() as staged:  # every file or none
        if args.json and args.json != "-":
            staged.write_text(args.json, traj.to_json() + "\n")
        if args.csv and args.csv != "-":
            staged.write_text(args.csv, traj.to_csv())
        if args.plot:
            from ..plot import plot_trajectory

            plot_trajectory(traj, staged.path(args.plot), variables=plot_vars, phase=phase,
                            signals=_plot_signals(spec.automaton, [*(plot_vars or ()), *(phase or ())]))
    if args.json == "-":
        sys.stdout.write(traj.to_json() + "\n")
    if args.csv == "-":
        sys.stdout.write(traj.to_csv())
    print(summary(traj), file=out)
    return 1 if traj.termination.cause in FAILED_CAUSES else 0
