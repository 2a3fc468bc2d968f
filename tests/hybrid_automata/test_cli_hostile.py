"""Regression tests of issue 15: hostile inputs through ``hybrid_automata.cli.main``.

Every case must exit 2 (invalid input) with messages and no traceback.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hybrid_automata import cli

BALL = """\
name: b
parameters: {g: 9.81, e: 0.8, a: 1.0, b: 1.0, k: 2.0}
variables: [x, v]
locations:
  fall:
    flow: {x: v, v: FLOW}
    invariant: x >= 0
edges:
  - {source: fall, target: fall, guard: "x <= 0 and v < 0", reset: {v: "RESET"}}
initial: {location: fall, state: {x: 1.0, v: 0.0}}
simulation: {t_end: 0.5}
"""


def _spec(tmp_path: Path, flow: str = "-g", reset: str = "-e*v", name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(BALL.replace("FLOW", flow).replace("RESET", reset), encoding="utf-8")
    return path


def _main(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, str]:
    code = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


def test_the_template_is_valid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _main(capsys, "simulate", _spec(tmp_path))[0] == 0


@pytest.mark.parametrize(
    ("flow", "reset", "expected"),
    [
        ("-g", "-e*v\x01", "unacceptable character U+0001"),  # 1
        ("-" * 1000 + "g", "-e*v", "nested too deeply"),  # 2
        ("+".join(["g"] * 4999), "-e*v", "nested too deeply"),  # 2
        ("x**" * 1000 + "x", "-e*v", "nested too deeply"),  # 2
        ("x/(a-b)", "-e*v", "'x/(a-b)' is undefined with a = 1, b = 1"),  # 4
        ("-g", "log(-k)", "'log(-k)' is not a finite real number with k = 2"),  # 5
        ("-g", "acos(2.0)", "'acos(2.0)' is not a finite real number"),  # 5
        ("9" * 4000 + "*v", "-e*v", "outside the floating-point range"),  # 6
    ],
    ids=["control-char", "unary-1000", "sum-4999", "power-1000", "a-b", "log-k", "acos", "huge-int"],
)
def test_crashes_of_issue_15_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flow: str, reset: str, expected: str
) -> None:
    spec = _spec(tmp_path, flow, reset)
    for command in ("validate", "simulate"):
        code, err = _main(capsys, command, spec)
        assert code == 2 and expected in err
        assert err.startswith(f"{spec}:")


def test_deep_not_chain_in_a_guard(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = BALL.replace("x <= 0 and v < 0", "not " * 1000 + "x > 0").replace("FLOW", "-g")
    (tmp_path / "s.yaml").write_text(text.replace("RESET", "-e*v"))
    code, err = _main(capsys, "validate", tmp_path / "s.yaml")
    assert code == 2 and "edges[0].guard" in err and "nested too deeply" in err


@pytest.mark.parametrize(
    "text",
    ["&r [*r]\n", "a: " + "[" * 2000 + "]" * 2000 + "\n",
     "".join("  " * i + f"k{i}:\n" for i in range(1000)) + "  " * 1000 + "1\n"],
    ids=["recursive-alias", "flow-2000", "block-1000"],
)
def test_deep_yaml_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str) -> None:  # 3
    (tmp_path / "y.yaml").write_text(text)
    code, err = _main(capsys, "validate", tmp_path / "y.yaml")
    assert code == 2 and "malformed YAML" in err and len(err.splitlines()) == 1


def test_look_alike_names_are_rejected_naming_both(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = BALL.replace("variables: [x, v]", "variables: [x, v, ｘ]").replace("{x: v, v: FLOW}",
                                                                          "{x: v, v: -g, ｘ: 1}")
    text = text.replace("state: {x: 1.0, v: 0.0}", "state: {x: 1.0, v: 0.0, ｘ: 0.0}")
    (tmp_path / "s.yaml").write_text(text.replace("RESET", "-e*v"), encoding="utf-8")
    code, err = _main(capsys, "validate", tmp_path / "s.yaml")
    assert code == 2
    assert "variable 'ｘ' looks like the variable 'x'" in err and "NFKC" in err


def test_a_non_normalised_name_is_rejected(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = BALL.replace("k: 2.0}", "ｋ: 2.0}").replace("FLOW", "-g").replace("RESET", "-e*v")
    (tmp_path / "s.yaml").write_text(text, encoding="utf-8")
    code, err = _main(capsys, "validate", tmp_path / "s.yaml")
    assert code == 2 and "'ｋ' is not in Unicode normal form" in err and "write 'k'" in err


# -- 9: unwritable output paths: exit 2 before the work, the user's path named -------------

BAD = "/proc/no-such-dir/out"


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "{spec}", "--json", BAD + ".json"],
        ["simulate", "{spec}", "--json", "{tmp}/ok.json", "--csv", BAD + ".csv"],
        ["schema", "-o", BAD + ".json"],
        ["diagram", "{spec}", "-o", BAD + ".svg"],
        ["verify", "{spec}", "--json", BAD + ".json"],
    ],
    ids=["simulate-json", "simulate-one-of-two", "schema", "diagram", "verify"],
)
def test_unwritable_outputs_exit_2_and_leave_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str]
) -> None:
    spec = _spec(tmp_path)
    args = [a.format(spec=spec, tmp=tmp_path) for a in argv]
    code, err = _main(capsys, *args)
    assert code == 2 and f"{BAD}" in err and "cannot write" in err
    assert ".hybrid" not in err  # the user's path, not a temporary file
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]


def test_a_file_in_place_of_a_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    code, err = _main(capsys, "schema", "-o", blocker / "x.json")
    assert code == 2 and f"-o {blocker / 'x.json'}: cannot write: " in err and "not a directory" in err


def test_csv_to_stdout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = cli.main(["simulate", str(_spec(tmp_path)), "--csv", "-"])
    captured = capsys.readouterr()
    assert code == 0 and captured.out.startswith("t,j,location,x,v\n")
    assert "final state" in captured.err  # the summary moves to stderr
    assert cli.main(["simulate", str(_spec(tmp_path)), "--csv", "-", "--json", "-"]) == 2
    assert "both write to standard output" in capsys.readouterr().err


# -- 10: Ctrl-C --------------------------------------------------------------------------


def test_ctrl_c_anywhere_in_main_is_one_line(monkeypatch: pytest.MonkeyPatch,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    def interrupted(_argv: object = None) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)  # e.g. while importing the commands
    assert cli.main(["validate", "x.yaml"]) == 130
    assert capsys.readouterr().err == "hybrid: interrupted\n"


def test_ctrl_c_during_imports_in_a_real_process(tmp_path: Path) -> None:
    # The console script's code, with a marker once ``main`` is imported: a signal before that
    # lands in the interpreter's own start-up (site, importlib), which no program can word.
    code = "import sys; from hybrid_automata.cli import main; print('ready', flush=True); sys.exit(main())"
    proc = subprocess.Popen([sys.executable, "-c", code, "validate", str(_spec(tmp_path))],
                            stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline() == "ready\n"
    time.sleep(0.1)  # main now imports sympy, numpy, scipy (about a second)
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert "Traceback" not in err
    assert proc.returncode in (130, 0, -signal.SIGINT), err  # 0: it had already finished
    if proc.returncode == 130:
        assert err.strip() == "hybrid: interrupted"
