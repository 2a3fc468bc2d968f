"""Shared diagram-test helpers: the paper's kinematic-state automata, a graph of hostile names
and DOT parsing with pydot."""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import pydot

from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text

ROOT = Path(__file__).resolve().parents[2]

#: Each edge's label names its target (paper §IV): β → q0, α → q1, θ → q2, π → q3.
BY_TARGET = {"q0": "β", "q1": "α", "q2": "θ", "q3": "π"}


def kinematic_states(states: tuple[str, ...]) -> HybridAutomaton:
    """The shape of the paper's Figs. 2/3: complete among ``states`` (no self-loops)."""
    gammas = tuple(f"gamma_{q}" for q in states)
    return HybridAutomaton(
        name=f"{len(states)}-states",
        variables=gammas,
        locations=tuple(location_from_text(q, {g: "0" for g in gammas}, f"gamma_{q} >= 1") for q in states),
        edges=tuple(
            edge_from_text(s, t, BY_TARGET[t], f"gamma_{s} <= 1", {f"gamma_{t}": "1"})
            for s in states
            for t in states
            if s != t
        ),
        initial_location="q0",
        initial_state=dict.fromkeys(gammas, 2.0),
        labels=tuple(BY_TARGET[q] for q in states),
    )


def parse(dot_text: str) -> pydot.Dot:
    graphs = pydot.graph_from_dot_data(dot_text)
    assert graphs is not None and len(graphs) == 1
    return graphs[0]


NASTY = ['q"0', "a<b>&c", "50%", "{x}", "back\\slash", "tail\\", "θ_β", "π:port"]


def nasty_graph() -> nx.MultiDiGraph:
    """Hand-built graph whose names and texts a model would reject, to stress the quoting."""
    g = nx.MultiDiGraph(name='n"a<m>e')
    for i, name in enumerate(NASTY):
        g.add_node(
            name,
            initial=i == 0,
            flow={"x": f'"{name}" < 1 & 2 > {{3}}'},
            invariant=f"{name} >= 0",
            description=f"desc {name}",
        )
    for i, (u, v) in enumerate(zip(NASTY, NASTY[1:] + NASTY[:1], strict=True)):
        g.add_edge(
            u, v, key=i, display=f'α"{i}"<β>&%{{}}\\', guard=f'{u} <= "1"', reset={"x": "<0>"}, priority=i
        )
    return g
