"""``hybrid compare`` end to end (in process, short horizons) and its input checks."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hybrid_automata.cli import main

ROOT = Path(__file__).resolve().parents[3]
RAIL_3R = str(Path(__file__).resolve().parent / "data" / "rail_3r.yaml")
FIG3 = str(ROOT / "specs" / "fig3_three_states.yaml")
FIG2 = str(ROOT / "specs" / "fig2_four_states.yaml")


def test_compare_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cmp"
    args = ["--t-end", "7", "--out", str(out), "--dls-lambda-max", "0.3", "--no-hybrid-figures"]
    code = main(["compare", FIG3, FIG2, *args])
    assert code == 0
    data = json.loads((out / "comparison.json").read_text())
    rows = data["rows"]
    # both hybrid scenarios, one shared run of each baseline (same robot, task and posture)
    assert [(r["method"], r["scenarios"]) for r in rows] == [
        ("hybrid", ["three_states"]),
        ("hybrid", ["four_states"]),
        ("fixed state", ["three_states", "four_states"]),
        ("DLS", ["three_states", "four_states"]),
        ("pseudoinverse", ["three_states", "four_states"]),
    ]
    by = {r["method"]: r for r in rows if r["method"] != "hybrid"}
    assert by["fixed state"]["termination"]["cause"] in ("solver_failure", "non_finite")
    assert by["DLS"]["termination"]["cause"] == "t_end"
    assert data["dls"]["three_states"]["lambda_max"] == 0.3
    hybrid = rows[0]
    assert hybrid["switches"] == 1 and hybrid["sequence"] == ["q0", "q1"]  # q0 -> q1 at 5.37 s
    assert hybrid["max_position_error_m"] < 1e-9
    md = (out / "comparison.md").read_text()
    assert sum(line.startswith("|") for line in md.splitlines()) == len(rows) + 2
    assert "solver_failure" in md
    assert (out / "comparison.png").stat().st_size > 10_000
    assert not list(out.glob("three_states_*.png"))
    assert "pseudoinverse" in capsys.readouterr().out


def test_compare_other_robot(tmp_path: Path) -> None:
    out = tmp_path / "rail"
    assert main(["compare", RAIL_3R, "--out", str(out), "--pinv-weight", "50"]) == 0
    rows = json.loads((out / "comparison.json").read_text())["rows"]
    assert [r["method"] for r in rows] == ["hybrid", "fixed state", "DLS", "pseudoinverse (weight 50)"]
    assert all(r["reaches_t_end"] and r["max_position_error_m"] < 1e-9 for r in rows)
    # the hybrid method's own figures, as `hybrid reproduce` draws them
    assert {p.name for p in out.glob("rail_3r_*.png")} >= {"rail_3r_gamma.png", "rail_3r_error.png"}


@pytest.mark.parametrize("kind", ["file", "under_file"])
def test_unwritable_out_exits_2_before_any_run(
    tmp_path: Path, kind: str, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("not a directory")
    out = blocker if kind == "file" else blocker / "sub"
    assert main(["compare", RAIL_3R, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "compare:" not in err  # no run started


@pytest.mark.parametrize(
    "args, message",
    [
        (["--dls-epsilon", "0"], "--dls-epsilon"),
        (["--dls-lambda-max", "-1"], "--dls-lambda-max"),
        (["--t-end", "nan"], "--t-end"),
        (["--pinv-weight", "0"], "--pinv-weight"),
    ],
)
def test_invalid_options_exit_2(
    tmp_path: Path, args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["compare", RAIL_3R, "--out", str(tmp_path / "o"), *args]) == 2
    assert message in capsys.readouterr().err


def test_a_spec_without_the_plugin_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = str(ROOT / "specs" / "bouncing_ball.yaml")
    assert main(["compare", spec, "--out", str(tmp_path / "o")]) == 2
    assert "not a singularity_avoidance case study" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_missing_spec_exits_2(tmp_path: Path) -> None:
    assert main(["compare", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")]) == 2


def test_without_spec_the_shipped_case_studies_are_compared(tmp_path: Path) -> None:
    out = tmp_path / "default"
    assert main(["compare", "--t-end", "0.5", "--out", str(out), "--no-hybrid-figures"]) == 0
    rows = json.loads((out / "comparison.json").read_text())["rows"]
    assert [r["scenario"] for r in rows if r["method"] == "hybrid"] == ["three_states", "four_states"]
    assert len(rows) == 5
