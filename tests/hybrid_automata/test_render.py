"""Rendering to bytes and files: escaping through real Graphviz, formats, dot failures, the
matplotlib fallback without ``dot`` and lazy imports."""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import networkx as nx
import pytest

from hybrid_automata.errors import HybridAutomatonError, InvalidOptionError
from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.render import (
    GraphvizError,
    format_for_path,
    render,
    run_dot,
    to_dot,
    write_diagram,
)
from tests.hybrid_automata.examples import bouncing_ball
from tests.hybrid_automata.fresh_imports import imported_after
from tests.hybrid_automata.render_helpers import NASTY, ROOT, kinematic_states, nasty_graph, parse

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SVG_NS = "{http://www.w3.org/2000/svg}"
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot is not installed")


# -- options --------------------------------------------------------------------------------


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


# -- escaping -------------------------------------------------------------------------------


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
        "import hybrid_automata, hybrid_automata.simulate, hybrid_automata.graph, "
        "hybrid_automata.render, hybrid_automata.commands.diagram, hybrid_automata.cli\n"
        "hybrid_automata.cli.build_parser()"
    )
    assert imported_after(code, ["pydot"]) == []
