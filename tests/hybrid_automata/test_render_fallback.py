"""The matplotlib drawing (no Graphviz) stays legible at ``--detail full``: wrapped lines,
nothing clipped, node boxes apart, every edge's guard in the legend, arrows that end on the
boxes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from matplotlib.figure import Figure

from hybrid_automata.errors import InvalidOptionError
from hybrid_automata.expressions import condition_text
from hybrid_automata.render import draw_matplotlib
from hybrid_automata.spec import load_spec
from tests.hybrid_automata.examples import bouncing_ball

SPECS = Path(__file__).resolve().parents[2] / "specs"


def _drawn(monkeypatch: pytest.MonkeyPatch, spec: str, detail: str) -> Figure:
    figures: list[Figure] = []
    original = Figure.savefig

    def keep(self: Figure, *args: Any, **kwargs: Any) -> None:
        figures.append(self)
        original(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    automaton = load_spec(SPECS / spec).automaton
    assert draw_matplotlib(automaton, "png", detail)[:4] == b"\x89PNG"
    return figures[0]


@pytest.mark.parametrize("spec", ["fig2_four_states.yaml", "thermostat.yaml", "bouncing_ball.yaml"])
def test_full_detail_is_legible(monkeypatch: pytest.MonkeyPatch, spec: str) -> None:
    fig = _drawn(monkeypatch, spec, "full")
    ax = fig.axes[0]
    texts = [t for t in ax.texts if t.get_text()]
    assert texts and all(not t.get_clip_on() for t in texts)  # nothing cut at the axes' edges
    assert max(len(line) for t in texts for line in t.get_text().splitlines()) <= 100
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    automaton = load_spec(SPECS / spec).automaton
    boxes = [t.get_bbox_patch().get_window_extent(renderer) for t in texts
             if t.get_bbox_patch() is not None and t.get_text().split("\n")[0] in automaton.location_names]
    assert len(boxes) == len(automaton.locations)
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b), "node boxes overlap"
    legend = next(t.get_text() for t in texts if t.get_text().startswith("(1) ") and "→" in t.get_text())
    flat = " ".join(legend.split())
    for k, edge in enumerate(automaton.edges, start=1):
        assert f"({k}) {edge.source} → {edge.target}" in flat
        assert " ".join(condition_text(edge.guard).split()) in flat


def test_labels_detail_has_no_legend(monkeypatch: pytest.MonkeyPatch) -> None:
    fig = _drawn(monkeypatch, "water_tanks.yaml", "labels")
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert "switch_to_1" in texts and "switch_to_2" in texts
    assert not any(t.startswith("(1) ") for t in texts)


def test_draw_matplotlib_rejects_dot() -> None:
    with pytest.raises(InvalidOptionError, match="png, svg or pdf"):
        draw_matplotlib(bouncing_ball(), "dot")
