"""The text of diagrams, shared by both renderers: edge lines per detail level, node lines,
the order of edges and the graph drawn."""

from __future__ import annotations

import networkx as nx
import pytest

from hybrid_automata.errors import InvalidOptionError
from hybrid_automata.render_labels import (
    DETAILS,
    check_detail,
    edge_display,
    edge_lines,
    node_lines,
    ordered_edges,
    source_graph,
)
from tests.hybrid_automata.examples import bouncing_ball

EDGE = {"label": "bounce", "guard": "x <= 0 and v < 0", "reset": {"v": "-e*v"}, "priority": 2}


def test_edge_lines_grow_with_the_detail_level() -> None:
    assert edge_lines(EDGE, "labels") == ["bounce"]
    assert edge_lines(EDGE, "guards") == ["bounce", "[x <= 0 and v < 0]"]
    assert edge_lines(EDGE, "full") == ["bounce", "[x <= 0 and v < 0]", "v := -e*v", "priority 2"]
    # a true guard, no label, priority 0 and a plug-in's reset ("*") add nothing or the text as it is
    assert edge_lines({"guard": "true", "reset": {"*": "plug-in reset"}}, "full") == ["plug-in reset"]
    assert edge_lines({"display": "α", "label": "alpha"}, "labels") == ["α"]
    assert edge_display({}) == ""


def test_node_lines_show_flow_algebraic_variables_and_invariant() -> None:
    data = {
        "flow": {"x": "v", "v": "-g"},
        "algebraic": {"z": "x + 1", "w": "0 = w**3 + w - x", "*": "from the plug-in"},
        "invariant": "x >= 0",
    }
    assert node_lines("fall", data) == [
        "x' = v",
        "v' = -g",
        "z = x + 1",
        "w: 0 = w**3 + w - x",
        "from the plug-in",
        "inv: x >= 0",
    ]
    assert node_lines("idle", {"invariant": "true"}) == []


def test_edges_are_ordered_by_index_when_every_key_is_one() -> None:
    g = nx.MultiDiGraph()
    g.add_edge("a", "b", key=2)
    g.add_edge("a", "a", key=0)
    g.add_edge("b", "a", key=1)
    assert [k for _, _, k, _ in ordered_edges(g)] == [0, 1, 2]
    named = nx.MultiDiGraph()
    named.add_edge("a", "b", key="second")
    named.add_edge("a", "a", key="first")
    assert [k for _, _, k, _ in ordered_edges(named)] == ["second", "first"]  # graph order


def test_the_graph_drawn_and_the_detail_levels() -> None:
    graph = source_graph(bouncing_ball())
    assert isinstance(graph, nx.MultiDiGraph) and "fall" in graph
    given = nx.MultiDiGraph()
    assert source_graph(given) is given
    with pytest.raises(InvalidOptionError, match=r"expected a HybridAutomaton or a networkx\.MultiDiGraph"):
        source_graph("fall")  # type: ignore[arg-type]
    for level in DETAILS:
        check_detail(level)
    with pytest.raises(InvalidOptionError, match="unknown detail level 'all'"):
        check_detail("all")
