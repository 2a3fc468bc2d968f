"""A hybrid automaton as a plain :class:`networkx.MultiDiGraph` (no rendering).

This is the intermediate graph of the diagram pipeline (model → graph → pydot → Graphviz,
see :mod:`hybrid_automata.render`); it is also useful on its own, e.g. for reachability
questions about the discrete structure.

Nodes are location names, in declaration order, with attributes

``flow``
    ``{variable: expression text}`` (``{"*": description}`` for a plug-in flow),
``invariant``
    the invariant as text in the expression language (``"true"`` when there is none),
``algebraic``
    ``{name: expression text}`` of the explicit algebraic variables, then
    ``{name: "0 = residual"}`` of the implicit ones (``{"*": description}`` for plug-ins),
``initial``
    whether the location is the initial location,
``description``
    the location's description (may be empty).

Edges are keyed by their index in :attr:`HybridAutomaton.edges` and carry ``label`` (the
label name, or ``None``), ``display`` (the text to draw for the label, see below), ``guard``
(text, ``"true"`` when unguarded), ``reset`` (``{variable: expression text}``, or
``{"*": description}`` for a plug-in reset) and ``priority``.

Label display names: an automaton may carry ``metadata["label_display"]``, a mapping from
label name to the text to draw (e.g. ``{"beta": "β"}``); labels that are already Greek
identifiers (``β`` is a valid name) are drawn as they are.

The graph attributes are ``name``, ``description``, ``initial_location``, ``variables``
(tuple) and ``labels`` (tuple).
"""

from __future__ import annotations

from collections.abc import Mapping

import networkx as nx

from .errors import InvalidOptionError, UnknownLabelError, known_list
from .expressions import condition_text
from .model import CallableAlgebraic, HybridAutomaton, Location

__all__ = ["LABEL_DISPLAY_KEY", "label_display", "to_networkx"]

#: The :attr:`HybridAutomaton.metadata` key of the optional label display map.
LABEL_DISPLAY_KEY = "label_display"


def label_display(automaton: HybridAutomaton) -> dict[str, str]:
    """The display text of every label of ``automaton``: ``{label: text}``.

    Labels missing from ``metadata["label_display"]`` are displayed by their own name.

    Raises
    ------
    InvalidOptionError
        If the display map is not a mapping of strings to strings.
    UnknownLabelError
        If the display map names a label the automaton does not have.

    Examples
    --------
    >>> from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
    >>> m = HybridAutomaton(
    ...     name="m", variables=("x",), locations=(location_from_text("q0", {"x": "1"}),),
    ...     edges=(edge_from_text("q0", "q0", "beta", "x >= 1", {"x": "0"}),),
    ...     initial_location="q0", initial_state={"x": 0.0}, labels=("beta", "α"),
    ...     metadata={"label_display": {"beta": "β"}})
    >>> label_display(m)
    {'beta': 'β', 'α': 'α'}
    """
    raw = automaton.metadata.get(LABEL_DISPLAY_KEY, {})
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise InvalidOptionError(
            f"metadata {LABEL_DISPLAY_KEY!r} must map label names to display texts, "
            f"got {type(raw).__name__}"
        )
    for key, text in raw.items():
        if not isinstance(key, str) or not isinstance(text, str):
            raise InvalidOptionError(
                f"metadata {LABEL_DISPLAY_KEY!r}: entry {key!r}: {text!r} must map a label name "
                "to a display text (both strings)"
            )
        if key not in automaton.labels:
            raise UnknownLabelError(
                f"metadata {LABEL_DISPLAY_KEY!r} names unknown label {key!r}; "
                f"known labels: {known_list(automaton.labels)}"
            )
    return {label: str(raw.get(label, label)) for label in automaton.labels}


def _algebraic_text(location: Location) -> dict[str, str]:
    out: dict[str, str]
    if isinstance(location.algebraic, CallableAlgebraic):
        out = {"*": location.algebraic.description}
    else:
        out = {z: e.text for z, e in location.algebraic.items()}
    if location.implicit is not None:
        for z, r in zip(location.implicit.unknowns, location.implicit.residuals, strict=True):
            out[z] = f"0 = {r.text}"
    return out


def to_networkx(automaton: HybridAutomaton) -> nx.MultiDiGraph:
    """The discrete structure of ``automaton`` with its activities, as a multigraph.

    Parameters
    ----------
    automaton : HybridAutomaton
        A validated automaton.

    Returns
    -------
    networkx.MultiDiGraph
        One node per location (declaration order), one edge per automaton edge, keyed by
        its index in ``automaton.edges``; the attributes are described in the module
        docstring. The graph shares no mutable state with the automaton.

    Examples
    --------
    >>> from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
    >>> ball = HybridAutomaton(
    ...     name="ball", variables=("x", "v"),
    ...     locations=(location_from_text("fall", {"x": "v", "v": "-g"}, "x >= 0"),),
    ...     edges=(edge_from_text("fall", "fall", "bounce", "x <= 0 and v < 0", {"v": "-e*v"}),),
    ...     initial_location="fall", initial_state={"x": 1.0, "v": 0.0},
    ...     labels=("bounce",), parameters={"g": 9.81, "e": 0.8})
    >>> g = to_networkx(ball)
    >>> list(g.nodes)
    ['fall']
    >>> g.nodes["fall"]["flow"], g.nodes["fall"]["invariant"], g.nodes["fall"]["initial"]
    ({'x': 'v', 'v': '-g'}, 'x >= 0', True)
    >>> g.edges["fall", "fall", 0]["guard"], g.edges["fall", "fall", 0]["reset"]
    ('x <= 0 and v < 0', {'v': '-e*v'})
    """
    display = label_display(automaton)
    graph = nx.MultiDiGraph(
        name=automaton.name,
        description=automaton.description,
        initial_location=automaton.initial_location,
        variables=tuple(automaton.variables),
        labels=tuple(automaton.labels),
    )
    for loc in automaton.locations:
        graph.add_node(
            loc.name,
            flow=loc.flow_text(),
            invariant=condition_text(loc.invariant),
            algebraic=_algebraic_text(loc),
            initial=loc.name == automaton.initial_location,
            description=loc.description,
        )
    for index, edge in enumerate(automaton.edges):
        graph.add_edge(
            edge.source,
            edge.target,
            key=index,
            label=edge.label,
            display=display[edge.label] if edge.label is not None else "",
            guard=edge.guard_text(),
            reset=edge.reset_text(),
            priority=edge.priority,
        )
    return graph
