"""DOT building: structure read back with pydot, detail levels, determinism across processes,
quoting of hostile names and the docstring examples."""

from __future__ import annotations

import html
import os
import re
import subprocess
import sys
import textwrap
from typing import Any

import pydot
import pytest

from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.render_dot import to_dot
from tests.hybrid_automata.examples import bouncing_ball
from tests.hybrid_automata.render_helpers import BY_TARGET, NASTY, ROOT, kinematic_states, nasty_graph, parse


def unquote(s: str) -> str:
    """A DOT ID/attribute value as text: strip quotes (undoing \\" and \\\\) or HTML brackets."""
    if len(s) >= 2 and s[0] == s[-1] == '"':
        return s[1:-1].replace('\\"', '"').replace("\\\\", "\\")
    if len(s) >= 2 and s[0] == "<" and s[-1] == ">":
        return s[1:-1]
    return s


def nodes(g: pydot.Dot) -> dict[str, dict[str, Any]]:
    return {
        unquote(n.get_name()): n.get_attributes()
        for n in g.get_nodes()
        if n.get_name() not in ("graph", "node", "edge")
    }


def edges(g: pydot.Dot) -> list[tuple[str, str, str | None]]:
    out = []
    for e in g.get_edges():
        label = e.get("label")
        text = None if label is None else unquote(label)
        out.append((unquote(e.get_source()), unquote(e.get_destination()), text))
    return out


def html_text(label: str) -> str:
    """The visible text of an HTML-like label: tags dropped, entities decoded."""
    return html.unescape(re.sub(r"<BR/>", "\n", re.sub(r"<(?!BR/>)[^>]*>", " ", unquote(label))))


# -- structure ------------------------------------------------------------------------------


def test_fig3_structure_labels_by_target_and_initial_marker() -> None:
    g = parse(to_dot(kinematic_states(("q0", "q1", "q3"))))
    ns = nodes(g)
    assert set(ns) == {"_initial", "q0", "q1", "q3"}
    assert ns["_initial"]["shape"] == "point"
    assert {ns[q]["shape"] for q in ("q0", "q1", "q3")} == {"ellipse"}
    assert {unquote(ns[q]["label"]) for q in ("q0", "q1", "q3")} == {"q0", "q1", "q3"}
    es = edges(g)
    assert ("_initial", "q0", None) in es
    assert [e for e in es if e[0] == "_initial"] == [("_initial", "q0", None)]
    assert sorted(e for e in es if e[0] != "_initial") == sorted(
        [
            ("q0", "q1", "α"),
            ("q0", "q3", "π"),
            ("q1", "q0", "β"),
            ("q1", "q3", "π"),
            ("q3", "q0", "β"),
            ("q3", "q1", "α"),
        ]
    )


def test_fig2_has_twelve_edges_labelled_by_target() -> None:
    g = parse(to_dot(kinematic_states(("q0", "q1", "q2", "q3"))))
    es = [e for e in edges(g) if e[0] != "_initial"]
    assert len(es) == 12
    assert len({(s, t) for s, t, _ in es}) == 12
    assert all(s != t and label == BY_TARGET[t] for s, t, label in es)


def test_labels_detail_shows_no_guards_and_guards_detail_does() -> None:
    m = bouncing_ball()
    labels_only = parse(to_dot(m, "labels"))
    assert edges(labels_only)[-1] == ("fall", "fall", "bounce")
    guards = parse(to_dot(m, "guards"))
    label = guards.get_edges()[-1].get("label")
    assert html_text(label).split("\n") == ["bounce", "[x <= 0 and v < 0]"]
    assert unquote(nodes(guards)["fall"]["label"]) == "fall"


def test_full_detail_shows_flows_invariants_resets_and_priorities() -> None:
    m = bouncing_ball().with_changes(
        edges=(edge_from_text("fall", "fall", "bounce", "x <= 0 and v < 0", {"v": "-e*v"}, priority=3),)
    )
    g = parse(to_dot(m, "full"))
    node = nodes(g)["fall"]
    assert node["shape"] == "box" and node["style"] == "rounded"
    text = html_text(node["label"])
    for piece in ("fall", "x' = v", "v' = -g", "inv: x >= 0"):
        assert piece in text
    edge_text = html_text(g.get_edges()[-1].get("label")).split("\n")
    assert edge_text == ["bounce", "[x <= 0 and v < 0]", "v := -e*v", "priority 3"]


def test_unlabelled_unguarded_edge_has_no_label_attribute() -> None:
    m = HybridAutomaton(
        name="m",
        variables=("x",),
        locations=(location_from_text("a", {"x": "1"}), location_from_text("b", {"x": "0"})),
        edges=(edge_from_text("a", "b"),),
        initial_location="a",
        initial_state={"x": 0.0},
    )
    for detail in ("labels", "guards", "full"):
        assert edges(parse(to_dot(m, detail)))[-1] == ("a", "b", None)


def test_label_display_map_is_drawn() -> None:
    m = HybridAutomaton(
        name="m",
        variables=("x",),
        locations=(location_from_text("q0", {"x": "1"}), location_from_text("q1", {"x": "-1"})),
        edges=(edge_from_text("q0", "q1", "alpha", "x >= 1"), edge_from_text("q1", "q0", "beta", "x <= 0")),
        initial_location="q0",
        initial_state={"x": 0.0},
        labels=("alpha", "beta"),
        metadata={"label_display": {"alpha": "α", "beta": "β"}},
    )
    assert sorted(edges(parse(to_dot(m)))[1:]) == [("q0", "q1", "α"), ("q1", "q0", "β")]


# -- determinism ----------------------------------------------------------------------------

_PRINT_DOT = textwrap.dedent(
    """
    import sys
    from tests.hybrid_automata.render_helpers import kinematic_states
    from hybrid_automata.render_dot import to_dot
    sys.stdout.buffer.write(to_dot(kinematic_states(("q0", "q1", "q2", "q3")), sys.argv[1]).encode())
    """
)


@pytest.mark.parametrize("detail", ["labels", "guards", "full"])
def test_dot_is_byte_identical_twice_and_across_processes(detail: str) -> None:
    m = kinematic_states(("q0", "q1", "q2", "q3"))
    here = to_dot(m, detail)
    assert to_dot(m, detail) == here
    assert to_dot(kinematic_states(("q0", "q1", "q2", "q3")), detail) == here
    assert "0x" not in here
    for seed in ("1", "2"):
        out = subprocess.run(
            [sys.executable, "-c", _PRINT_DOT, detail],
            capture_output=True,
            cwd=ROOT,
            env={**os.environ, "PYTHONHASHSEED": seed},
            check=True,
        )
        assert out.stdout == here.encode()


# -- escaping -------------------------------------------------------------------------------


@pytest.mark.parametrize("detail", ["labels", "guards", "full"])
def test_nasty_names_round_trip_through_pydot(detail: str) -> None:
    g = parse(to_dot(nasty_graph(), detail))
    assert set(nodes(g)) == {*NASTY, "_initial"}
    es = edges(g)
    assert ("_initial", 'q"0', None) in es
    pairs = {(s, t) for s, t, _ in es if s != "_initial"}
    assert pairs == set(zip(NASTY, NASTY[1:] + NASTY[:1], strict=True))
    if detail == "labels":
        expected = {f'α"{i}"<β>&%{{}}\\' for i in range(len(NASTY))}
        assert {label for s, _, label in es if s != "_initial"} == expected


# -- docstring examples ---------------------------------------------------------------------


def test_docstring_examples() -> None:
    import doctest

    import hybrid_automata.render_dot

    result = doctest.testmod(hybrid_automata.render_dot)
    assert result.attempted > 0 and result.failed == 0
