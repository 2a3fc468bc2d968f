"""``hybrid schema``: print the JSON Schema of the generic spec format."""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "schema",
        help="print the JSON Schema of the spec format",
        description="Print the JSON Schema of the generic spec format (plug-in sections not included).",
        epilog="example:\n  hybrid schema > spec.schema.json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("-o", "--output", metavar="PATH",
                        help="write to PATH (atomically; '-': stdout) instead of stdout")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from ..io import atomic_write_text, check_outputs
    from ..spec import schema_text

    check_outputs([("-o", args.output)])
    text = schema_text()
    if args.output and args.output != "-":
        atomic_write_text(args.output, text)
    else:
        sys.stdout.write(text)
    return 0
