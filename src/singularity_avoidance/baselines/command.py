"""``hybrid compare``: the hybrid method against fixed-state, DLS and pseudoinverse baselines.

Runs, for every SPEC (a ``singularity_avoidance`` case study; default: the shipped three- and
four-state case studies), the spec's avoidance automaton and three baselines on the same
task, initial posture, CLIK gain and simulation options, all through the framework's
simulator, and writes to ``--out`` (default ``results/compare``):

* ``comparison.md`` and ``comparison.json``: tracking errors, peak joint rate, minimum |det| of
  the active secondary set, minimum manipulability, switches, joint travel, wall time and the
  termination cause, per method and scenario;
* ``comparison.png``: errors, peak joint rate and the initial state's |det| against time;
* the hybrid method's own figures (``<scenario>_*.png``, as ``hybrid reproduce``), unless
  ``--no-hybrid-figures``.

Exit codes: 0 when every hybrid run reaches t_end (a baseline that fails is a result, reported
in the table), 1 when a hybrid run does not, 2 for invalid input (spec, options, an
unwritable --out), checked before any run.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from hybrid_automata.errors import InvalidOptionError
from hybrid_automata.spec import load_spec

from ..analysis import case_study_of
from .compare import CompareOptions, compare
from .report import markdown_table, write_report

__all__ = ["check_output_dir", "register", "run"]

DEFAULT_SPECS = ("fig3_three_states.yaml", "fig2_four_states.yaml")


def check_output_dir(out: Path) -> None:
    """Create ``out`` if needed and check that files can be written in it; raise
    :class:`InvalidOptionError` naming the problem otherwise."""
    if out.exists() and not out.is_dir():
        raise InvalidOptionError(f"--out {out} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".write-check-"):
            pass
    except OSError as exc:
        raise InvalidOptionError(f"--out {out} is not writable: {exc.strerror or exc}") from None


def _positive(name: str, value: float | None) -> None:
    if value is not None and not (math.isfinite(value) and value > 0):
        raise InvalidOptionError(f"{name} must be a positive number, got {value!r}")


def run(args: argparse.Namespace) -> int:
    _positive("--t-end", args.t_end)
    _positive("--dls-epsilon", args.dls_epsilon)
    _positive("--pinv-weight", args.pinv_weight)
    if not (math.isfinite(args.dls_lambda_max) and args.dls_lambda_max >= 0):
        raise InvalidOptionError(f"--dls-lambda-max must be >= 0, got {args.dls_lambda_max!r}")
    if args.specs:
        paths = [Path(p) for p in args.specs]
    else:
        from ..reproduce import case_study_spec

        paths = [case_study_spec(name) for name in DEFAULT_SPECS]
    specs = [load_spec(p) for p in paths]  # SpecError: exit 2, before any run
    for path, spec in zip(paths, specs, strict=True):
        try:
            case_study_of(spec.automaton)
        except TypeError:
            raise InvalidOptionError(
                f"{path}: not a singularity_avoidance case study (plugin: singularity_avoidance)"
            ) from None
    out = Path(args.out)
    check_output_dir(out)
    options = CompareOptions(
        lambda_max=args.dls_lambda_max,
        epsilon=args.dls_epsilon,
        variant=args.dls_variant,
        pinv_weight=args.pinv_weight,
        t_end=args.t_end,
        hybrid_analysis=not args.no_hybrid_figures,
    )
    result = compare(specs, options)
    written = write_report(out, result)
    if not args.no_hybrid_figures:
        from ..figures import write_figures

        for analysis in result.analyses:
            written += write_figures(analysis, out, gif=False)
    print(markdown_table(result.rows), end="")
    for scenario, d in result.dls.items():
        print(f"DLS ({scenario}): {d['formula']}; λ_max = {d['lambda_max']:g}, ε = {d['epsilon']:.6g}")
    print(f"\nwrote {len(written)} files to {out}{os.sep}")
    failed = [s.metrics for s in result.series if s.method == "hybrid" and not s.metrics["reaches_t_end"]]
    for row in failed:
        term = row["termination"]
        where = f"{term['cause']} at t={term['t']:.6g}"
        print(f"hybrid {row['scenario']}: {where}: {term['message']}", file=sys.stderr)
    return 1 if failed else 0


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "compare",
        help="compare the hybrid method with fixed-state, DLS and pseudoinverse baselines",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "specs",
        nargs="*",
        metavar="SPEC",
        help="case-study specs (default: the shipped three- and four-state ones)",
    )
    p.add_argument("--out", default="results/compare", help="output directory (default: results/compare)")
    p.add_argument("--t-end", type=float, default=None, help="override the specs' t_end (s)")
    p.add_argument(
        "--dls-lambda-max", type=float, default=0.5, help="DLS: maximum damping λ_max (default 0.5)"
    )
    p.add_argument(
        "--dls-epsilon",
        type=float,
        default=None,
        help="DLS: threshold ε of σ_min (or w0 of |det J_s|); default: its value at the initial "
        "state's singular-vicinity posture",
    )
    p.add_argument(
        "--dls-variant",
        choices=["sigma", "manipulability"],
        default="sigma",
        help="DLS damping: sigma (Chiaverini, default) or manipulability (Nakamura-Hanafusa)",
    )
    p.add_argument(
        "--pinv-weight",
        type=float,
        default=1.0,
        help="pseudoinverse: weight of the joints outside the initial secondary set in the "
        "norm Σ w_i q̇_i² (default 1: plain minimum norm)",
    )
    p.add_argument("--no-hybrid-figures", action="store_true", help="skip the hybrid method's own figures")
    p.set_defaults(handler=run)
