"""The ``hybrid`` command line.

Every sub-command is an entry point of the group ``hybrid_automata.commands`` (built-in and
plug-in commands alike), so installing a plug-in adds its commands without touching this
module. Exit codes: 0 ok, 1 a run that failed (a property refuted, a run blocked ...),
2 invalid input. Messages go to stderr, never as Python tracebacks.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import __version__
from .errors import HybridAutomatonError, SpecError

__all__ = ["EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_INVALID", "EXIT_OK", "build_parser", "main"]

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2
#: Exit code after Ctrl-C (128 + SIGINT), as shells report it.
EXIT_INTERRUPTED = 130

EPILOG = """examples:
  hybrid validate specs/bouncing_ball.yaml
  hybrid simulate specs/bouncing_ball.yaml --plot ball.png --json -
  hybrid simulate specs/thermostat.yaml --set x=19 --t-end 60 --csv run.csv
  hybrid diagram specs/fig3_three_states.yaml -o fig3.svg
  hybrid verify specs/bouncing_ball.yaml --examples 50 --seed 1
  hybrid reproduce --out results/
"""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_INVALID)


def build_parser() -> argparse.ArgumentParser:
    """The ``hybrid`` parser with every sub-command of the entry-point group."""
    from .plugins import command_entry_points  # imports the model (sympy): inside main's Ctrl-C guard

    parser = _Parser(
        prog="hybrid",
        description="Define, simulate, draw and verify hybrid automata.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"hybrid {__version__}")
    sub = parser.add_subparsers(title="commands", metavar="COMMAND", parser_class=_Parser)
    for ep in command_entry_points():
        try:
            register = ep.load()
            register(sub)
        except Exception as exc:  # a broken plug-in must not take the CLI down
            print(f"hybrid: warning: command {ep.name!r} could not be loaded: {exc}", file=sys.stderr)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``hybrid`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code.

    Ctrl-C at any point (imports of the sub-commands included) ends with one line and 130.
    """
    try:
        return _main(argv)
    except KeyboardInterrupt:
        print("hybrid: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = getattr(args, "handler", None)
    if handler is None:
        parser.print_help(sys.stderr)
        return EXIT_INVALID
    try:
        return int(handler(args))
    except SpecError as exc:
        for line in exc.errors:
            print(line, file=sys.stderr)
        return EXIT_INVALID
    except HybridAutomatonError as exc:
        print(f"hybrid: error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except BrokenPipeError:
        return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
