"""What a diagram says, shared by the DOT and matplotlib renderers: the detail levels, the graph
drawn (an automaton's, or one given), and the text lines beside each edge and inside each node."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeAlias

import networkx as nx

from .errors import InvalidOptionError
from .graph import to_networkx
from .model import HybridAutomaton

__all__ = [
    "DETAILS",
    "Source",
    "check_detail",
    "edge_display",
    "edge_lines",
    "node_lines",
    "ordered_edges",
    "source_graph",
]

#: Detail levels, from the least to the most detailed.
DETAILS: tuple[str, ...] = ("labels", "guards", "full")

#: What the renderers accept: an automaton, or a graph made by :func:`to_networkx` (or alike).
Source: TypeAlias = HybridAutomaton | nx.MultiDiGraph


def check_detail(detail: str) -> None:
    """Raise :class:`InvalidOptionError` unless ``detail`` is one of :data:`DETAILS`."""
    if detail not in DETAILS:
        raise InvalidOptionError(f"unknown detail level {detail!r}; known levels: {', '.join(DETAILS)}")


def source_graph(source: Source) -> nx.MultiDiGraph:
    """The graph to draw: the automaton's (:func:`to_networkx`), or the graph itself."""
    if isinstance(source, HybridAutomaton):
        return to_networkx(source)
    if isinstance(source, nx.MultiDiGraph):
        return source
    raise InvalidOptionError(
        f"cannot draw a {type(source).__name__}; expected a HybridAutomaton or a networkx.MultiDiGraph"
    )


def _mapping(value: Any) -> Mapping[str, str]:
    return value if isinstance(value, Mapping) else {}


def ordered_edges(graph: nx.MultiDiGraph) -> list[tuple[Any, Any, Any, dict[str, Any]]]:
    """Edges by key when every key is an integer (automaton edge index), else graph order."""
    edges = list(graph.edges(keys=True, data=True))
    if all(isinstance(k, int) and not isinstance(k, bool) for _, _, k, _ in edges):
        edges.sort(key=lambda e: e[2])
    return edges


def edge_display(data: Mapping[str, Any]) -> str:
    """The text an edge shows for its label: its ``display`` text, else its label, else ``""``."""
    display = data.get("display")
    if display is None:
        label = data.get("label")
        display = "" if label is None else label
    return str(display)


def edge_lines(data: Mapping[str, Any], detail: str) -> list[str]:
    """The lines drawn beside an edge: label, ``[guard]``, resets, priority."""
    lines = []
    display = edge_display(data)
    if display:
        lines.append(display)
    if detail in ("guards", "full"):
        guard = str(data.get("guard", "true"))
        if guard != "true":
            lines.append(f"[{guard}]")
    if detail == "full":
        for var, expr in _mapping(data.get("reset")).items():
            lines.append(str(expr) if var == "*" else f"{var} := {expr}")
        priority = data.get("priority", 0)
        if priority:
            lines.append(f"priority {priority}")
    return lines


def node_lines(name: str, data: Mapping[str, Any]) -> list[str]:
    """The body lines of a node in ``"full"`` detail: flow, algebraic variables, invariant."""
    lines = []
    for var, expr in _mapping(data.get("flow")).items():
        lines.append(str(expr) if var == "*" else f"{var}' = {expr}")
    for var, expr in _mapping(data.get("algebraic")).items():
        text = str(expr)
        if var == "*":
            lines.append(text)
        else:  # implicit equations already read "0 = g"
            lines.append(f"{var}: {text}" if text.startswith("0 = ") else f"{var} = {text}")
    invariant = str(data.get("invariant", "true"))
    if invariant != "true":
        lines.append(f"inv: {invariant}")
    return lines
