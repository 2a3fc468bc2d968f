"""The top-level API and the text / notebook representations (``repr``, ``_repr_svg_``,
``_repr_html_``)."""

from __future__ import annotations

import importlib
import inspect
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

import hybrid_automata
from hybrid_automata import display

SPECS = Path(__file__).resolve().parents[2] / "specs"


@pytest.fixture(scope="module")
def ball() -> tuple[hybrid_automata.HybridAutomaton, hybrid_automata.Trajectory]:
    spec = hybrid_automata.load_spec(SPECS / "bouncing_ball.yaml")
    return spec.automaton, hybrid_automata.simulate(spec.automaton, spec.options)


def test_every_exported_name_resolves() -> None:
    for name in hybrid_automata.__all__:
        assert getattr(hybrid_automata, name) is not None, name
    assert hybrid_automata.Trajectory.__module__ == "hybrid_automata.trajectory"
    assert set(hybrid_automata.__all__) <= set(dir(hybrid_automata))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = hybrid_automata.nope  # type: ignore[attr-defined]


def test_importing_the_package_is_lazy() -> None:
    code = "import sys, hybrid_automata; print('sympy' in sys.modules, 'scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_reprs_are_short(ball: tuple[hybrid_automata.HybridAutomaton, hybrid_automata.Trajectory]) -> None:
    automaton, traj = ball
    assert repr(automaton) == "HybridAutomaton('bouncing-ball': 1 location, 1 edge, variables x, v)"
    text = repr(traj)
    assert text.startswith("Trajectory('bouncing-ball': zeno at t=4.06") and len(text) < 200
    assert f"{len(traj.jumps)} jumps, {len(traj.segments)} segments" in text
    assert repr(traj.jumps[0]) == f"Jump(j=1, t={traj.jumps[0].t:.6g}, fall -> fall [bounce])"
    seg = traj.segments[1]
    assert repr(seg) == (f"Segment(j=1, 'fall', t=[{seg.t_start:.6g}, {seg.t_end:.6g}], "
                         f"{len(seg.ts)} points)")


def test_svg_of_an_automaton_parses_and_names_its_locations(
    ball: tuple[hybrid_automata.HybridAutomaton, hybrid_automata.Trajectory],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    automaton, _ = ball
    svg = automaton._repr_svg_()
    assert ET.fromstring(svg).tag.endswith("svg") and "fall" in svg
    render_module = importlib.import_module("hybrid_automata.render")
    monkeypatch.setattr(render_module, "dot_executable", lambda: None)  # the matplotlib fallback
    fallback = automaton._repr_svg_()
    assert ET.fromstring(fallback).tag.endswith("svg") and fallback != svg


def test_html_of_a_trajectory(
    ball: tuple[hybrid_automata.HybridAutomaton, hybrid_automata.Trajectory],
) -> None:
    _, traj = ball
    page = traj._repr_html_()
    assert "ended by <code>zeno</code>" in page
    assert page.count("<tr><td>") == display.MAX_JUMP_ROWS  # then one "more" row
    assert f"... {len(traj.jumps) - display.MAX_JUMP_ROWS} more jumps" in page
    assert "data:image/png;base64," in page
    assert len(page) < 200_000


def test_html_escapes_names() -> None:
    automaton = hybrid_automata.HybridAutomaton(
        name="<b>&", variables=("x",),
        locations=(hybrid_automata.location_from_text("a", {"x": "1"}, "x <= 0.5"),),
        edges=(), initial_location="a", initial_state={"x": 0.0},
    )
    traj = hybrid_automata.simulate(automaton, hybrid_automata.SimulationOptions(t_end=1.0))
    page = display.trajectory_html(traj, plot=False)
    assert "<b>&lt;b&gt;&amp;</b>" in page and "<b><b>" not in page and "<img" not in page


def test_simulate_and_render_are_modules_and_callables() -> None:
    import hybrid_automata.render as render_module
    import hybrid_automata.simulate as simulate_module

    assert hybrid_automata.simulate is simulate_module and hybrid_automata.render is render_module
    assert callable(hybrid_automata.simulate) and render_module.dot_executable is not None
    automaton = hybrid_automata.HybridAutomaton(
        name="a", variables=("x",), locations=(hybrid_automata.location_from_text("q", {"x": "1"}),),
        edges=(), initial_location="q", initial_state={"x": 0.0},
    )
    traj = hybrid_automata.simulate(automaton, hybrid_automata.SimulationOptions(t_end=1.0))
    assert traj.final_state["x"] == pytest.approx(1.0)
    assert hybrid_automata.render(automaton, "dot").startswith(b"digraph")
    assert "automaton" in str(inspect.signature(hybrid_automata.simulate))
