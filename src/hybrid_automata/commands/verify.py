"""``hybrid verify SPEC``: search the spec's ``verify`` ranges for counterexamples.

Exit codes: 0 when every property holds on every example, 1 when a property is refuted
(a counterexample is found and shrunk), 2 for invalid input (spec, ``verify`` section,
options). The text report goes to stdout (to stderr when ``--json -`` writes the JSON report
to stdout). The search is reproducible: the same ``--seed`` (default: ``verify.seed``, else
0) draws the same examples, with any ``--jobs``. A progress bar (tqdm) is shown on stderr
only when stderr is a terminal.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

from ..errors import InvalidOptionError, SpecError
from ..io import check_outputs
from ..spec.overrides import parse_assignment
from ..verify import load_plan, report_text, run_campaign, write_report

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "verify",
        help="search parameter and initial-value ranges for property violations (hypothesis)",
        description=(
            "Check the properties of a spec's verify section over its declared ranges with "
            "hypothesis; refuted properties get a shrunk counterexample and a reproduce command. "
            "Exit code 0 when all properties hold, 1 on a counterexample, 2 for invalid input."
        ),
        epilog=(
            "examples:\n"
            "  hybrid verify specs/bouncing_ball.yaml\n"
            "  hybrid verify specs/bouncing_ball.yaml --examples 200 --seed 3 --jobs 4 --json report.json\n"
            "  hybrid verify specs/fig3_three_states.yaml --search guided --examples 200\n"
            "  hybrid verify specs/bouncing_ball.yaml --dask local:2 --batch-size 10\n"
            "  hybrid verify specs/bouncing_ball.yaml --json - | jq '.properties[].holds'"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("spec", metavar="SPEC", help="spec file with a verify section")
    parser.add_argument("--examples", type=int, metavar="N",
                        help="examples per property (default: verify.examples)")
    parser.add_argument("--seed", type=int, metavar="S", help="search seed (default: verify.seed, else 0)")
    parser.add_argument("--jobs", type=int, default=1, metavar="J", help="worker processes (default 1)")
    parser.add_argument("--batch-size", type=int, metavar="B",
                        help="split each property's examples into batches of B (parallel units; "
                             "batches, not jobs, decide which examples are drawn)")
    parser.add_argument("--search", choices=("random", "guided"), default="random",
                        help="random: hypothesis draws the examples (default); guided: an "
                             "optimizer (differential evolution) drives them by robustness; "
                             "hypothesis shrinks the find")
    parser.add_argument("--dask", metavar="ADDRESS|local[:N]",
                        help="run the batches on a Dask scheduler (tcp://host:8786; the spec must be "
                             "readable at the same path on every worker) or on a LocalCluster of N "
                             "processes (local, default N=2); needs the [dask] extra")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="NAME=VALUE",
                        help="fixed override applied to every example (repeatable)")
    parser.add_argument("--t-end", type=float, metavar="T", help="end time (replaces simulation.t_end)")
    parser.add_argument("--json", metavar="PATH|-", help="write the JSON report (- for stdout)")
    parser.set_defaults(handler=run)


def _progress(total: int) -> tuple[Callable[[int], None] | None, Callable[[], None]]:
    if not sys.stderr.isatty():
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, unit="ex", file=sys.stderr, leave=False, desc="verify")
    return bar.update, bar.close


def run(args: argparse.Namespace) -> int:
    check_outputs([("--json", args.json)])  # before the campaign, not after it
    for name in ("examples", "jobs", "batch_size"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise InvalidOptionError(f"--{name.replace('_', '-')} must be a positive integer, got {value}")
    overrides: dict[str, str] = {}
    for item in args.overrides:
        try:
            key, value = parse_assignment(item)
        except ValueError as exc:
            raise SpecError([f"{args.spec}: --set: {exc}"]) from None
        overrides[key] = value
    if args.dask is not None:
        from ..verify.dask_backend import parse_dask_address

        parse_dask_address(args.dask)  # invalid addresses are input errors, before any work
        if args.jobs != 1:
            raise InvalidOptionError("--jobs and --dask exclude each other (Dask decides the parallelism)")
    plan = load_plan(args.spec, overrides or None, args.t_end)
    examples = args.examples if args.examples is not None else plan.section.examples
    update, close = _progress(examples * len(plan.properties))
    try:
        result = run_campaign(plan, examples=args.examples, seed=args.seed, jobs=args.jobs,
                              batch_size=args.batch_size, progress=update, search=args.search, dask=args.dask)
    finally:
        close()
    out = sys.stderr if args.json == "-" else sys.stdout
    print(report_text(result), file=out)
    if args.json:
        write_report(result, args.json)
    return 0 if result.holds else 1
