"""Trajectory figures: panels, jump markers, atomic saving."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybrid_automata.plot import (
    plot_hybrid_time_domain,
    plot_jumps,
    plot_trajectory,
    save_figure,
    supported_formats,
    trajectory_figure,
)
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def ball():  # type: ignore[no-untyped-def]
    spec = load_spec(ROOT / "specs" / "bouncing_ball.yaml")
    return simulate(spec.automaton, spec.options)


@pytest.fixture(scope="module")
def tanks():  # type: ignore[no-untyped-def]
    spec = load_spec(ROOT / "specs" / "water_tanks.yaml")
    return simulate(spec.automaton, spec.options)


def test_figure_panels(ball) -> None:  # type: ignore[no-untyped-def]
    fig = trajectory_figure(ball)
    axes = fig.get_axes()
    assert len(axes) == 4  # x, v, location, hybrid time domain
    assert axes[0].get_ylabel() == "x" and axes[1].get_ylabel() == "v"
    assert [t.get_text() for t in axes[2].get_yticklabels()] == ["fall"]
    assert axes[3].get_ylabel() == "j (jumps)"
    assert "zeno" in fig._suptitle.get_text()  # type: ignore[union-attr]
    # one dotted vertical line per jump in the state panel, and labelled impacts
    vlines = [ln for ln in axes[0].get_lines() if ln.get_linestyle() == ":"]
    assert len(vlines) == len(ball.jumps)
    labels = [t.get_text() for t in axes[0].texts]
    assert labels and set(labels) == {"bounce"}
    assert len(labels) < len(ball.jumps)  # crowded labels near the Zeno time are skipped


def test_state_curve_breaks_at_jumps(ball) -> None:  # type: ignore[no-untyped-def]
    fig = trajectory_figure(ball, variables=["v"])
    solid = [ln for ln in fig.get_axes()[0].get_lines() if ln.get_linestyle() == "-"]
    assert len(solid) == len(ball.segments)
    first = solid[0].get_ydata()
    assert first[0] == 0.0 and first[-1] == pytest.approx(-(2 * 9.81) ** 0.5, rel=1e-6)


def test_hybrid_time_domain_and_locations(tanks) -> None:  # type: ignore[no-untyped-def]
    fig = trajectory_figure(tanks)
    axes = fig.get_axes()
    assert [t.get_text() for t in axes[2].get_yticklabels()] == ["fill1", "fill2"]
    assert axes[3].get_ylim()[1] == pytest.approx(len(tanks.jumps) + 0.5)


def test_building_blocks_on_a_given_axes(tanks) -> None:  # type: ignore[no-untyped-def]
    from hybrid_automata.plot import new_figure

    fig = new_figure()
    ax = fig.subplots()
    plot_hybrid_time_domain(ax, tanks)
    plot_jumps(ax, tanks, labels=False)
    assert len(ax.texts) == 0


def test_unknown_variable(ball) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match="unknown variable"):
        trajectory_figure(ball, variables=["y"])


@pytest.mark.parametrize("ext", ["png", "svg", "pdf"])
def test_plot_trajectory_writes_the_format(ball, tmp_path: Path, ext: str) -> None:  # type: ignore[no-untyped-def]
    out = plot_trajectory(ball, tmp_path / f"ball.{ext}")
    head = out.read_bytes()[:5]
    assert head == {"png": b"\x89PNG\r", "svg": b"<?xml", "pdf": b"%PDF-"}[ext]
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"ball.{ext}"]


def test_save_rejects_unknown_format_and_leaves_nothing(ball, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    assert "png" in supported_formats()
    with pytest.raises(ValueError, match="unknown format 'xyz'"):
        save_figure(trajectory_figure(ball), tmp_path / "a.xyz")
    assert list(tmp_path.iterdir()) == []
