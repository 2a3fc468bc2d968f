"""Tests of ``hybrid classify``."""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
from collections import Counter
from pathlib import Path

import pytest

from hybrid_automata.errors import HybridAutomatonError, OutputError, SpecError
from singularity_avoidance.classify_command import register


def _run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="hybrid")
    register(parser.add_subparsers())
    args = parser.parse_args(argv)
    return int(args.handler(args))


def test_table_json_and_latex(spec_2p4r: Path, tmp_path: Path,
                              capsys: pytest.CaptureFixture[str]) -> None:
    out_json, out_tex = tmp_path / "rows.json", tmp_path / "rows.tex"
    assert _run(["classify", str(spec_2p4r), "--json", str(out_json),
                 "--latex", str(out_tex)]) == 0
    text = capsys.readouterr().out
    assert "1 initial, 1 equivalent, 6 type1, 4 type2, 4 type3, 4 always_singular" in text
    assert "a1*sin(phi + q1) + a2*sin(phi + q1 + q2)" in text
    assert r"LaTeX: a_{1} a_{2} \sin{\left(q_{2} \right)}" in text
    rows = json.loads(out_json.read_text())
    assert Counter(r["type"] for r in rows)["type1"] == 6
    by_set = {frozenset(r["secondary"]): r for r in rows}
    q0 = by_set[frozenset({"q1", "q2", "q3"})]
    assert q0["determinant"] == "a1*a2*sin(q2)"
    assert q0["depends_on"] == ["q2"] and q0["type"] == "initial" and q0["state"] == "q0"
    assert q0["gamma"] == pytest.approx(0.932039 / 0.703279, rel=1e-5)
    assert by_set[frozenset({"x", "y", "phi"})]["type"] == "type3"
    tex = out_tex.read_text()
    assert tex.startswith(r"\begin{tabular}") and r"always\_singular" in tex
    assert not list(tmp_path.glob(".*.tmp"))


def test_json_to_stdout(spec_2p4r: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["classify", str(spec_2p4r), "--json", "-"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 20
    assert {"secondary", "determinant", "depends_on", "type"} <= set(rows[0])


def test_invalid_spec_raises_framework_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot:\n  joints: []\n  initial: {}\n")
    with pytest.raises(SpecError) as info:
        _run(["classify", str(bad)])
    assert isinstance(info.value, HybridAutomatonError)
    assert info.value.errors[0].startswith(f"{bad}:2:11: robot.joints:")


def test_unwritable_output_is_invalid_before_the_work(spec_2p4r: Path, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    bad = str(blocker / "sub" / "rows.json")
    with pytest.raises(OutputError, match=f"--latex {bad}: cannot write"):
        _run(["classify", str(spec_2p4r), "--brief", "--json", str(tmp_path / "ok.json"), "--latex", bad])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]  # no other output


@pytest.mark.skipif(shutil.which("hybrid") is None, reason="hybrid CLI not installed")
def test_through_the_hybrid_cli(spec_2p4r: Path, tmp_path: Path) -> None:
    done = subprocess.run(["hybrid", "classify", str(spec_2p4r), "--brief"],
                          capture_output=True, text=True, timeout=120)
    if "invalid choice: 'classify'" in done.stderr or "No module named" in done.stderr:
        pytest.skip("the hybrid CLI does not load plug-in commands yet")
    assert done.returncode == 0, done.stderr
    assert "4 always_singular" in done.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: {joints: 1}\n")
    done = subprocess.run(["hybrid", "classify", str(bad)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2
    assert "Traceback" not in done.stderr and "bad.yaml:1:" in done.stderr


def test_alias_bomb_is_rejected_by_the_bounded_loader(tmp_path: Path) -> None:
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for k in range(1, 7):
        refs = ", ".join([f"*a{k - 1}"] * 9)
        lines.append(f"a{k}: &a{k} [{refs}]")
    spec = tmp_path / "bomb.yaml"
    spec.write_text("\n".join(lines) + "\nrobot: {}\n")
    with pytest.raises(SpecError, match="aliases"):
        _run(["classify", str(spec)])
