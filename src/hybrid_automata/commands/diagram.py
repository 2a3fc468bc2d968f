"""``hybrid diagram SPEC [-o OUT]``: draw a spec's automaton as DOT, SVG, PNG or PDF.

The format follows ``--format`` or the extension of ``OUT`` (``.dot``/``.gv``, ``.svg``,
``.png``, ``.pdf``); ``-o -`` writes to standard output (DOT unless ``--format`` says
otherwise). Without ``-o`` the diagram goes to ``<spec stem>.svg`` (``.<format>`` with
``--format``) in the current directory, and the path written is printed.
``--detail`` chooses what is drawn: ``labels`` (edge labels only, as in the
paper's figures), ``guards`` (plus guards) or ``full`` (plus resets, flows, algebraic
variables and invariants). Rendering uses Graphviz ``dot``; without it, PNG/SVG/PDF are
drawn with matplotlib and a one-line notice goes to stderr.

Exit codes: 0 written; 1 Graphviz failed (the message carries dot's own error output);
invalid input or an unwritable output path (checked before the spec is loaded) raises a
``HybridAutomatonError`` (the CLI exits 2).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..io import check_outputs
from ..render import DETAILS, FORMATS, GraphvizError, format_for_path, render, write_diagram

__all__ = ["NAME", "register", "run"]

NAME = "diagram"

EPILOG = """examples:
  hybrid diagram specs/bouncing_ball.yaml            # writes bouncing_ball.svg
  hybrid diagram specs/bouncing_ball.yaml -o ball.svg
  hybrid diagram specs/thermostat.yaml -o thermostat.png --detail full
  hybrid diagram specs/water_tanks.yaml -o - --detail guards | dot -Tpdf > tanks.pdf
"""


def _assignment(item: str) -> tuple[str, str]:
    name, sep, value = item.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {item!r}")
    return name.strip(), value


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``diagram`` sub-parser to ``subparsers``."""
    parser = subparsers.add_parser(
        NAME,
        help="draw a spec's automaton (DOT, SVG, PNG, PDF)",
        description="Draw the hybrid automaton of a spec file: locations as nodes, edges with "
        "their labels (and, with --detail, guards, resets, flows and invariants).",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("spec", type=Path, help="spec file (YAML)")
    parser.add_argument(
        "-o", "--output", metavar="OUT",
        help="output file; '-' writes to standard output (default: <spec stem>.svg, or .<format>)",
    )
    parser.add_argument(
        "--format", choices=FORMATS, default=None, help="output format (default: from the extension of OUT)"
    )
    parser.add_argument(
        "--detail",
        choices=DETAILS,
        default="labels",
        help="labels: edge labels only (default); guards: plus guards; "
        "full: plus resets, flows and invariants",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        type=_assignment,
        metavar="NAME=VALUE",
        help="override a parameter, an initial value or a dotted path of the spec (repeatable)",
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Load the spec, render the diagram and write it; return the exit code."""
    from ..spec import load_spec

    output = args.output or f"{Path(args.spec).stem}.{args.format or 'svg'}"
    fmt = format_for_path(output, args.format)
    check_outputs([("-o", output)])
    spec = load_spec(args.spec, overrides=dict(args.overrides))
    source: Any = spec.automaton
    if spec.network is not None:  # a network spec: one cluster per instance
        from ..network.diagram import network_graph

        source = network_graph(spec.network)
    try:
        if output == "-":
            data = render(source, fmt, args.detail)
            if fmt == "dot":
                sys.stdout.write(data.decode("utf-8"))
                sys.stdout.flush()
            else:
                sys.stdout.buffer.write(data)
                sys.stdout.buffer.flush()
        else:
            write_diagram(source, output, fmt, args.detail)
            if args.output is None:
                print(f"wrote {output}")
    except GraphvizError as exc:
        print(f"hybrid diagram: error: {exc}", file=sys.stderr)
        return 1
    return 0
