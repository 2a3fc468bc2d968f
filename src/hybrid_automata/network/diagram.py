"""A network as a graph of clusters: one cluster per instance, its locations and edges.

Node ids are ``<instance>.<location>``; nodes carry the attributes of
:func:`hybrid_automata.graph.to_networkx` plus ``cluster`` (the instance name) and ``display``
(the location name drawn). Synchronised edges show their (network) label in every component.
No product is built: this is the structure as written.
"""

from __future__ import annotations

import networkx as nx

from .compose import Network

__all__ = ["network_graph"]


def network_graph(network: Network) -> nx.MultiDiGraph:
    graph = nx.MultiDiGraph(
        name=network.name,
        description=network.description,
        variables=tuple(network.variables),
        labels=tuple(network.labels),
    )
    initial = dict(zip((c.name for c in network.components), network.initial_key(), strict=True))
    key = 0
    for c in network.components:
        for loc in c.locations.values():
            graph.add_node(
                f"{c.name}.{loc.name}",
                flow=dict(loc.flow),
                invariant=loc.invariant,
                algebraic=dict(loc.algebraic),
                initial=initial[c.name] == loc.name,
                description="urgent" if loc.urgent else "",
                cluster=c.name,
                cluster_label=f"{c.name}: {c.component}",
                display=loc.name,
            )
        for e in c.edges:
            graph.add_edge(
                f"{c.name}.{e.source}",
                f"{c.name}.{e.target}",
                key=key,
                label=e.label,
                display=e.label or "",
                guard=e.guard,
                reset=dict(e.reset),
                priority=e.priority,
            )
            key += 1
    return graph
