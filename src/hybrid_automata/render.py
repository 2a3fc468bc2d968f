"""Diagrams of hybrid automata: graph → pydot → DOT text → Graphviz ``dot`` → SVG/PNG/PDF.

The pipeline is ``automaton`` → :func:`hybrid_automata.graph.to_networkx` → :func:`to_pydot`
→ :func:`to_dot` → :func:`run_dot`. pydot and matplotlib are imported inside the functions
that need them, so the framework imports and simulates without either.

Detail levels (``detail``):

``"labels"``
    location names on the nodes, label display texts on the edges (the paper's figures);
``"guards"``
    as ``"labels"``, plus each edge's guard in brackets;
``"full"``
    as ``"guards"``, plus each edge's resets (``v := -e*v``) and non-zero priority, and on
    each node its flow (``x' = v``), algebraic variables and invariant (``inv: x >= 0``).

Conventions: the initial location gets an arrow from a point node; nodes are ellipses in
``"labels"``/``"guards"`` and rounded boxes with an HTML-like table in ``"full"``. Every name
and expression is quoted (DOT strings) or entity-escaped (HTML-like labels), so quotes,
backslashes, ``< > & % { }`` and Greek letters are drawn literally. The DOT text is
deterministic: nodes in declaration order, edges by index, attributes in a fixed order, no
timestamps or memory addresses.

When Graphviz ``dot`` is not on ``PATH``, :func:`render` draws PNG/SVG/PDF with matplotlib
(:func:`draw_matplotlib`) and reports a one-line notice; when ``dot`` fails it raises
:class:`GraphvizError` carrying dot's own stderr.
"""

from __future__ import annotations

import io
import math
import os
import shutil
import subprocess
import sys
import textwrap
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias

import networkx as nx

from .errors import HybridAutomatonError, InvalidOptionError, known_list
from .graph import to_networkx
from .io import atomic_write_bytes
from .model import HybridAutomaton

if TYPE_CHECKING:  # pragma: no cover
    import pydot

__all__ = [
    "DETAILS",
    "FORMATS",
    "GraphvizError",
    "MissingDependencyError",
    "dot_executable",
    "draw_matplotlib",
    "format_for_path",
    "render",
    "run_dot",
    "to_dot",
    "to_pydot",
    "write_diagram",
]

#: Detail levels, from the least to the most detailed.
DETAILS: tuple[str, ...] = ("labels", "guards", "full")
#: Output formats (``dot`` is the DOT source itself).
FORMATS: tuple[str, ...] = ("dot", "svg", "png", "pdf")

#: What the renderers accept: an automaton, or a graph made by :func:`to_networkx` (or alike).
Source: TypeAlias = HybridAutomaton | nx.MultiDiGraph


class GraphvizError(HybridAutomatonError):
    """Graphviz ``dot`` failed; ``stderr`` holds its own error output."""

    def __init__(self, message: str, stderr: str = "", returncode: int | None = None) -> None:
        self.stderr = stderr
        self.returncode = returncode
        detail = stderr.strip()
        super().__init__(f"{message}\n{detail}" if detail else message)


class MissingDependencyError(HybridAutomatonError):
    """An optional dependency of the diagram pipeline (pydot, matplotlib) is not installed."""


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


def _check_detail(detail: str) -> None:
    if detail not in DETAILS:
        raise InvalidOptionError(f"unknown detail level {detail!r}; known levels: {', '.join(DETAILS)}")


def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        raise InvalidOptionError(f"unknown diagram format {fmt!r}; known formats: {known_list(FORMATS)}")


def _graph(source: Source) -> nx.MultiDiGraph:
    if isinstance(source, HybridAutomaton):
        return to_networkx(source)
    if isinstance(source, nx.MultiDiGraph):
        return source
    raise InvalidOptionError(
        f"cannot draw a {type(source).__name__}; expected a HybridAutomaton or a networkx.MultiDiGraph"
    )


def _import_pydot() -> Any:
    try:
        import pydot
    except ImportError as exc:
        raise MissingDependencyError(
            "drawing diagrams needs pydot (pip install pydot); it is not installed"
        ) from exc
    return pydot


# -- label texts (shared by the DOT and matplotlib renderers) --------------------------------


def _mapping(value: Any) -> Mapping[str, str]:
    return value if isinstance(value, Mapping) else {}


def _edges(graph: nx.MultiDiGraph) -> list[tuple[Any, Any, Any, dict[str, Any]]]:
    """Edges by key when every key is an integer (automaton edge index), else graph order."""
    edges = list(graph.edges(keys=True, data=True))
    if all(isinstance(k, int) and not isinstance(k, bool) for _, _, k, _ in edges):
        edges.sort(key=lambda e: e[2])
    return edges


def _edge_display(data: Mapping[str, Any]) -> str:
    display = data.get("display")
    if display is None:
        label = data.get("label")
        display = "" if label is None else label
    return str(display)


def _edge_lines(data: Mapping[str, Any], detail: str) -> list[str]:
    """The lines drawn beside an edge: label, ``[guard]``, resets, priority."""
    lines = []
    display = _edge_display(data)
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


def _node_lines(name: str, data: Mapping[str, Any]) -> list[str]:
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


# -- DOT ------------------------------------------------------------------------------------


def _node_attributes(name: str, data: Mapping[str, Any], detail: str) -> dict[str, str]:
    name = str(data.get("display") or name)  # networks: node ids are instance.location
    if detail != "full":
        return {"label": _quote(name), "shape": "ellipse"}
    rows = [f"<TR><TD><B>{_html(name)}</B></TD></TR>"]
    description = str(data.get("description") or "")
    if description:
        rows.append(f"<TR><TD><I>{_html(description)}</I></TD></TR>")
    body = _node_lines(name, data)
    if body:
        rows.append("<HR/>")
        rows.extend(f'<TR><TD ALIGN="LEFT">{_html(line)}</TD></TR>' for line in body)
    table = '<TABLE BORDER="0" CELLBORDER="0" CELLSPACING="0" CELLPADDING="2">' + "".join(rows) + "</TABLE>"
    return {"label": f"<{table}>", "shape": "box", "style": "rounded"}


def _edge_attributes(data: Mapping[str, Any], detail: str) -> dict[str, str]:
    lines = _edge_lines(data, detail)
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
        What to draw (see the module docstring).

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
    _check_detail(detail)
    pydot = _import_pydot()
    graph = _graph(source)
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
    for u, v, _key, data in _edges(graph):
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


# -- Graphviz -------------------------------------------------------------------------------


def dot_executable() -> str | None:
    """The path of Graphviz ``dot`` on ``PATH``, or ``None`` when it is not installed."""
    return shutil.which("dot")


def run_dot(dot_text: str, fmt: str, executable: str | None = None) -> bytes:
    """Lay out and render ``dot_text`` with Graphviz ``dot -T<fmt>``; return the output bytes.

    Raises
    ------
    GraphvizError
        If ``dot`` is not installed, cannot be run, or exits with an error (the message
        carries dot's stderr; so does the ``stderr`` attribute).
    """
    _check_format(fmt)
    exe = executable or dot_executable()
    if exe is None:
        raise GraphvizError("Graphviz 'dot' is not installed (not found on PATH)")
    try:
        proc = subprocess.run(
            [exe, f"-T{fmt}"], input=dot_text.encode("utf-8"), capture_output=True, check=False
        )
    except OSError as exc:
        raise GraphvizError(f"could not run Graphviz {exe!r}: {exc}") from exc
    stderr = proc.stderr.decode("utf-8", errors="replace")
    if proc.returncode != 0:
        raise GraphvizError(
            f"Graphviz 'dot -T{fmt}' failed with exit code {proc.returncode}:", stderr, proc.returncode
        )
    if not proc.stdout:
        raise GraphvizError(f"Graphviz 'dot -T{fmt}' produced no output:", stderr, proc.returncode)
    return bytes(proc.stdout)


# -- matplotlib fallback --------------------------------------------------------------------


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
    _check_detail(detail)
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
    graph = _graph(source)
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
            lines.extend(_node_lines(str(name), data))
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
    for u, v, key, _ in _edges(graph):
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
    for number, (u, v, key, data) in enumerate(_edges(graph), start=1):
        lines = _edge_lines(data, detail)
        display = _edge_display(data)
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


# -- front ends -----------------------------------------------------------------------------


def _notice(message: str) -> None:
    print(message, file=sys.stderr)


def render(
    source: Source,
    fmt: str = "svg",
    detail: str = "labels",
    *,
    fallback: bool = True,
    notify: Callable[[str], None] | None = None,
) -> bytes:
    """The diagram as bytes in ``fmt`` (``dot``, ``svg``, ``png`` or ``pdf``).

    ``dot`` is the DOT text (UTF-8). Other formats run Graphviz ``dot``; when it is not on
    ``PATH`` and ``fallback`` is true, matplotlib draws the picture instead and ``notify``
    (default: print to stderr) receives a one-line notice.

    Raises
    ------
    GraphvizError
        If ``dot`` fails (with its stderr), or is missing and ``fallback`` is false.
    InvalidOptionError
        For an unknown format or detail level.
    """
    _check_format(fmt)
    _check_detail(detail)
    graph = _graph(source)
    text = to_dot(graph, detail)
    if fmt == "dot":
        return text.encode("utf-8")
    exe = dot_executable()
    if exe is None and fallback:
        (notify or _notice)(
            f"hybrid: notice: Graphviz 'dot' not found on PATH; drawing the {fmt.upper()} with matplotlib "
            "instead (install Graphviz for the proper layout)"
        )
        return draw_matplotlib(graph, fmt, detail)
    return run_dot(text, fmt, exe)


def format_for_path(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """The output format: ``fmt`` when given, else the extension of ``path`` (``-``: dot).

    Raises
    ------
    InvalidOptionError
        If the format is unknown or cannot be told from the extension.
    """
    if fmt is not None:
        _check_format(fmt)
        return fmt
    if str(path) == "-":
        return "dot"
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix == "gv":
        return "dot"
    if suffix not in FORMATS:
        raise InvalidOptionError(
            f"cannot tell the diagram format of {str(path)!r} from its extension; use one of "
            f"{', '.join('.' + f for f in FORMATS)} or --format {{{','.join(FORMATS)}}}"
        )
    return suffix


def write_diagram(
    source: Source,
    path: str | os.PathLike[str],
    fmt: str | None = None,
    detail: str = "labels",
    *,
    fallback: bool = True,
    notify: Callable[[str], None] | None = None,
) -> str:
    """Render the diagram and write it to ``path`` atomically; return the format used.

    The format follows ``fmt`` or the extension of ``path`` (:func:`format_for_path`).
    Nothing is written when rendering fails.
    """
    chosen = format_for_path(path, fmt)
    data = render(source, chosen, detail, fallback=fallback, notify=notify)
    atomic_write_bytes(path, data)
    return chosen
