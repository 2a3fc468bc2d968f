"""Networks: renaming, synchronisation, shared variables, the on-the-fly product, flatten."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid_automata.errors import ModelError
from hybrid_automata.network import (
    Component,
    ComponentEdge,
    ComponentLocation,
    Instance,
    Network,
    ProductAutomaton,
    flatten,
    instantiate,
    simulate_network,
)
from hybrid_automata.network.diagram import network_graph
from hybrid_automata.network.templates import rename_text
from hybrid_automata.render import to_dot
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec

DATA = Path(__file__).parent / "data"
TICK = DATA / "tick_network.yaml"
OPTS = {"rtol": 1e-10, "atol": 1e-12}


def test_rename_text_renames_names_only_and_substitutes_numbers() -> None:
    assert rename_text("sin(x) + x*k", {"x": "y", "k": "2.5", "sin": "cos"}) == "sin(y) + y * 2.5"
    assert rename_text("x <= 0 and v < 0", {"v": "w"}) == "x <= 0 and w < 0"


def ticker(period: float | None = None) -> Component:
    return Component(
        "ticker",
        ("c",),
        (ComponentLocation("run", {"c": "1"}, "c <= P"),),
        (ComponentEdge("run", "run", "tick", "c >= P", {"c": "0"}),),
        ("tick",),
        {"P": period},
    )


def test_per_instance_constants_and_local_names() -> None:
    a = instantiate(Instance("a", ticker(), {"c": "ca", "tick": "tick"}, {"P": 1.0}))
    b = instantiate(Instance("b", ticker(2.0)))  # nothing bound: local names, default constant
    assert a.locations["run"].invariant == "ca <= 1.0" and a.labels == ("tick",)
    assert b.variables == ("b_c",) and b.labels == ("b_tick",)
    assert b.edges[0].guard == "b_c >= 2.0"
    with pytest.raises(ModelError, match="parameter 'P' of component 'ticker' has no value"):
        instantiate(Instance("c", ticker()))
    with pytest.raises(ModelError, match="binds unknown name 'q'"):
        instantiate(Instance("d", ticker(1.0), {"q": "x"}))


def test_tick_network_reproduces_the_closed_form() -> None:
    spec = load_spec(TICK)
    assert spec.network is not None
    product = ProductAutomaton(spec.network)
    traj = simulate_network(product, spec.options)
    ticks = [j for j in traj.jumps if j.label == "tick"]
    tocks = [j for j in traj.jumps if j.label == "other_tock"]
    assert [j.t for j in ticks] == pytest.approx([1.0, 2.0, 3.0], abs=1e-9)
    assert [j.t for j in tocks] == pytest.approx([1.5, 3.0], abs=1e-9)
    # h' = -k h between ticks (k = 0.25, the tank's per-instance constant), h += n (before the jump).
    h = 1.0
    for n, j in enumerate(ticks, start=1):
        h = h * math.exp(-0.25) + (n - 1)
        assert j.state_after["h"] == pytest.approx(h, rel=1e-8)
        assert j.state_after["n"] == n and j.state_after["c"] == 0.0
    assert [j.target for j in ticks] == ["high", "low", "high"]


def test_product_is_built_on_demand() -> None:
    spec = load_spec(TICK)
    assert spec.network is not None
    net = Network(
        spec.network.name,
        spec.network.components,
        spec.network.variables,
        spec.network.parameters,
        {"tank": "low"},
        spec.network.initial_state,
    )
    product = ProductAutomaton(net)
    assert net._locations == {}  # nothing composed before the run
    traj = simulate_network(product, t_end=0.5)
    assert traj.jumps == []
    # the initial location, and the target of its edge (whose invariant the simulator checks)
    assert {loc.name for loc in net._locations.values()} == {"low", "high"}


def test_flatten_gives_the_same_trajectory() -> None:
    spec = load_spec(TICK)
    assert spec.network is not None
    on_the_fly = simulate_network(ProductAutomaton(spec.network), spec.options)
    flat = flatten(spec.network)
    assert [loc.name for loc in flat.locations] == ["low", "high"]
    flat_run = simulate(flat, spec.options)
    assert len(flat_run.jumps) == len(on_the_fly.jumps) == 5
    for a, b in zip(flat_run.jumps, on_the_fly.jumps, strict=True):
        assert (a.t, a.source, a.target, a.label) == (b.t, b.source, b.target, b.label)
        assert a.state_after == b.state_after


def test_a_label_blocks_when_one_partner_cannot_take_it() -> None:
    door = Component(
        "door",
        ("x",),
        (ComponentLocation("open", {"x": "1"}), ComponentLocation("shut", {})),
        (ComponentEdge("open", "shut", "close", "x >= 1"),),
        ("close",),
    )
    lock = Component(
        "lock",
        ("y",),
        (ComponentLocation("free", {"y": "0"}), ComponentLocation("held", {})),
        (ComponentEdge("held", "free", "close"),),
        ("close",),
    )
    net = Network(
        "n",
        (
            instantiate(Instance("d", door, {"close": "close"})),
            instantiate(Instance("l", lock, {"close": "close"})),
        ),
        ("d_x", "l_y"),
        {},
        {"d": "open", "l": "free"},
        {"d_x": 0.0, "l_y": 0.0},
    )
    assert net.outgoing(("open", "free")) == []  # the lock has no 'close' edge in 'free'
    (edge,) = net.outgoing(("open", "held"))
    assert (edge.source, edge.target, edge.label) == ("open__held", "shut__free", "close")


def test_two_controllers_of_one_variable_are_rejected() -> None:
    a = instantiate(Instance("a", ticker(1.0), {"c": "c"}))
    b = instantiate(Instance("b", ticker(1.0), {"c": "c"}))
    with pytest.raises(ModelError, match="controlled by both 'a' and 'b'"):
        Network("n", (a, b), ("c",), {}, {}, {"c": 0.0})


def test_conflicting_resets_of_synchronised_edges_are_rejected() -> None:
    a = instantiate(Instance("a", ticker(1.0), {"c": "c", "tick": "tick"}))
    setter = Component(
        "s",
        ("c",),
        (ComponentLocation("q", {}),),
        (ComponentEdge("q", "q", "tick", "true", {"c": "5"}),),
        ("tick",),
    )
    b = instantiate(Instance("b", setter, {"c": "c", "tick": "tick"}))
    net = Network("n", (a, b), ("c",), {}, {}, {"c": 0.0})
    with pytest.raises(ModelError, match="both assign 'c'"):
        net.outgoing(net.initial_key())


def test_network_draws_as_clusters() -> None:
    spec = load_spec(TICK)
    assert spec.network is not None
    dot = to_dot(network_graph(spec.network), "full")
    assert dot.count("subgraph cluster_") == 4
    assert 'label="clock: ticker"' in dot and '"tank.low" -> "tank.high"' in dot


def toggles(periods: list[float]) -> Network:
    """Independent two-location toggles: instance i flips every periods[i] (a local label)."""
    toggle = Component(
        "toggle",
        ("c",),
        (ComponentLocation("on", {"c": "1"}, "c <= P"), ComponentLocation("off", {"c": "1"}, "c <= P")),
        (
            ComponentEdge("on", "off", "flip", "c >= P", {"c": "0"}),
            ComponentEdge("off", "on", "flip", "c >= P", {"c": "0"}),
        ),
        ("flip",),
        {"P": None},
    )
    comps = tuple(
        instantiate(Instance(f"s{i}", toggle, {"c": f"c{i}"}, {"P": p})) for i, p in enumerate(periods)
    )
    names = tuple(f"c{i}" for i in range(len(periods)))
    return Network("toggles", comps, names, {}, {c.name: "on" for c in comps}, dict.fromkeys(names, 0.0))


def test_only_the_visited_product_locations_are_composed() -> None:
    periods = [1.1 + 0.2 * i for i in range(8)]  # 2**8 = 256 product locations
    net = toggles(periods)
    product = ProductAutomaton(net)
    traj = simulate_network(product, t_end=2.5, **OPTS)
    visited = {s.location for s in traj.segments}
    frontier = {e.target for name in visited for _, e in product.outgoing(name)}
    composed = {loc.name for loc in net._locations.values()}
    # entered, or checked as an edge's target (target invariants): far fewer than 2**8
    assert visited <= composed <= visited | frontier
    assert len(composed) <= len(visited) * (1 + len(periods)) < 2 ** len(periods)
    expected = sorted(k * p for p in periods for k in (1, 2) if k * p <= 2.5)
    assert [j.t for j in traj.jumps] == pytest.approx(expected, abs=1e-9)


@settings(max_examples=10)
@given(st.lists(st.floats(0.3, 2.0), min_size=2, max_size=3, unique=True))
def test_flatten_agrees_with_the_product(periods: list[float]) -> None:
    net = toggles(periods)
    a = simulate_network(ProductAutomaton(net), t_end=3.0, **OPTS)
    b = simulate(flatten(toggles(periods)), t_end=3.0, **OPTS)
    assert [(j.t, j.source, j.target) for j in a.jumps] == [(j.t, j.source, j.target) for j in b.jumps]
