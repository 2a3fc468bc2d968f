"""``hybrid simulate SPEC --sample N --seed S``: N runs from points of the initial set.

Points are drawn uniformly from ``initial.box`` (numpy ``default_rng(seed)``); each starts in
``initial.location`` when the spec names one, else in the first candidate location whose
invariant holds at the point (see :mod:`hybrid_automata.initial_sets`).
Outputs: ``--json PATH`` writes ``{"samples": [{"initial_location", "initial_state", "run"}]}``
with one entry per sample (``run`` as written by ``--json`` for one run); ``--csv PATH`` and
``--plot PATH`` write one file per sample, named ``STEM_<i>SUFFIX`` (i = 0 .. N-1).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, cast

from ..errors import HybridAutomatonError, SpecError
from ..initial_sets import sample_initial
from ..io import atomic_write_text, json_safe
from ..model import HybridAutomaton
from ..trajectory import Trajectory

__all__ = ["automaton_for_run", "run_samples", "sample_path"]


def automaton_for_run(spec: Any) -> HybridAutomaton:
    """The automaton to simulate: a network spec composes on the fly, others run as loaded."""
    if getattr(spec, "network", None) is not None:
        from ..network import ProductAutomaton

        a = spec.automaton
        return cast(HybridAutomaton, ProductAutomaton(spec.network, a.initial_location, a.initial_state))
    return cast(HybridAutomaton, spec.automaton)


def sample_path(path: str, i: int) -> str:
    p = Path(path)
    return str(p.with_name(f"{p.stem}_{i}{p.suffix}"))


def run_samples(args: argparse.Namespace, spec: Any, options: Any, failed: frozenset[str]) -> int:
    from ..simulate import simulate

    if args.sample < 1:
        raise SpecError([f"hybrid simulate: --sample must be a positive integer, got {args.sample}"])
    base = automaton_for_run(spec)
    choose = None
    if getattr(spec, "network", None) is not None:
        from ..network.product import initial_chooser

        choose = initial_chooser(cast(Any, base))
    elif isinstance((spec.document.get("initial") or {}).get("location"), str):
        fixed = spec.automaton.initial_location  # the spec names the location: every sample starts there
        choose = lambda state: fixed  # noqa: E731
    try:
        points = sample_initial(spec.automaton, args.sample, args.seed, choose)
    except HybridAutomatonError as exc:
        raise SpecError([f"{spec.path}: initial: {exc}"]) from None
    runs: list[tuple[str, dict[str, float], Trajectory]] = []
    for location, state in points:
        automaton = base.with_changes(initial_location=location, initial_state=state)
        runs.append((location, state, simulate(automaton, options)))
    out = sys.stderr if args.json == "-" else sys.stdout
    doc = {
        "samples": [
            {"initial_location": loc, "initial_state": st, "run": tr.to_dict()} for loc, st, tr in runs
        ]
    }
    try:
        if args.json == "-":
            sys.stdout.write(json.dumps(json_safe(doc)) + "\n")
        elif args.json:
            atomic_write_text(args.json, json.dumps(json_safe(doc), indent=2) + "\n")
        for i, (_, _, tr) in enumerate(runs):
            if args.csv:
                tr.write_csv(sample_path(args.csv, i))
            if args.plot:
                from ..plot import plot_trajectory

                plot_trajectory(tr, sample_path(args.plot, i))
    except OSError as exc:
        print(f"hybrid simulate: error: cannot write output: {exc}", file=sys.stderr)
        return 2
    for i, (loc, st, tr) in enumerate(runs):
        point = ", ".join(f"{k} = {v:.6g}" for k, v in st.items())
        term = tr.termination
        print(
            f"sample {i}: {loc} at {point}: {term.cause} at t = {term.t:.9g} after {len(tr.jumps)} jump(s)",
            file=out,
        )
    return 1 if any(tr.termination.cause in failed for _, _, tr in runs) else 0
