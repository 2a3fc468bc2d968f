"""The diagram as DOT: a :class:`pydot.Dot` graph (:func:`to_pydot`) and its text (:func:`to_dot`).

Conventions: the initial location gets an arrow from a point node; nodes are ellipses in
``"labels"``/``"guards"`` and rounded boxes with an HTML-like table in ``"full"``. Every name
and expression is quoted (DOT strings) or entity-escaped (HTML-like labels), so quotes,
backslashes, ``< > & % { }`` and Greek letters are drawn literally. The DOT text is
deterministic: nodes in declaration order, edges by index, attributes in a fixed order, no
timestamps or memory addresses. pydot is imported on first use.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import networkx as nx

from .render_errors import MissingDependencyError
from .render_labels import Source, check_detail, edge_lines, node_lines, ordered_edges, source_graph

if TYPE_CHECKING:  # pragma: no cover
    import pydot

__all__ = ["to_dot", "to_pydot"]


# -- escaping -------------------------------------------------------------------------------


def _quote(text: str) -> str:
    """``text`` as a DOT double-quoted string whose escString rendering is ``text`` itself."""
    escaped = (
        text.replace("\\", "\\\\").replace('"', '\\"').replace("\r\n", "\n").replace("\r", "\n")
    )
    return '"' + escaped.replace("\n", "\\n") + '"'


def _html(text: str) -> str:
    """``text`` escaped for the inside of a Graphviz HTML-like label (one line)."""
    out = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")
    return out.replace("\r\n", " ").replace("\n", " ").replace("\r", " ")


def _import_pydot() -> Any:
    try:
        import pydot
    except ImportError as exc:
        raise MissingDependencyError(
            "drawing diagrams needs pydot (pip install pydot); it is not installed"
        ) from exc
    return pydot


# -- DOT ------------------------------------------------------------------------------------


def _node_attributes(name: str, data: Mapping[str, Any], detail: str) -> dict[str, str]:
    name = str(data.get("display") or name)  # networks: node ids are instance.location
    if detail != "full":
        return {"label": _quote(name), "shape": "ellipse"}
    rows = [f"<TR><TD><B>{_html(name)}</B></TD></TR>"]
    description = str(data.get("description") or "")
    if description:
        rows.append(f"<TR><TD><I>{_html(description)}</I></TD></TR>")
    body = node_lines(name, data)
    if body:
        rows.append("<HR/>")
        rows.extend(f'<TR><TD ALIGN="LEFT">{_html(line)}</TD></TR>' for line in body)
    table = '<TABLE BORDER="0" CELLBORDER="0" CELLSPACING="0" CELLPADDING="2">' + "".join(rows) + "</TABLE>"
    return {"label": f"<{table}>", "shape": "box", "style": "rounded"}


def _edge_attributes(data: Mapping[str, Any], detail: str) -> dict[str, str]:
    lines = edge_lines(data, detail)
    if not lines:
        return {}
    if detail == "labels":
        return {"label": _quote("\n".join(lines))}
    return {"label": "<" + "<BR/>".join(_html(line) for line in lines) + ">"}


def _initial_node_id(graph: nx.MultiDiGraph) -> str:
    taken = {str(n) for n in graph.nodes}
    name = "_initial"
    while name in taken:
        name = "_" + name
    return name


def to_pydot(source: Source, detail: str = "labels") -> pydot.Dot:
    """The automaton (or its graph) as a :class:`pydot.Dot` digraph.

    Parameters
    ----------
    source : HybridAutomaton or networkx.MultiDiGraph
        An automaton, or a graph with the attributes of
        :func:`~hybrid_automata.graph.to_networkx` (missing attributes are left out).
    detail : {"labels", "guards", "full"}
        What to draw (see :mod:`hybrid_automata.render`).

    Returns
    -------
    pydot.Dot
        Every identifier and label already quoted or escaped; the initial location (nodes
        with ``initial=True``) gets an arrow from the point node ``_initial``.

    Examples
    --------
    >>> from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
    >>> m = HybridAutomaton(
    ...     name="m", variables=("x",), locations=(location_from_text("q0", {"x": "1"}),),
    ...     edges=(edge_from_text("q0", "q0", "β", "x >= 1", {"x": "0"}),),
    ...     initial_location="q0", initial_state={"x": 0.0}, labels=("β",))
    >>> graph = to_pydot(m)
    >>> graph.get_node('"q0"')[0].get("label"), graph.get_edges()[1].get("label")
    ('"q0"', '"β"')
    """
    check_detail(detail)
    pydot = _import_pydot()
    graph = source_graph(source)
    dot = pydot.Dot(graph_name=_quote(str(graph.graph.get("name") or "automaton")), graph_type="digraph")
    dot.set_graph_defaults(charset="UTF-8", nodesep="0.5", ranksep="0.6")
    dot.set_node_defaults(fontsize="14")
    dot.set_edge_defaults(fontsize="14", arrowsize="0.8")
    initial = [n for n, d in graph.nodes(data=True) if d.get("initial")]
    start = _quote(_initial_node_id(graph))
    if initial:
        dot.add_node(pydot.Node(start, label=_quote(""), shape="point", width="0.08"))
    clusters: dict[str, Any] = {}  # networks: one cluster per instance (node attribute "cluster")
    for name, data in graph.nodes(data=True):
        node = pydot.Node(_quote(str(name)), **_node_attributes(str(name), data, detail))
        if data.get("cluster") is None:
            dot.add_node(node)
            continue
        cluster = clusters.get(data["cluster"])
        if cluster is None:
            cluster = pydot.Cluster(str(len(clusters)),  # pydot names it cluster_<n>
                                    label=_quote(str(data.get("cluster_label") or data["cluster"])))
            clusters[data["cluster"]] = cluster
            dot.add_subgraph(cluster)
        cluster.add_node(node)
    for name in initial:
        dot.add_edge(pydot.Edge(start, _quote(str(name))))
    for u, v, _key, data in ordered_edges(graph):
        dot.add_edge(pydot.Edge(_quote(str(u)), _quote(str(v)), **_edge_attributes(data, detail)))
    return dot


def to_dot(source: Source, detail: str = "labels") -> str:
    """DOT source text of the diagram; byte-identical for the same automaton.

    Examples
    --------
    >>> from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
    >>> m = HybridAutomaton(
    ...     name="m", variables=("x",), locations=(location_from_text("q0", {"x": "1"}),),
    ...     edges=(edge_from_text("q0", "q0", "β", "x >= 1", {"x": "0"}),),
    ...     initial_location="q0", initial_state={"x": 0.0}, labels=("β",))
    >>> print(to_dot(m), end="")
    digraph "m" {
    graph [charset="UTF-8", nodesep=0.5, ranksep=0.6];
    node [fontsize=14];
    edge [fontsize=14, arrowsize=0.8];
    "_initial" [label="", shape=point, width=0.08];
    "q0" [label="q0", shape=ellipse];
    "_initial" -> "q0";
    "q0" -> "q0" [label="β"];
    }
    """
    text = str(to_pydot(source, detail).to_string())
    return text if text.endswith("\n") else text + "\n"
