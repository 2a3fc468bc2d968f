"""hybrid diagram: formats, detail levels, --set, stdout, no-dot fallback, dot failures,
determinism and the paper's figures, through the installed command in a subprocess."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pydot
import pytest
from cli_helpers import ROOT, SPECS, hybrid

FIG3 = SPECS / "diagram_fig3_shape.yaml"
FIG2 = SPECS / "diagram_fig2_shape.yaml"
BY_TARGET = {"q0": "β", "q1": "α", "q2": "θ", "q3": "π"}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SVG_NS = "{http://www.w3.org/2000/svg}"
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot is not installed")


def _own_stderr(text: str) -> list[str]:
    """stderr lines of the diagram command (without other commands' load warnings)."""
    return [line for line in text.splitlines() if not line.startswith("hybrid: warning: command ")]


def _unquote(s: str) -> str:
    return s[1:-1].replace('\\"', '"').replace("\\\\", "\\") if s.startswith('"') else s


def _structure(dot_text: str) -> tuple[set[str], list[tuple[str, str, str | None]]]:
    graphs = pydot.graph_from_dot_data(dot_text)
    assert graphs is not None and len(graphs) == 1
    g = graphs[0]
    nodes = {_unquote(n.get_name()) for n in g.get_nodes() if n.get_name() not in ("graph", "node", "edge")}
    edges = []
    for e in g.get_edges():
        label = e.get("label")
        edges.append((_unquote(e.get_source()), _unquote(e.get_destination()), label and _unquote(label)))
    return nodes, edges


def test_fig3_shape_to_stdout_is_the_papers_fig3() -> None:
    result = hybrid("diagram", str(FIG3), "-o", "-")
    assert result.returncode == 0, result.stderr
    assert _own_stderr(result.stderr) == []
    nodes, edges = _structure(result.stdout)
    assert nodes == {"_initial", "q0", "q1", "q3"}
    assert ("_initial", "q0", None) in edges
    assert sorted(e for e in edges if e[0] != "_initial") == [
        ("q0", "q1", "α"),
        ("q0", "q3", "π"),
        ("q1", "q0", "β"),
        ("q1", "q3", "π"),
        ("q3", "q0", "β"),
        ("q3", "q1", "α"),
    ]


def test_fig2_shape_is_complete_without_self_loops_and_labelled_by_target() -> None:
    result = hybrid("diagram", str(FIG2), "-o", "-", "--format", "dot")
    assert result.returncode == 0, result.stderr
    nodes, edges = _structure(result.stdout)
    assert nodes == {"_initial", "q0", "q1", "q2", "q3"}
    real = [e for e in edges if e[0] != "_initial"]
    assert {(s, t) for s, t, _ in real} == {(s, t) for s in BY_TARGET for t in BY_TARGET if s != t}
    assert len(real) == 12
    assert all(label == BY_TARGET[t] for _, t, label in real)


def test_dot_output_is_byte_identical_across_runs(tmp_path: Path) -> None:
    runs = [
        hybrid("diagram", str(FIG2), "-o", str(tmp_path / f"{i}.dot"), "--detail", "full") for i in range(2)
    ]
    assert all(r.returncode == 0 for r in runs), [r.stderr for r in runs]
    assert (tmp_path / "0.dot").read_bytes() == (tmp_path / "1.dot").read_bytes()
    assert hybrid("diagram", str(FIG2), "-o", "-", "--detail", "full").stdout.encode() == (
        tmp_path / "0.dot"
    ).read_bytes()


@needs_dot
def test_svg_from_the_extension(tmp_path: Path) -> None:
    out = tmp_path / "fig3.svg"
    result = hybrid("diagram", str(FIG3), "-o", str(out))
    assert result.returncode == 0, result.stderr
    root = ET.fromstring(out.read_bytes())
    texts = {t.text for t in root.iter(f"{SVG_NS}text")}
    assert {"q0", "q1", "q3", "β", "α", "π"} <= texts


@needs_dot
def test_png_and_pdf(tmp_path: Path) -> None:
    assert hybrid("diagram", str(FIG3), "-o", str(tmp_path / "f.png")).returncode == 0
    assert (tmp_path / "f.png").read_bytes().startswith(PNG_MAGIC)
    assert hybrid("diagram", str(FIG3), "-o", str(tmp_path / "f.out"), "--format", "pdf").returncode == 0
    assert (tmp_path / "f.out").read_bytes().startswith(b"%PDF")


def test_detail_levels(tmp_path: Path) -> None:
    labels = hybrid("diagram", str(FIG3), "-o", "-").stdout
    guards = hybrid("diagram", str(FIG3), "-o", "-", "--detail", "guards").stdout
    full = hybrid("diagram", str(FIG3), "-o", "-", "--detail", "full").stdout
    assert "gamma_q0 &lt;= gamma_tol" not in labels and "gamma_q0'" not in labels
    assert "[gamma_q0 &lt;= gamma_tol and gamma_q1 &gt;= gamma_q3]" in guards
    assert "gamma_q0'" not in guards
    assert "gamma_q0' = -rate" in full
    assert "inv: gamma_q0 + gamma_q1 &lt;= gamma_saf" in full
    assert "initial kinematic state" in full


def test_set_overrides_the_spec() -> None:
    result = hybrid(
        "diagram", str(FIG3), "-o", "-", "--detail", "full",
        "--set", "locations.q0.invariant=gamma_q0 >= 0.5", "--set", "edges[0].label=π",
    )
    assert result.returncode == 0, result.stderr
    assert "inv: gamma_q0 &gt;= 0.5" in result.stdout
    _, edges = _structure(hybrid("diagram", str(FIG3), "-o", "-", "--set", "edges[0].label=π").stdout)
    assert ("q0", "q1", "π") in edges


def test_unknown_set_name_is_invalid_input() -> None:
    result = hybrid("diagram", str(FIG3), "-o", "-", "--set", "nope=1")
    assert result.returncode == 2
    assert "nope" in result.stderr and "gamma_saf" in result.stderr
    assert "Traceback" not in result.stderr


def test_malformed_set_is_a_usage_error() -> None:
    result = hybrid("diagram", str(FIG3), "-o", "-", "--set", "no-equals-sign")
    assert result.returncode == 2
    assert "expected NAME=VALUE" in result.stderr


def test_unknown_extension_is_invalid_input(tmp_path: Path) -> None:
    result = hybrid("diagram", str(FIG3), "-o", str(tmp_path / "fig.jpeg"))
    assert result.returncode == 2
    assert "cannot tell the diagram format" in result.stderr and "--format" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_invalid_spec_reports_file_line_column(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(FIG3.read_text(encoding="utf-8").replace("target: q1, label: α", "target: q9, label: α"))
    result = hybrid("diagram", str(bad), "-o", str(tmp_path / "x.svg"))
    assert result.returncode == 2
    assert f"{bad}:" in result.stderr and "q9" in result.stderr
    assert not (tmp_path / "x.svg").exists()


def _run_without_dot(args: list[str], path: str, cwd: Path) -> subprocess.CompletedProcess[bytes]:
    env = {**os.environ, "PATH": path}
    cmd = [sys.executable, "-m", "hybrid_automata.cli", *args]
    return subprocess.run(cmd, capture_output=True, env=env, cwd=cwd, timeout=300)


def test_png_without_dot_on_path_falls_back_to_matplotlib(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    out = tmp_path / "fig2.png"
    result = _run_without_dot(["diagram", str(FIG2), "-o", str(out)], str(tmp_path / "empty"), ROOT)
    assert result.returncode == 0, result.stderr
    assert out.read_bytes().startswith(PNG_MAGIC)
    notice = _own_stderr(result.stderr.decode())
    assert len(notice) == 1 and "Graphviz 'dot' not found" in notice[0]


def test_dot_failure_shows_dots_error_and_exits_1(tmp_path: Path) -> None:
    (tmp_path / "bin").mkdir()
    fake = tmp_path / "bin" / "dot"
    fake.write_text("#!/bin/sh\necho 'Error: <stdin>: layout exploded' >&2\nexit 1\n")
    fake.chmod(0o755)
    out = tmp_path / "fig.svg"
    result = _run_without_dot(["diagram", str(FIG3), "-o", str(out)], str(tmp_path / "bin"), ROOT)
    assert result.returncode == 1
    assert "Error: <stdin>: layout exploded" in result.stderr.decode()
    assert not out.exists()


def test_committed_figures_show_the_papers_states_and_labels() -> None:
    for name, states in (("fig3_three_states", ("q0", "q1", "q3")), ("fig2_four_states", tuple(BY_TARGET))):
        root = ET.fromstring((ROOT / "docs" / "figures" / f"{name}.svg").read_bytes())
        texts = [t.text for t in root.iter(f"{SVG_NS}text")]
        assert sorted(t for t in texts if t and t.startswith("q")) == sorted(states)
        n_edges = len(states) * (len(states) - 1)
        assert sorted(t for t in texts if t in BY_TARGET.values()) == sorted(
            BY_TARGET[t] for s in states for t in states if s != t
        )
        assert len([t for t in texts if t in BY_TARGET.values()]) == n_edges
