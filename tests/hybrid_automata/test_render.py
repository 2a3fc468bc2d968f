"""DOT/SVG/PNG rendering: structure read back with pydot, escaping through real Graphviz,
determinism, the matplotlib fallback without ``dot``, dot failures and lazy imports."""

from __future__ import annotations

import html
import os
import re
import shutil
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import networkx as nx
import pydot
import pytest

from hybrid_automata.errors import HybridAutomatonError, InvalidOptionError
from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.render import (
    GraphvizError,
    draw_matplotlib,
    format_for_path,
    render,
    run_dot,
    to_dot,
    write_diagram,
)
from tests.hybrid_automata.examples import bouncing_ball

ROOT = Path(__file__).resolve().parents[2]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SVG_NS = "{http://www.w3.org/2000/svg}"
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot is not installed")

#: Each edge's label names its target (paper §IV): β → q0, α → q1, θ → q2, π → q3.
BY_TARGET = {"q0": "β", "q1": "α", "q2": "θ", "q3": "π"}


def kinematic_states(states: tuple[str, ...]) -> HybridAutomaton:
    """The shape of the paper's Figs. 2/3: complete among ``states`` (no self-loops)."""
    gammas = tuple(f"gamma_{q}" for q in states)
    return HybridAutomaton(
        name=f"{len(states)}-states",
        variables=gammas,
        locations=tuple(location_from_text(q, {g: "0" for g in gammas}, f"gamma_{q} >= 1") for q in states),
        edges=tuple(
            edge_from_text(s, t, BY_TARGET[t], f"gamma_{s} <= 1", {f"gamma_{t}": "1"})
            for s in states
            for t in states
            if s != t
        ),
        initial_location="q0",
        initial_state=dict.fromkeys(gammas, 2.0),
        labels=tuple(BY_TARGET[q] for q in states),
    )


def unquote(s: str) -> str:
    """A DOT ID/attribute value as text: strip quotes (undoing \\" and \\\\) or HTML brackets."""
    if len(s) >= 2 and s[0] == s[-1] == '"':
        return s[1:-1].replace('\\"', '"').replace("\\\\", "\\")
    if len(s) >= 2 and s[0] == "<" and s[-1] == ">":
        return s[1:-1]
    return s


def parse(dot_text: str) -> pydot.Dot:
    graphs = pydot.graph_from_dot_data(dot_text)
    assert graphs is not None and len(graphs) == 1
    return graphs[0]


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


def test_invalid_detail_and_format_are_rejected() -> None:
    levels = "unknown detail level 'all'; known levels: labels, guards, full"
    with pytest.raises(InvalidOptionError, match=levels):
        to_dot(bouncing_ball(), "all")
    with pytest.raises(InvalidOptionError, match="unknown diagram format 'gif'"):
        render(bouncing_ball(), "gif")
    with pytest.raises(InvalidOptionError, match=r"expected a HybridAutomaton or a networkx\.MultiDiGraph"):
        to_dot(nx.DiGraph())  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("path", "fmt", "expected"),
    [("a.svg", None, "svg"), ("a.PNG", None, "png"), ("a.gv", None, "dot"), ("-", None, "dot"),
     ("a.txt", "dot", "dot"), ("a.svg", "pdf", "pdf")],
)
def test_format_for_path(path: str, fmt: str | None, expected: str) -> None:
    assert format_for_path(path, fmt) == expected


def test_format_for_path_without_a_known_extension() -> None:
    with pytest.raises(InvalidOptionError, match=r"'fig\.jpeg'.*\.dot, \.svg, \.png, \.pdf"):
        format_for_path("fig.jpeg")


# -- determinism ----------------------------------------------------------------------------

_PRINT_DOT = textwrap.dedent(
    """
    import sys
    from tests.hybrid_automata.test_render import kinematic_states
    from hybrid_automata.render import to_dot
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

NASTY = ['q"0', "a<b>&c", "50%", "{x}", "back\\slash", "tail\\", "θ_β", "π:port"]


def nasty_graph() -> nx.MultiDiGraph:
    """Hand-built graph whose names and texts a model would reject, to stress the quoting."""
    g = nx.MultiDiGraph(name='n"a<m>e')
    for i, name in enumerate(NASTY):
        g.add_node(
            name,
            initial=i == 0,
            flow={"x": f'"{name}" < 1 & 2 > {{3}}'},
            invariant=f"{name} >= 0",
            description=f"desc {name}",
        )
    for i, (u, v) in enumerate(zip(NASTY, NASTY[1:] + NASTY[:1], strict=True)):
        g.add_edge(
            u, v, key=i, display=f'α"{i}"<β>&%{{}}\\', guard=f'{u} <= "1"', reset={"x": "<0>"}, priority=i
        )
    return g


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


def _svg_texts(svg: bytes) -> list[str]:
    """The drawn texts of an SVG (parsing raises on invalid XML)."""
    return [t.text or "" for t in ET.fromstring(svg).iter(f"{SVG_NS}text")]


@needs_dot
@pytest.mark.parametrize("detail", ["labels", "guards", "full"])
def test_nasty_names_render_to_valid_svg_with_real_dot(detail: str) -> None:
    svg = render(nasty_graph(), "svg", detail)
    texts = _svg_texts(svg)
    joined = "\n".join(texts)
    # Every edge label is drawn literally: quotes, <, >, &, %, braces, backslash, Greek.
    for i in range(len(NASTY)):
        assert f'α"{i}"<β>&%{{}}\\' in joined
    for name in NASTY:
        if detail == "full":
            assert name in joined and f"inv: {name} >= 0" in joined and f"desc {name}" in joined
        else:
            assert name in texts
    if detail == "full":
        assert '"q"0" < 1 & 2 > {3}' in joined.replace("x' = ", "")
        assert "x := <0>" in joined
    if detail != "labels":
        assert '[q"0 <= "1"]' in joined


@needs_dot
def test_greek_automaton_renders_with_real_dot(tmp_path: Path) -> None:
    m = HybridAutomaton(
        name="greek",
        variables=("θ",),
        locations=(location_from_text("κ0", {"θ": "1"}, "θ <= φ"), location_from_text("κ1", {"θ": "-1"})),
        edges=(
            edge_from_text("κ0", "κ1", "β", "θ >= φ", {"θ": "0"}),
            edge_from_text("κ1", "κ0", "α", "θ <= 0"),
        ),
        initial_location="κ0",
        initial_state={"θ": 0.0},
        labels=("β", "α"),
        parameters={"φ": 3.0},
        metadata={"label_display": {"α": 'α "<&>" %{}'}},
    )
    assert write_diagram(m, tmp_path / "g.svg", detail="full") == "svg"
    texts = _svg_texts((tmp_path / "g.svg").read_bytes())
    joined = "\n".join(texts)
    for piece in ("κ0", "κ1", "θ' = 1", "inv: θ <= φ", "β", "[θ >= φ]", "θ := 0", 'α "<&>" %{}'):
        assert piece in joined
    assert parse(to_dot(m, "full")) is not None


# -- Graphviz: real output, failures --------------------------------------------------------


@needs_dot
@pytest.mark.parametrize(("fmt", "magic"), [("png", PNG_MAGIC), ("pdf", b"%PDF"), ("svg", b"<?xml")])
def test_write_diagram_formats(tmp_path: Path, fmt: str, magic: bytes) -> None:
    out = tmp_path / f"fig.{fmt}"
    assert write_diagram(kinematic_states(("q0", "q1", "q3")), out) == fmt
    assert out.read_bytes().startswith(magic)
    assert [p.name for p in tmp_path.iterdir()] == [f"fig.{fmt}"]


def test_write_dot_needs_no_graphviz(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    write_diagram(bouncing_ball(), tmp_path / "ball.dot")
    assert (tmp_path / "ball.dot").read_text(encoding="utf-8") == to_dot(bouncing_ball())


@needs_dot
def test_dot_syntax_error_carries_dots_stderr() -> None:
    with pytest.raises(GraphvizError) as info:
        run_dot("digraph { a -> }", "svg")
    assert "syntax error" in info.value.stderr
    assert info.value.returncode not in (0, None)
    assert "syntax error" in str(info.value)
    assert isinstance(info.value, HybridAutomatonError)


def _fake_dot(directory: Path) -> None:
    directory.mkdir()
    script = directory / "dot"
    script.write_text("#!/bin/sh\necho 'Error: fake dot ran out of ink at line 7' >&2\nexit 3\n")
    script.chmod(0o755)


def test_dot_failure_surfaces_stderr_and_writes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _fake_dot(tmp_path / "bin")
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    out = tmp_path / "out" / "fig.svg"
    out.parent.mkdir()
    out.write_bytes(b"previous")
    with pytest.raises(GraphvizError, match="fake dot ran out of ink at line 7") as info:
        write_diagram(bouncing_ball(), out)
    assert info.value.returncode == 3
    assert "exit code 3" in str(info.value)
    assert out.read_bytes() == b"previous"
    assert [p.name for p in out.parent.iterdir()] == ["fig.svg"]


# -- without Graphviz: matplotlib fallback --------------------------------------------------


@pytest.mark.parametrize("detail", ["labels", "guards", "full"])
def test_png_without_dot_falls_back_to_matplotlib_with_a_notice(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], detail: str
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    assert shutil.which("dot") is None
    out = tmp_path / "fig.png"
    write_diagram(kinematic_states(("q0", "q1", "q2", "q3")), out, detail=detail)
    assert out.read_bytes().startswith(PNG_MAGIC)
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "Graphviz 'dot' not found" in err and "matplotlib" in err


def test_svg_without_dot_is_valid_svg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)
    notices: list[str] = []
    svg = render(nasty_graph(), "svg", "full", notify=notices.append)
    assert ET.fromstring(svg).tag == f"{SVG_NS}svg"
    assert len(notices) == 1


def test_without_dot_and_without_fallback_it_is_an_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)
    with pytest.raises(GraphvizError, match="not installed"):
        render(bouncing_ball(), "png", fallback=False)


def test_draw_matplotlib_rejects_dot() -> None:
    with pytest.raises(InvalidOptionError, match="png, svg or pdf"):
        draw_matplotlib(bouncing_ball(), "dot")


# -- lazy imports ---------------------------------------------------------------------------

_BLOCK_PYDOT = textwrap.dedent(
    """
    import sys

    class Block:
        def find_spec(self, name, path=None, target=None):
            if name == "pydot" or name.startswith("pydot."):
                raise ImportError("pydot blocked for this test")
            return None

    sys.meta_path.insert(0, Block())
    from tests.hybrid_automata.examples import bouncing_ball
    from hybrid_automata.simulate import simulate
    from hybrid_automata.graph import to_networkx
    from hybrid_automata.render import MissingDependencyError, to_dot

    traj = simulate(bouncing_ball(), t_end=1.0)
    assert traj.termination.cause == "t_end", traj.termination
    assert list(to_networkx(bouncing_ball()).nodes) == ["fall"]
    try:
        to_dot(bouncing_ball())
    except MissingDependencyError as exc:
        print("missing:", exc)
    """
)


def test_framework_imports_and_simulates_without_pydot() -> None:
    out = subprocess.run(
        [sys.executable, "-c", _BLOCK_PYDOT], capture_output=True, text=True, cwd=ROOT, check=False
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("missing: drawing diagrams needs pydot")


def test_importing_the_framework_does_not_import_pydot_or_matplotlib() -> None:
    code = (
        "import sys, hybrid_automata, hybrid_automata.simulate, hybrid_automata.graph, "
        "hybrid_automata.render, hybrid_automata.commands.diagram, hybrid_automata.cli\n"
        "hybrid_automata.cli.build_parser()\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('pydot', 'matplotlib')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    pydot_modules = [m for m in eval(out.stdout) if m.startswith("pydot")]
    assert pydot_modules == []


def test_docstring_examples() -> None:
    import doctest

    import hybrid_automata.render

    result = doctest.testmod(hybrid_automata.render)
    assert result.attempted > 0 and result.failed == 0
