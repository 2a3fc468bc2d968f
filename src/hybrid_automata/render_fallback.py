"""The diagram drawn with matplotlib and networkx, for machines without Graphviz ``dot``.

:func:`draw_matplotlib` lays the locations out on a circle (the initial one on top), draws
every edge to the border of its nodes' text boxes and, at ``"guards"``/``"full"``, lists the
edges' guards and resets in a legend. matplotlib is imported on first use.
"""

from __future__ import annotations

import io
import math
import textwrap
from collections.abc import Callable, Mapping
from typing import Any

import networkx as nx

from .errors import InvalidOptionError
from .render_errors import MissingDependencyError
from .render_labels import (
    Source,
    check_detail,
    edge_display,
    edge_lines,
    node_lines,
    ordered_edges,
    source_graph,
)

__all__ = ["draw_matplotlib"]


def _layout(graph: nx.MultiDiGraph) -> dict[Any, tuple[float, float]]:
    """A deterministic layout: the initial location on top, the others around a circle."""
    nodes = list(graph.nodes)
    initial = [n for n in nodes if graph.nodes[n].get("initial")]
    if initial:
        i = nodes.index(initial[0])
        nodes = nodes[i:] + nodes[:i]
    if len(nodes) == 1:
        return {nodes[0]: (0.0, 0.0)}
    n = len(nodes)
    return {
        node: (math.sin(2 * math.pi * k / n), math.cos(2 * math.pi * k / n)) for k, node in enumerate(nodes)
    }


#: Characters per line of node texts, edge labels and the edge legend of the matplotlib drawing.
_NODE_WIDTH, _EDGE_WIDTH, _LEGEND_WIDTH = 36, 30, 90
#: networkx ``node_size`` (points²) that sets the size of self-loops.
_LOOP_NODE_SIZE = 1500


def _box_halves(renderer: Any, texts: Mapping[Any, Any]) -> dict[Any, tuple[float, float]]:
    """Half width and half height (display pixels) of every node's text box."""
    half: dict[Any, tuple[float, float]] = {}
    for node, text in texts.items():
        text.draw(renderer)  # lays out the box
        patch = text.get_bbox_patch()
        box = (patch if patch is not None else text).get_window_extent(renderer)
        half[node] = (box.width / 2, box.height / 2)
    return half


def _box_margins(
    fig: Any, ax: Any, pos: Mapping[Any, tuple[float, float]], half: Mapping[Any, tuple[float, float]]
) -> Callable[[Any, Any], tuple[int, int]]:
    """``margins(u, v)``: how far (points) the edge u → v must stay from the centres of the
    two nodes so that it starts and ends on the border of their text boxes."""
    to_points = 72.0 / fig.dpi

    def exit_distance(node: Any, dx: float, dy: float) -> float:
        w, h = half.get(node, (0.0, 0.0))
        norm = math.hypot(dx, dy) or 1.0
        ux, uy = abs(dx) / norm, abs(dy) / norm
        return min(w / ux if ux else math.inf, h / uy if uy else math.inf)

    def margins(u: Any, v: Any) -> tuple[int, int]:
        (x0, y0), (x1, y1) = ax.transData.transform(pos[u]), ax.transData.transform(pos[v])
        dx, dy = x1 - x0, y1 - y0
        if u == v or not (dx or dy):
            return 0, 0  # a self-loop: networkx draws it around the node
        return int(exit_distance(u, dx, dy) * to_points) + 2, int(exit_distance(v, dx, dy) * to_points) + 4

    return margins


def _wrap(lines: list[str], width: int) -> list[str]:
    """Every line wrapped at ``width`` characters (continuations indented)."""
    out: list[str] = []
    for line in lines:
        out.extend(textwrap.wrap(line, width, subsequent_indent="  ", break_on_hyphens=False) or [line])
    return out


def draw_matplotlib(source: Source, fmt: str = "png", detail: str = "labels") -> bytes:
    """Draw the diagram with matplotlib and networkx (no Graphviz); return PNG/SVG/PDF bytes.

    A fallback for machines without Graphviz: a circular layout (initial location on top, an
    arrow into it), curved multi-edges and edge labels; ``"full"`` also lists each location's
    flow and invariant below its name. With ``"guards"``/``"full"`` each edge carries its
    number and label, and a legend under the drawing gives every edge's guard (and resets),
    so long expressions never overlap. Long lines are wrapped and no text is clipped.
    """
    check_detail(detail)
    if fmt not in ("png", "svg", "pdf"):
        raise InvalidOptionError(f"matplotlib can draw png, svg or pdf, not {fmt!r}")
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.transforms import offset_copy
    except ImportError as exc:
        raise MissingDependencyError(
            "drawing without Graphviz needs matplotlib (pip install matplotlib); it is not installed"
        ) from exc
    graph = source_graph(source)
    pos = _layout(graph)
    n = max(graph.number_of_nodes(), 1)
    size = 4.0 + 0.8 * n if detail != "full" else 5.0 + 2.0 * n  # room for the text boxes
    fig = Figure(figsize=(size, size))
    ax = fig.add_subplot()
    ax.set_axis_off()
    node_text = {}
    for name, data in graph.nodes(data=True):
        lines = [str(name)]
        if detail == "full":
            lines.extend(node_lines(str(name), data))
        node_text[name] = "\n".join(_wrap(lines, _NODE_WIDTH))
    # Draw the nodes as rounded boxes around their labels; edges stop near the boxes.
    texts = nx.draw_networkx_labels(
        graph,
        pos,
        labels=node_text,
        ax=ax,
        font_size=12 if detail != "full" else 10,
        bbox={"boxstyle": "round,pad=0.6", "facecolor": "white", "edgecolor": "black"},
        clip_on=False,
    )
    for text in texts.values():
        text.set_zorder(3)
    ax.set_xlim(-1.6, 1.6)
    ax.set_ylim(-1.5, 1.8)
    ax.set_aspect("equal")
    style = "arc3,rad=0.18"
    renderer = FigureCanvasAgg(fig).get_renderer()
    half = _box_halves(renderer, texts)
    margins = _box_margins(fig, ax, pos, half)
    loop_tops: dict[Any, float] = {}  # display y of the top of each node's self-loop
    for u, v, key, _ in ordered_edges(graph):
        # One call per edge: each arrow stops at the border of its own nodes' text boxes.
        source_margin, target_margin = margins(u, v)
        drawn = nx.draw_networkx_edges(
            graph,
            pos,
            edgelist=[(u, v, key)],
            ax=ax,
            arrows=True,
            arrowstyle="-|>",
            arrowsize=16,
            node_size=_LOOP_NODE_SIZE if u == v else 0,
            connectionstyle=style,
            min_source_margin=source_margin,
            min_target_margin=target_margin,
        )
        for patch in drawn if isinstance(drawn, list) else [drawn]:
            patch.set_clip_on(False)  # a self-loop may leave the axes: keep all of it
            if u == v:
                top = patch.get_window_extent(renderer).y1
                loop_tops[u] = max(top, loop_tops.get(u, top))
    edge_labels = {}
    legend: list[str] = []
    for number, (u, v, key, data) in enumerate(ordered_edges(graph), start=1):
        lines = edge_lines(data, detail)
        display = edge_display(data)
        if detail == "labels":
            if lines:
                edge_labels[(u, v, key)] = "\n".join(_wrap(lines, _EDGE_WIDTH))
            continue
        edge_labels[(u, v, key)] = f"({number}) {display}".rstrip()
        details = lines[1:] if display else lines
        entry = f"({number}) {u} → {v}" + (f" {display}" if display else "") + (
            ": " + "; ".join(details) if details else "")
        legend.extend(textwrap.wrap(entry, _LEGEND_WIDTH, subsequent_indent="      ") or [entry])
    for (u, v, key), text in list(edge_labels.items()):
        if u == v and u in loop_tops:  # networkx puts self-loop labels on the node: put it on the loop
            del edge_labels[(u, v, key)]
            top = ax.transData.inverted().transform((0.0, loop_tops[u]))[1]
            ax.annotate(text, xy=(pos[u][0], top), xytext=(0, 3), textcoords="offset points",
                        ha="center", va="bottom", fontsize=11 if detail == "labels" else 10,
                        annotation_clip=False, clip_on=False)
    if edge_labels:
        nx.draw_networkx_edge_labels(
            graph,
            pos,
            edge_labels=edge_labels,
            ax=ax,
            font_size=11 if detail == "labels" else 10,
            rotate=False,
            connectionstyle=style,
            label_pos=0.4,  # off the middle: labels of opposite edges do not meet
            bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": "none"},
            clip_on=False,
        )
    if legend:
        ax.text(0.0, -0.02, "\n".join(legend), transform=ax.transAxes, va="top", ha="left",
                fontsize=10, family="monospace", clip_on=False)
    to_points = 72.0 / fig.dpi
    for name, data in graph.nodes(data=True):
        if data.get("initial"):
            # An arrow from a dot into the box: from above, or from the left under a self-loop.
            hw, hh = (h * to_points for h in half.get(name, (20.0, 10.0)))
            start = (-(hw + 36.0), 0.0) if name in loop_tops else (0.0, hh + 36.0)
            ax.annotate("", xy=pos[name], xytext=start, textcoords="offset points",
                        arrowprops={"arrowstyle": "-|>", "color": "black", "shrinkA": 0,
                                    "shrinkB": (hw if name in loop_tops else hh) + 2},
                        annotation_clip=False, clip_on=False)
            ax.plot([pos[name][0]], [pos[name][1]], marker="o", color="black", markersize=4,
                    transform=offset_copy(ax.transData, fig, x=start[0], y=start[1], units="points"))
    title = str(graph.graph.get("name") or "")
    if title:
        ax.set_title(title)
    buf = io.BytesIO()
    metadata: dict[str, Any] = {"svg": {"Date": None}, "pdf": {"CreationDate": None}, "png": {}}[fmt]
    fig.savefig(buf, format=fmt, metadata=metadata, bbox_inches="tight")
    return buf.getvalue()
