"""A :class:`~hybrid_automata.model.HybridAutomaton` written back as a spec document.

Only automata written in the expression language can be written (plug-in callables cannot);
:func:`automaton_document` raises :class:`~hybrid_automata.errors.ModelError` naming the first
element that is a callable. Used by ``hybrid flatten``.
"""

from __future__ import annotations

from typing import Any

import yaml

from ..errors import ModelError
from ..expressions import Expression, condition_text
from ..model import CallableAlgebraic, CallableFlow, CallableReset, HybridAutomaton
from ..simulate import SimulationOptions

__all__ = ["automaton_document", "document_yaml", "simulation_section"]


def _cond(text: str) -> str | bool:
    return True if text == "true" else False if text == "false" else text


def simulation_section(options: SimulationOptions) -> dict[str, Any]:
    """The ``simulation`` section of ``options`` (only fields that differ from the defaults)."""
    default = SimulationOptions().to_dict()
    mine = options.to_dict()
    out: dict[str, Any] = {}
    for key in (
        "t_end",
        "method",
        "rtol",
        "atol",
        "max_step",
        "max_jumps",
        "event_tol",
        "euler_dt",
        "transitions",
    ):
        if mine[key] != default[key]:
            out[key] = float("inf") if mine[key] == "inf" else mine[key]
    if (mine["zeno_jumps"], mine["zeno_window"]) != (default["zeno_jumps"], default["zeno_window"]):
        out["zeno"] = {"jumps": mine["zeno_jumps"], "window": mine["zeno_window"]}
    return out


def automaton_document(m: HybridAutomaton, options: SimulationOptions | None = None) -> dict[str, Any]:
    """The spec document of ``m`` (with its ``simulation`` section from ``options``)."""
    if m.inputs and any(not isinstance(w.value, Expression) for w in m.inputs):
        raise ModelError(f"automaton {m.name!r}: an input is a plug-in callable and cannot be written")
    if m.signals:
        raise ModelError(f"automaton {m.name!r}: signals are plug-in callables and cannot be written")
    doc: dict[str, Any] = {"name": m.name}
    if m.description:
        doc["description"] = m.description
    if m.parameters:
        doc["parameters"] = dict(m.parameters)
    doc["variables"] = list(m.variables)
    if m.inputs:
        doc["inputs"] = {w.name: w.value.text for w in m.inputs if isinstance(w.value, Expression)}
    if m.labels:
        doc["labels"] = list(m.labels)
    locations: dict[str, Any] = {}
    for loc in m.locations:
        if isinstance(loc.flow, CallableFlow) or isinstance(loc.algebraic, CallableAlgebraic):
            raise ModelError(f"location {loc.name!r}: a plug-in flow cannot be written as a spec")
        if loc.implicit is not None:
            raise ModelError(f"location {loc.name!r}: implicit algebraic equations are not written yet")
        spec: dict[str, Any] = {"flow": {v: e.text for v, e in loc.flow.items()}}
        inv = condition_text(loc.invariant)
        if inv != "true":
            spec["invariant"] = _cond(inv)
        if loc.algebraic:
            spec["algebraic"] = {z: e.text for z, e in loc.algebraic.items()}
        if loc.max_step is not None:
            spec["max_step"] = loc.max_step
        if loc.urgent:
            spec["urgent"] = True
        if loc.description:
            spec["description"] = loc.description
        locations[loc.name] = spec
    doc["locations"] = locations
    edges = []
    for i, e in enumerate(m.edges):
        if isinstance(e.reset, CallableReset):
            raise ModelError(f"edge {i} ({e.source} -> {e.target}): a plug-in reset cannot be written")
        edge: dict[str, Any] = {"source": e.source, "target": e.target}
        if e.label is not None:
            edge["label"] = e.label
        guard = condition_text(e.guard)
        if guard != "true":
            edge["guard"] = _cond(guard)
        if e.reset:
            edge["reset"] = {v: x.text for v, x in e.reset.items()}
        if e.priority:
            edge["priority"] = e.priority
        if e.urgency is not None:
            edge["urgency"] = e.urgency
        edges.append(edge)
    doc["edges"] = edges
    initial: dict[str, Any] = {"location": m.initial_location, "state": dict(m.initial_state)}
    if m.initial_set is not None:
        if m.initial_set.box:
            initial["box"] = {v: [lo, hi] for v, (lo, hi) in m.initial_set.box.items()}
        if m.initial_set.locations:
            initial["locations"] = list(m.initial_set.locations)
    doc["initial"] = initial
    if options is not None:
        sim = simulation_section(options)
        if sim:
            doc["simulation"] = sim
    return doc


def document_yaml(doc: dict[str, Any], header: str = "") -> str:
    """``doc`` as YAML text (keys in document order), with ``header`` as leading comments."""
    text = yaml.safe_dump(doc, sort_keys=False, width=110, allow_unicode=True)
    lines = "".join(f"# {line}\n" for line in header.splitlines())
    return lines + text
