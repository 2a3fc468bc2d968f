"""Builders of the small automata the simulator tests write inline: ``L`` (a location from
text), ``E`` (an edge from text) and ``one_var`` (an automaton of the one variable ``x``)."""

from __future__ import annotations

from hybrid_automata.model import HybridAutomaton, Location, edge_from_text, location_from_text

L = location_from_text
E = edge_from_text


def one_var(
    name: str, locations: tuple[Location, ...], edges: tuple, x0: float = 0.0, **kw: object
) -> HybridAutomaton:  # type: ignore[type-arg]
    return HybridAutomaton(name, ("x",), locations, edges, locations[0].name, {"x": x0}, **kw)  # type: ignore[arg-type]
