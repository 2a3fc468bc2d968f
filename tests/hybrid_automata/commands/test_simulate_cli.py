"""hybrid simulate end to end: every shipped spec, outputs, exit codes, atomicity."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import pytest
from cli_helpers import SHIPPED, SPECS, hybrid

from hybrid_automata.commands import simulate as simulate_cmd
from hybrid_automata.errors import OutputError

EXPECTED = {
    "bouncing_ball": ("zeno", 9 * math.sqrt(2 / 9.81), "bounce"),
    "thermostat": ("t_end", 30.0, "turn_off"),
    "water_tanks": ("zeno", 8.0, "switch_to_2"),
}


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_spec_end_to_end(name: str, tmp_path: Path) -> None:
    out_json, out_csv, out_png = tmp_path / "run.json", tmp_path / "run.csv", tmp_path / "run.png"
    result = hybrid("simulate", str(SPECS / f"{name}.yaml"), "--json", str(out_json), "--csv", str(out_csv),
                    "--plot", str(out_png))
    assert result.returncode == 0, result.stderr
    cause, t_final, first_label = EXPECTED[name]
    data = json.loads(out_json.read_text())
    assert set(data) >= {"automaton", "termination", "jumps", "final"}
    assert data["termination"]["cause"] == cause
    assert data["termination"]["t"] == pytest.approx(t_final, abs=1e-2)
    assert data["jumps"][0]["label"] == first_label
    assert out_csv.read_text().splitlines()[0].startswith("t,j,location,")
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert result.stdout.startswith(f"{data['automaton']}: {cause} at t = ")
    assert "final state:" in result.stdout
    assert result.stderr == ""  # no progress bar without a terminal


def test_json_to_stdout_and_summary_to_stderr() -> None:
    result = hybrid("simulate", str(SPECS / "bouncing_ball.yaml"), "--json", "-", "--set", "e=0.5")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    jump = data["jumps"][0]
    assert jump["state_after"]["v"] == pytest.approx(-0.5 * jump["state_before"]["v"])
    assert result.stderr.startswith("bouncing-ball: zeno at t = ")


def test_set_t_end_and_method() -> None:
    result = hybrid("simulate", str(SPECS / "thermostat.yaml"), "--set", "x=19", "--t-end", "5",
                    "--method", "RK23", "--json", "-")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["termination"] == {**data["termination"], "cause": "t_end", "t": 5.0}
    assert data["options"]["method"] == "RK23"
    assert data["final"]["t"] == 5.0


def test_blocked_run_exits_1_and_still_writes_json(tmp_path: Path) -> None:
    spec = tmp_path / "blocked.yaml"
    spec.write_text("name: stuck\nvariables: [x]\nlocations:\n  a: {flow: {x: 1}, invariant: x <= 1}\n"
                    "initial: {location: a, state: {x: 0}}\nsimulation: {t_end: 5}\n")
    out = tmp_path / "run.json"
    result = hybrid("simulate", str(spec), "--json", str(out))
    assert result.returncode == 1
    data = json.loads(out.read_text())
    assert data["termination"]["cause"] == "blocked"
    assert data["termination"]["t"] == pytest.approx(1.0, abs=1e-9)
    assert "blocked at t = 1" in result.stdout


def test_malicious_expression_exit_2_without_side_effect(tmp_path: Path) -> None:
    spec = tmp_path / "evil.yaml"
    spec.write_text((SPECS / "bouncing_ball.yaml").read_text().replace(
        "reset: {v: -e*v}", "reset: {v: \"__import__('os').system('touch PWNED')\"}"))
    for args in (("validate", str(spec)), ("simulate", str(spec), "--json", str(tmp_path / "o.json"))):
        result = hybrid(*args, cwd=tmp_path)
        assert result.returncode == 2
        assert "edges[0].reset.v: expression \"__import__('os').system('touch PWNED')\"" in result.stderr
        assert "Traceback" not in result.stderr
    assert not (tmp_path / "PWNED").exists()
    assert not (tmp_path / "o.json").exists()


def test_invalid_inputs_exit_2(tmp_path: Path) -> None:
    ball = str(SPECS / "bouncing_ball.yaml")
    result = hybrid("simulate", ball, "--set", "gg=1")
    assert result.returncode == 2
    assert result.stderr.startswith(
        f"{ball}: --set gg=1: unknown name 'gg'; parameters: e, g; initial values: v, x")
    result = hybrid("simulate", ball, "--set", "e")
    assert (result.returncode, result.stderr) == (2, "hybrid simulate: --set: expected NAME=VALUE, got 'e'\n")
    result = hybrid("simulate", ball, "--set", "e=abc")
    assert result.returncode == 2
    assert result.stderr == (
        f"{ball}:10:26: parameters.e: expected a number, got 'abc' (value from --set e=abc)\n")
    result = hybrid("simulate", ball, "--method", "RK99")
    assert result.returncode == 2 and "invalid choice: 'RK99'" in result.stderr
    result = hybrid("simulate", ball, "--plot", str(tmp_path / "ball.xyz"), "--csv", str(tmp_path / "b.csv"))
    assert result.returncode == 2 and "--plot" in result.stderr and "unknown format 'xyz'" in result.stderr
    assert list(tmp_path.iterdir()) == []


def _args(spec: Path, **kw: str | None) -> argparse.Namespace:
    base = {"spec": str(spec), "overrides": [], "t_end": None, "method": None, "json": None, "csv": None,
            "plot": None}
    base.update(kw)
    return argparse.Namespace(**base)


def test_failing_writer_leaves_no_partial_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken_savefig(self: object, fname: object, **kw: object) -> None:
        Path(str(fname)).write_bytes(b"\x89PNG partial")
        raise RuntimeError("disk on fire")

    from matplotlib.figure import Figure

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    target = tmp_path / "ball.png"
    with pytest.raises(RuntimeError, match="disk on fire"):
        simulate_cmd.run(_args(SPECS / "bouncing_ball.yaml", plot=str(target), json=str(tmp_path / "r.json")))
    assert not target.exists()
    # One failed output leaves no other output of the command, and no temporary file.
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_output_to_a_directory_is_invalid(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="is a directory"):
        simulate_cmd.run(_args(SPECS / "bouncing_ball.yaml", csv=str(tmp_path)))


def test_progress_bar_only_on_a_terminal(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import sys

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    update, close = simulate_cmd._progress(0.0, 10.0)
    assert update is not None
    update(5.0)
    close()
    assert "t=5" in capsys.readouterr().err
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    assert simulate_cmd._progress(0.0, 10.0)[0] is None


def test_plot_vars_choose_the_drawn_variables(tmp_path: Path) -> None:
    out = tmp_path / "x.png"
    res = hybrid("simulate", str(SPECS / "bouncing_ball.yaml"), "--plot", str(out), "--plot-vars", "x")
    assert res.returncode == 0, res.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_unknown_plot_var_is_invalid_before_the_run(tmp_path: Path) -> None:
    out = tmp_path / "x.png"
    res = hybrid("simulate", str(SPECS / "bouncing_ball.yaml"), "--plot", str(out), "--plot-vars", "x,w")
    assert res.returncode == 2
    assert "--plot-vars: unknown variable or signal 'w'; variables: v, x" in res.stderr
    assert "Traceback" not in res.stderr
    assert not out.exists()
