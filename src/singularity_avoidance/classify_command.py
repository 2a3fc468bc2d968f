"""``hybrid classify SPEC [--json PATH] [--latex PATH]``: classify every secondary set.

Registered through the entry point group ``hybrid_automata.commands``. Prints a table of
every secondary set (joints, type, dependence, determinant), then each determinant
pretty-printed and as LaTeX (``--brief`` omits them). ``--json`` writes a list of
``{"secondary", "determinant", "depends_on", "type", "latex", "det_initial", "state",
"gamma"}`` rows -- ``det_initial`` is det Ns at the initial posture, ``state`` the name of
the spec state with this secondary set (or null) and ``gamma`` its γ at the initial posture
(or null). ``--latex`` writes a LaTeX ``tabular``. ``-`` means standard output (the table is
then not printed). Output paths are checked before the work; files are written atomically,
both or neither. Exit codes: 0 ok; invalid input or an unwritable output path raises a
``HybridAutomatonError`` (the CLI exits 2).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import sympy as sp

from hybrid_automata.io import StagedOutputs, check_outputs
from singularity_avoidance.cache import DeterminantCache
from singularity_avoidance.spec import RobotDocument, load_robot_document
from singularity_avoidance.states import (
    SecondarySet,
    StateType,
    classify,
    secondary_determinant,
)

__all__ = ["NAME", "classify_document", "format_table", "latex_table", "register", "run"]

NAME = "classify"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``classify`` sub-parser to ``subparsers``."""
    parser = subparsers.add_parser(
        NAME,
        help="classify the kinematic states (secondary joint sets) of a robot spec",
        description="Enumerate every choice of three secondary joints of the spec's planar "
        "chain, compute det Ns symbolically and classify it relative to the "
        "initial kinematic state (initial, equivalent, type1, type2, type3, "
        "always_singular).",
    )
    parser.add_argument("spec", type=Path, help="spec file with a robot: section")
    parser.add_argument("--json", metavar="PATH", help="write the rows as JSON ('-': stdout)")
    parser.add_argument("--latex", metavar="PATH", help="write a LaTeX table ('-': stdout)")
    parser.add_argument(
        "--brief", action="store_true", help="print only the table, not the pretty/LaTeX determinants"
    )
    parser.add_argument(
        "--no-cache",
        action="store_true",
        help="recompute the symbolic determinants; do not read or write the cache",
    )
    parser.set_defaults(handler=run)


def classify_document(
    document: RobotDocument, *, cache: DeterminantCache | None = None
) -> tuple[list[SecondarySet], list[dict[str, Any]]]:
    """Classified sets of ``document`` and their JSON rows (see the module docstring)."""
    assert document.initial_secondary is not None
    chain = document.chain
    sets = classify(chain, document.initial_secondary, cache=cache)
    named = {frozenset(s.secondary): name for name, s in document.states.items()}
    states = document.kinematic_states()
    q0 = chain.initial_posture
    rows = []
    for item in sets:
        row = item.as_dict()
        row["det_initial"] = secondary_determinant(chain, item.secondary, q0)
        name = named.get(frozenset(item.secondary))
        row["state"] = name
        row["gamma"] = states[name].gamma(q0) if name is not None else None
        rows.append(row)
    return sets, rows


def format_table(rows: list[dict[str, Any]]) -> str:
    """Plain-text table of the rows."""
    header = ("#", "secondary", "type", "depends_on", "det Ns", "state", "gamma(q0)")
    body = [
        (
            str(i + 1),
            ", ".join(r["secondary"]),
            r["type"],
            ", ".join(r["depends_on"]) or "-",
            r["determinant"],
            r["state"] or "",
            "" if r["gamma"] is None else f"{r['gamma']:.4g}",
        )
        for i, r in enumerate(rows)
    ]
    widths = [max(len(h), *(len(b[k]) for b in body)) for k, h in enumerate(header)]
    lines = [
        "  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)).rstrip()
        for line in (header, tuple("-" * w for w in widths), *body)
    ]
    counts = Counter(r["type"] for r in rows)
    lines.append("")
    lines.append(
        f"{len(rows)} secondary sets: " + ", ".join(f"{counts.get(t.value, 0)} {t.value}" for t in StateType)
    )
    return "\n".join(lines)


def _details(sets: list[SecondarySet]) -> str:
    blocks = []
    for i, item in enumerate(sets):
        blocks.append(
            f"[{i + 1}] {{{', '.join(item.secondary)}}}  ({item.type})\n{item.pretty}\nLaTeX: {item.latex}"
        )
    return "\n\n".join(blocks)


def latex_table(rows: list[dict[str, Any]]) -> str:
    """LaTeX ``tabular`` of the rows (needs no package)."""

    def joints(names: list[str]) -> str:
        return ", ".join(sp.latex(sp.Symbol(n)) for n in names)

    lines = [r"\begin{tabular}{llll}", r"\hline", r"Secondary & $\det N_s$ & Depends on & Type \\", r"\hline"]
    for r in rows:
        dep = f"${joints(r['depends_on'])}$" if r["depends_on"] else "--"
        kind = r["type"].replace("_", r"\_")
        lines.append(f"${joints(r['secondary'])}$ & ${r['latex']}$ & {dep} & {kind} \\\\")
    lines += [r"\hline", r"\end{tabular}", ""]
    return "\n".join(lines)


def _emit(target: str, text: str, staged: StagedOutputs) -> None:
    if target == "-":
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
    else:
        staged.write_text(target, text)


def run(args: argparse.Namespace) -> int:
    """Run ``hybrid classify``; return the exit code."""
    check_outputs([("--json", args.json), ("--latex", args.latex)])  # before the work
    document = load_robot_document(args.spec)
    cache = None if getattr(args, "no_cache", False) else DeterminantCache()
    sets, rows = classify_document(document, cache=cache)
    to_stdout = "-" in (args.json, args.latex)
    if not to_stdout:
        print(
            f"{document.path}: {document.chain.n} joints, initial secondary "
            f"{', '.join(document.initial_secondary or ())}"
        )
        print(format_table(rows))
        if not getattr(args, "brief", False):
            print()
            print(_details(sets))
    with StagedOutputs() as staged:  # both files or neither
        if args.json is not None:
            _emit(args.json, json.dumps(rows, indent=2) + "\n", staged)
        if args.latex is not None:
            _emit(args.latex, latex_table(rows), staged)
    return 0
