"""Urgent locations and forced ("may") edges: the simulation strategy of docs/spaceex.md.

* An urgent location lets no time pass: an enabled edge fires at once; with none enabled the
  run ends ``blocked`` at the entry time.
* A forced edge fires only when time cannot pass: the source invariant is about to be violated
  (or the source location is urgent). Among several, priority then declaration order.
* ``Edge.urgency=None`` takes ``SimulationOptions.transitions`` ("urgent" by default).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from hybrid_automata.errors import InvalidOptionError, ModelError
from hybrid_automata.expressions import parse_condition
from hybrid_automata.model import Edge, HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec

OPTS = {"rtol": 1e-10, "atol": 1e-12, "t_end": 5.0}


def ramp(urgency: str | None, *extra: Edge, guard: str = "x >= 1") -> HybridAutomaton:
    """x' = 1 in 'a' (invariant x <= 2); a -> b when ``guard``; b holds x."""
    edges = (Edge("a", "b", None, parse_condition(guard), {}, 0, urgency), *extra)
    return HybridAutomaton(
        "ramp",
        ("x",),
        (
            location_from_text("a", {"x": "1"}, "x <= 2"),
            location_from_text("b", {"x": "0"}),
            location_from_text("c", {"x": "0"}),
        ),
        edges,
        "a",
        {"x": 0.0},
    )


def test_urgent_edge_fires_when_the_guard_holds() -> None:
    (jump,) = simulate(ramp("urgent"), **OPTS).jumps
    assert jump.t == pytest.approx(1.0, abs=1e-9)


def test_forced_edge_fires_where_the_invariant_ends() -> None:
    (jump,) = simulate(ramp("forced"), **OPTS).jumps
    assert jump.t == pytest.approx(2.0, abs=1e-9) and jump.target == "b"


def test_global_default_and_per_edge_override() -> None:
    assert simulate(ramp(None), transitions="forced", **OPTS).jumps[0].t == pytest.approx(2.0, abs=1e-9)
    assert simulate(ramp(None), **OPTS).jumps[0].t == pytest.approx(1.0, abs=1e-9)
    assert simulate(ramp("urgent"), transitions="forced", **OPTS).jumps[0].t == pytest.approx(1.0, abs=1e-9)
    with pytest.raises(InvalidOptionError, match="transitions must be one of urgent, forced"):
        simulate(ramp(None), transitions="lazy")
    with pytest.raises(ModelError, match="urgency must be one of"):
        ramp("sometimes")


def test_forced_edges_resolve_by_priority() -> None:
    low_priority_first = Edge("a", "c", None, parse_condition("x >= 0.5"), {}, 1, "forced")
    m = ramp("forced", low_priority_first)
    (jump,) = simulate(m, **OPTS).jumps
    assert (jump.t, jump.target) == (pytest.approx(2.0, abs=1e-9), "b")  # priority 0 beats 1
    first = HybridAutomaton(
        m.name,
        m.variables,
        m.locations,
        (Edge("a", "c", None, parse_condition("x >= 0.5"), {}, -1, "forced"), *m.edges),
        "a",
        {"x": 0.0},
    )
    assert simulate(first, **OPTS).jumps[0].target == "c"


def test_forced_edge_with_a_false_guard_at_the_boundary_blocks() -> None:
    traj = simulate(ramp("forced", guard="x <= 1.5"), **OPTS)
    assert traj.termination.cause == "blocked"
    assert traj.termination.t == pytest.approx(2.0, abs=1e-9)


def urgent_chain(with_exit: bool) -> HybridAutomaton:
    """a (x' = 1) -> u at x >= 1 with x := 10; u is urgent; u -> b (forced) if with_exit."""
    u = replace(location_from_text("u", {"x": "1"}), urgent=True)
    edges = [edge_from_text("a", "u", None, "x >= 1", {"x": "10"})]
    if with_exit:
        edges.append(Edge("u", "b", None, parse_condition("x >= 5"), {}, 0, "forced"))
    return HybridAutomaton(
        "u",
        ("x",),
        (location_from_text("a", {"x": "1"}), u, location_from_text("b", {"x": "-1"})),
        tuple(edges),
        "a",
        {"x": 0.0},
    )


def test_urgent_location_lets_no_time_pass() -> None:
    traj = simulate(urgent_chain(True), **OPTS)
    assert [(j.source, j.target) for j in traj.jumps] == [("a", "u"), ("u", "b")]
    assert traj.jumps[0].t == traj.jumps[1].t == pytest.approx(1.0, abs=1e-9)  # forced edge fires at once
    assert traj.final_state["x"] == pytest.approx(10.0 - 4.0, abs=1e-8)


def test_urgent_location_without_an_enabled_edge_blocks_at_entry() -> None:
    traj = simulate(urgent_chain(False), **OPTS)
    assert traj.termination.cause == "blocked"
    assert traj.termination.t == pytest.approx(1.0, abs=1e-9) and traj.termination.location == "u"
    assert "urgent" in traj.termination.message


def test_spec_keys(tmp_path: Path) -> None:
    spec = tmp_path / "s.yaml"
    spec.write_text(
        "name: s\nvariables: [x]\n"
        "locations:\n  a: {flow: {x: 1}, invariant: x <= 2}\n  b: {flow: {x: 0}, urgent: true}\n"
        "  c: {flow: {x: 0}}\n"
        "edges:\n  - {source: a, target: b, guard: x >= 1}\n"
        "  - {source: b, target: c, urgency: urgent}\n"
        "initial: {location: a, state: {x: 0}}\n"
        "simulation: {t_end: 5, transitions: forced, rtol: 1.0e-10, atol: 1.0e-12}\n"
    )
    loaded = load_spec(spec)
    assert loaded.options.transitions == "forced"
    assert loaded.automaton.location("b").urgent and loaded.automaton.edges[1].urgency == "urgent"
    traj = simulate(loaded.automaton, loaded.options)
    assert [(j.t, j.target) for j in traj.jumps] == [
        (pytest.approx(2.0, abs=1e-9), "b"),
        (pytest.approx(2.0, abs=1e-9), "c"),
    ]
