"""Running ``hybrid`` in this process (fast; the entry points are those of the installed tree)."""

from __future__ import annotations

from typing import Any

from hybrid_automata.cli import main


def run(capsys: Any, *args: str) -> tuple[int, str, str]:
    """``hybrid ARGS`` -> (exit code, stdout, stderr)."""
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err
