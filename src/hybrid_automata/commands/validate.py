"""``hybrid validate SPEC...``: check spec files without simulating them.

Prints ``OK path`` for every valid spec (stdout) and every problem of every invalid one
(stderr, ``file:line:column: path: message``). Exit code 0 when all are valid, 2 otherwise.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..errors import HybridAutomatonError, SpecError

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "validate",
        help="check spec files (every error, with file:line:column)",
        description="Check spec files: YAML, keys, names, expressions, references. Nothing is simulated.",
        epilog="example:\n  hybrid validate specs/*.yaml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("specs", nargs="+", metavar="SPEC", help="spec file(s)")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from ..spec import load_spec

    invalid = 0
    for path in args.specs:
        try:
            load_spec(path)
        except SpecError as exc:
            invalid += 1
            for line in exc.errors:
                print(line, file=sys.stderr)
        except HybridAutomatonError as exc:
            invalid += 1
            print(f"{path}: error: {exc}", file=sys.stderr)
        else:
            print(f"OK {path}")
    return 2 if invalid else 0
