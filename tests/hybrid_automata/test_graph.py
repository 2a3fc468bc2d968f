"""to_networkx: nodes, edges and attributes of the intermediate diagram graph."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from hybrid_automata.errors import InvalidOptionError, UnknownLabelError
from hybrid_automata.expressions import parse_expression
from hybrid_automata.graph import label_display, to_networkx
from hybrid_automata.model import (
    CallableFlow,
    CallableReset,
    Edge,
    HybridAutomaton,
    ImplicitAlgebraic,
    Location,
    edge_from_text,
    location_from_text,
)
from tests.hybrid_automata.examples import bouncing_ball, water_tanks


def test_bouncing_ball_graph() -> None:
    g = to_networkx(bouncing_ball())
    assert isinstance(g, nx.MultiDiGraph)
    assert list(g.nodes) == ["fall"]
    assert g.nodes["fall"] == {
        "flow": {"x": "v", "v": "-g"},
        "invariant": "x >= 0",
        "algebraic": {},
        "initial": True,
        "description": "",
    }
    assert list(g.edges(keys=True)) == [("fall", "fall", 0)]
    assert g.edges["fall", "fall", 0] == {
        "label": "bounce",
        "display": "bounce",
        "guard": "x <= 0 and v < 0",
        "reset": {"v": "-e*v"},
        "priority": 0,
    }
    assert g.graph == {
        "name": "bouncing_ball",
        "description": "",
        "initial_location": "fall",
        "variables": ("x", "v"),
        "labels": ("bounce",),
    }


def test_edges_are_keyed_by_index_and_only_the_initial_location_is_initial() -> None:
    g = to_networkx(water_tanks())
    assert list(g.nodes) == ["q1", "q2"]
    assert [g.nodes[n]["initial"] for n in g.nodes] == [True, False]
    assert sorted(g.edges(keys=True)) == [("q1", "q2", 0), ("q2", "q1", 1)]
    assert g.edges["q2", "q1", 1]["guard"] == "x1 <= 0"
    assert g.edges["q2", "q1", 1]["reset"] == {}
    assert g.nodes["q2"]["flow"] == {"x1": "-v1", "x2": "w - v2"}


def _two_states(**kwargs: object) -> HybridAutomaton:
    fields: dict[str, object] = {
        "name": "two",
        "variables": ("x",),
        "locations": (
            location_from_text("a", {"x": "1"}, "x <= 1"),
            location_from_text("b", {"x": "-1"}, "x >= 0"),
        ),
        "edges": (
            edge_from_text("a", "b", "beta", "x >= 1", priority=2),
            edge_from_text("a", "b", "α", "x >= 2"),
            edge_from_text("b", "a", None, "x <= 0", {"x": "0"}),
        ),
        "initial_location": "b",
        "initial_state": {"x": 0.5},
        "labels": ("beta", "α"),
    }
    fields.update(kwargs)
    return HybridAutomaton(**fields)  # type: ignore[arg-type]


def test_parallel_edges_are_kept_apart_with_their_priority() -> None:
    g = to_networkx(_two_states())
    assert g.number_of_edges("a", "b") == 2
    assert g.edges["a", "b", 0]["priority"] == 2
    assert g.edges["a", "b", 1]["guard"] == "x >= 2"
    assert g.edges["b", "a", 2]["label"] is None
    assert g.edges["b", "a", 2]["display"] == ""
    assert g.nodes["b"]["initial"] and not g.nodes["a"]["initial"]


def test_label_display_map_and_greek_identifiers() -> None:
    m = _two_states(metadata={"label_display": {"beta": "β"}})
    assert label_display(m) == {"beta": "β", "α": "α"}
    g = to_networkx(m)
    assert g.edges["a", "b", 0]["label"] == "beta"
    assert g.edges["a", "b", 0]["display"] == "β"
    assert g.edges["a", "b", 1]["display"] == "α"
    # Without a display map every label is drawn as it is.
    assert to_networkx(_two_states()).edges["a", "b", 0]["display"] == "beta"


def test_label_display_names_an_unknown_label() -> None:
    m = _two_states(metadata={"label_display": {"gamma": "γ"}})
    with pytest.raises(UnknownLabelError, match=r"'gamma'.*known labels: beta, α"):
        to_networkx(m)


@pytest.mark.parametrize("bad", [["beta"], {"beta": 3}])
def test_label_display_must_map_strings_to_strings(bad: object) -> None:
    with pytest.raises(InvalidOptionError, match="label_display"):
        to_networkx(_two_states(metadata={"label_display": bad}))


def test_plug_in_flows_resets_and_algebraic_variables_are_described() -> None:
    flow = CallableFlow(lambda t, y: np.zeros_like(y), description="Ψs = −Ns⁻¹ Np Ψp")
    reset = CallableReset(lambda t, y: y, description="quintic keep-position")
    m = HybridAutomaton(
        name="plug",
        variables=("x",),
        locations=(
            Location("q0", flow, algebraic={"z": parse_expression("2*x")}),
            Location(
                "q1",
                {"x": parse_expression("u")},
                implicit=ImplicitAlgebraic(("u",), (parse_expression("u**3 + u - x"),), (0.0,)),
                description="type 1",
            ),
        ),
        edges=(Edge("q0", "q1", reset=reset),),
        initial_location="q0",
        initial_state={"x": 0.0},
    )
    g = to_networkx(m)
    assert g.nodes["q0"]["flow"] == {"*": "Ψs = −Ns⁻¹ Np Ψp"}
    assert g.nodes["q0"]["algebraic"] == {"z": "2*x"}
    assert g.nodes["q0"]["invariant"] == "true"
    assert g.nodes["q1"]["algebraic"] == {"u": "0 = u**3 + u - x"}
    assert g.nodes["q1"]["description"] == "type 1"
    assert g.edges["q0", "q1", 0]["reset"] == {"*": "quintic keep-position"}
    assert g.edges["q0", "q1", 0]["guard"] == "true"


def test_graph_is_a_copy() -> None:
    m = bouncing_ball()
    g = to_networkx(m)
    g.nodes["fall"]["flow"]["x"] = "changed"
    assert to_networkx(m).nodes["fall"]["flow"]["x"] == "v"


def test_docstring_examples() -> None:
    import doctest

    import hybrid_automata.graph

    assert doctest.testmod(hybrid_automata.graph).failed == 0
