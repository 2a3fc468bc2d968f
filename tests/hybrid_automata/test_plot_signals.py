"""Signals in plots (``with_signals``, ``--plot-vars``) and the phase plane (``--phase``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hybrid_automata import cli, load_spec, simulate
from hybrid_automata.plot import phase_figure, with_signals

SPEC = """\
name: ball
parameters: {g: 9.81, e: 0.8}
variables: [x, v]
signals: {energy: "0.5*v**2 + g*x"}
locations:
  fall: {flow: {x: v, v: -g}, invariant: x >= 0}
edges:
  - {source: fall, target: fall, guard: "x <= 0 and v < 0", reset: {v: -e*v}}
initial: {location: fall, state: {x: 1.0, v: 0.0}}
simulation: {t_end: 1.5}
"""


@pytest.fixture
def spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "ball.yaml"
    path.write_text(SPEC)
    return path


def test_with_signals_samples_every_segment_and_jump(spec_file: Path) -> None:
    spec = load_spec(spec_file)
    traj = simulate(spec.automaton, spec.options)
    energy = {s.name: s.fn for s in spec.automaton.signals}
    both = with_signals(traj, energy, per_segment=50)
    assert both.variables == ("x", "v", "energy")
    for seg in both.segments:
        x, v, e = seg.ys[:, 0], seg.ys[:, 1], seg.ys[:, 2]
        np.testing.assert_allclose(e, 0.5 * v**2 + 9.81 * x, rtol=1e-12)
        assert len(seg.ts) >= 50 or seg.t_end == seg.t_start
    jump = both.jumps[0]
    assert jump.state_after["energy"] == pytest.approx(0.64 * jump.state_before["energy"], rel=1e-6)
    assert with_signals(traj, {}) is traj


def test_phase_figure_labels_its_axes(spec_file: Path) -> None:
    spec = load_spec(spec_file)
    traj = simulate(spec.automaton, spec.options)
    ax = phase_figure(traj, "x", "v").axes[0]
    assert ax.get_xlabel() == "x" and ax.get_ylabel() == "v"
    with pytest.raises(ValueError, match="unknown variable"):
        phase_figure(traj, "x", "energy")  # a signal needs with_signals first


def test_cli_plots_signals_and_phase_planes(spec_file: Path, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["simulate", str(spec_file), "--plot", str(tmp_path / "e.png"),
                     "--plot-vars", "x,energy"]) == 0
    assert cli.main(["simulate", str(spec_file), "--plot", str(tmp_path / "p.svg"),
                     "--phase", "x,energy"]) == 0
    assert (tmp_path / "e.png").read_bytes()[:4] == b"\x89PNG"
    assert "energy" in (tmp_path / "p.svg").read_text()
    capsys.readouterr()
    assert cli.main(["simulate", str(spec_file), "--plot", str(tmp_path / "q.png"), "--phase", "x"]) == 2
    assert "--phase takes two names" in capsys.readouterr().err
    bad = ["simulate", str(spec_file), "--plot-vars", "nope", "--plot", str(tmp_path / "r.png")]
    assert cli.main(bad) == 2
    assert "unknown variable or signal 'nope'" in capsys.readouterr().err
    assert cli.main(["simulate", str(spec_file), "--phase", "x,v"]) == 2
    assert "give --plot PATH too" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ball.yaml", "e.png", "p.svg"]
