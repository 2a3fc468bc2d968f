"""Jumps: guards on their boundary (closed and strict atoms), priorities, conjunctions,
disjunctions, equalities, and resets."""

from __future__ import annotations

import math

import pytest

from hybrid_automata.expressions import parse_condition
from hybrid_automata.model import HybridAutomaton
from hybrid_automata.simulate import simulate

from .small_automata import E, L, one_var


def test_resets_keep_unassigned_variables_and_read_the_old_state() -> None:
    m = HybridAutomaton(
        "swap",
        ("x", "y", "z"),
        (L("a", {"x": "1", "y": "0", "z": "2"}), L("b", {"x": "0", "y": "0", "z": "0"})),
        (E("a", "b", None, "x >= 1", {"x": "y", "y": "x"}),),
        "a",
        {"x": 0.0, "y": 5.0, "z": 0.0},
    )
    tr = simulate(m, t_end=2.0, rtol=1e-10, atol=1e-12)
    (jp,) = tr.jumps
    assert jp.state_after["x"] == 5.0
    assert jp.state_after["y"] == pytest.approx(1.0, abs=1e-12)
    assert jp.state_after["z"] == jp.state_before["z"] == pytest.approx(2.0, abs=1e-10)


def test_no_refire_on_the_boundary_after_a_jump() -> None:
    # After a -> b at x = 1 the guard x >= 1 of b -> a is on its boundary but x decreases.
    m = one_var(
        "refire",
        (L("a", {"x": "1"}), L("b", {"x": "-1"})),
        (E("a", "b", None, "x >= 1"), E("b", "a", None, "x >= 1")),
    )
    tr = simulate(m, t_end=3.0)
    assert [(jp.source, jp.target) for jp in tr.jumps] == [("a", "b")]
    assert tr.termination.cause == "t_end"
    assert tr.final_state["x"] == pytest.approx(-1.0, abs=1e-9)


def test_boundary_guard_that_genuinely_holds_fires_at_once() -> None:
    # Same, but in b the flow moves x up: the guard genuinely holds: a zero-time cycle (zeno).
    m = one_var(
        "cycle",
        (L("a", {"x": "1"}), L("b", {"x": "1"})),
        (E("a", "b", None, "x >= 1"), E("b", "a", None, "x >= 1")),
    )
    tr = simulate(m, t_end=3.0)
    assert tr.termination.cause == "zeno"
    assert tr.termination.t == pytest.approx(1.0, abs=1e-9)
    assert len(tr.jumps) == 10 and all(jp.t == tr.jumps[0].t for jp in tr.jumps)


def test_closed_guard_on_its_boundary_at_t0_fires_even_when_moving_away() -> None:
    # Non-strict atoms are closed: x >= 0 holds at x = 0 whatever the flow does next.
    m = one_var("t0", (L("a", {"x": "-1"}), L("b", {"x": "0"})), (E("a", "b", None, "x >= 0"),))
    tr = simulate(m, t_end=1.0)
    assert [(jp.t, jp.target) for jp in tr.jumps] == [(0.0, "b")]


def test_strict_guard_on_its_boundary_at_t0_moving_away_does_not_fire() -> None:
    # Strict atoms hold when they hold just after: x > 0 at x = 0 with x decreasing does not.
    m = one_var("t0", (L("a", {"x": "-1"}), L("b", {"x": "0"})), (E("a", "b", None, "x > 0"),))
    tr = simulate(m, t_end=1.0)
    assert tr.jumps == [] and tr.termination.cause == "t_end"


def test_strict_guard_fires_when_it_comes_back() -> None:
    # x starts on the boundary of x < 0 moving to the false side, then returns: the guard
    # fires at the return crossing (t = 2), not at t0.
    m = one_var("rearm", (L("a", {"x": "1 - t"}), L("b", {"x": "0"})), (E("a", "b", None, "x < 0"),))
    tr = simulate(m, t_end=5.0, rtol=1e-10, atol=1e-12)
    (jp,) = tr.jumps
    assert jp.t == pytest.approx(2.0, abs=1e-9)


def test_priorities_smallest_first_then_declaration_order() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}), L("c", {"x": "0"}), L("d", {"x": "0"}))
    m = one_var(
        "prio",
        locs,
        (
            E("a", "b", None, "x >= 1", priority=2),
            E("a", "c", None, "x >= 1", priority=1),
            E("a", "d", None, "x >= 1", priority=1),
        ),
    )
    tr = simulate(m, t_end=3.0)
    assert [(jp.t, jp.target, jp.edge) for jp in tr.jumps] == [(pytest.approx(1.0, abs=1e-9), "c", 1)]
    m2 = one_var(
        "tie",
        locs,
        (E("a", "d", None, "x >= 1"), E("a", "c", None, "x >= 1"), E("a", "b", None, "x >= 1")),
    )
    assert [jp.target for jp in simulate(m2, t_end=3.0).jumps] == ["d"]


def test_earlier_event_wins_over_priority() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}), L("c", {"x": "0"}))
    m = one_var(
        "urgent", locs, (E("a", "b", None, "x >= 2", priority=0), E("a", "c", None, "x >= 1", priority=9))
    )
    tr = simulate(m, t_end=3.0)
    assert [jp.target for jp in tr.jumps] == ["c"]
    assert tr.jumps[0].t == pytest.approx(1.0, abs=1e-9)


def test_conjunction_fires_only_when_every_atom_holds() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}))
    # x >= 1 crosses at t = 1 while t >= 2 is false: no jump; it fires when t >= 2 becomes true.
    tr = simulate(one_var("and", locs, (E("a", "b", None, "x >= 1 and t >= 2"),)), t_end=5.0)
    assert [jp.t for jp in tr.jumps] == [pytest.approx(2.0, abs=1e-9)]
    # The second atom becomes true while the first has turned false again: wait for the
    # first to come back (sin(x) >= 0.5 again at x = pi/6 + 2 pi).
    tr = simulate(
        one_var("and2", locs, (E("a", "b", None, "sin(x) >= 0.5 and t >= 3"),)),
        t_end=10.0,
        rtol=1e-10,
        atol=1e-12,
    )
    assert [jp.t for jp in tr.jumps] == [pytest.approx(math.pi / 6 + 2 * math.pi, abs=1e-8)]
    guard = parse_condition("sin(x) >= 0.5 and t >= 3")
    assert len(guard.children) == 2  # type: ignore[union-attr]


def test_disjunction_fires_on_the_first_atom() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}))
    tr = simulate(one_var("or", locs, (E("a", "b", None, "x >= 3 or x <= -1 or t >= 2.5"),)), t_end=5.0)
    assert [jp.t for jp in tr.jumps] == [pytest.approx(2.5, abs=1e-9)]
    tr = simulate(one_var("or2", locs, (E("a", "b", None, "t >= 2.5 or x >= 1.25"),)), t_end=5.0)
    assert [jp.t for jp in tr.jumps] == [pytest.approx(1.25, abs=1e-9)]


def test_equality_guard() -> None:
    locs = (L("a", {"x": "1"}), L("b", {"x": "0"}))
    tr = simulate(one_var("eq", locs, (E("a", "b", None, "x == 1.5"),)), t_end=5.0)
    assert [jp.t for jp in tr.jumps] == [pytest.approx(1.5, abs=1e-9)]
