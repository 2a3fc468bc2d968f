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
from typing import Any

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


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The ``hybrid`` parser with the sub-commands of the entry-point group.

    With ``argv`` whose first word names a command, only that command's entry point is
    loaded (its imports are all a run pays for: ``hybrid verify`` does not import the robot
    plug-in's commands); none for ``--version``; every entry point otherwise (no command,
    ``--help``, an unknown name: the listing and the error need them all), and also when the
    entry point of that name did not register a command of that name.
    """
    parser = _Parser(
        prog="hybrid",
        description="Define, simulate, draw and verify hybrid automata.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"hybrid {__version__}")
    sub = parser.add_subparsers(title="commands", metavar="COMMAND", parser_class=_Parser)
    if argv and argv[0] == "--version":
        return parser  # (prints the version and exits: no command is needed)
    from .plugins import command_entry_points  # imports the model (sympy): inside main's Ctrl-C guard

    entry_points = command_entry_points()
    wanted = argv[0] if argv and not argv[0].startswith("-") else None
    named = [ep for ep in entry_points if ep.name == wanted]
    _register(sub, named)
    if wanted not in sub.choices:
        _register(sub, [ep for ep in entry_points if ep not in named])
    return parser


def _register(sub: Any, entry_points: Sequence[Any]) -> None:
    for ep in entry_points:
        try:
            register = ep.load()
            register(sub)
        except Exception as exc:  # a broken plug-in must not take the CLI down
            print(f"hybrid: warning: command {ep.name!r} could not be loaded: {exc}", file=sys.stderr)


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
    words = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(words)
    args = parser.parse_args(words)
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
