"""``hybrid flatten SPEC -o FLAT.yaml``: a network spec as one plain automaton.

The flat automaton has the product locations reachable from the initial one(s) along edges
(guards ignored), named by their components' locations joined with ``__`` (components with one
location left out), and the same edges in the same firing order as the on-the-fly product, so
``hybrid simulate`` gives the same run. A plain spec is written back unchanged in meaning.
Exit codes: 0 written, 2 invalid input.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..errors import ModelError, SpecError

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "flatten",
        help="write a network spec as one flat automaton",
        description="Compose a network spec (components/network) into one automaton and write it as a spec.",
        epilog="example:\n  hybrid flatten net.yaml -o flat.yaml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("spec", metavar="SPEC")
    parser.add_argument("-o", "--output", required=True, metavar="FLAT.yaml", help="- for stdout")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from ..io import atomic_write_text
    from ..spec import load_spec
    from ..spec.write import automaton_document, document_yaml

    spec = load_spec(args.spec)
    try:
        doc = automaton_document(spec.automaton, spec.options)
    except ModelError as exc:
        raise SpecError([f"{args.spec}: cannot flatten: {exc}"]) from None
    if isinstance(spec.document.get("verify"), dict):
        doc["verify"] = spec.document["verify"]
    text = document_yaml(doc, f"Flattened from {args.spec} by hybrid flatten")
    if args.output == "-":
        sys.stdout.write(text)
        return 0
    try:
        atomic_write_text(args.output, text)
    except OSError as exc:
        print(f"hybrid flatten: error: cannot write {args.output}: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {args.output}")
    return 0
