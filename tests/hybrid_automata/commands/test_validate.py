"""hybrid validate: OK lines, every error, exit codes, no side effects."""

from __future__ import annotations

from pathlib import Path

from cli_helpers import SHIPPED, SPECS, hybrid

BAD = """\
name: bad
variables: [x]
locations:
  q0: {flow: {x: 1}}
  q1: {flow: {x: "__import__('os').system('touch PWNED')"}}
edges:
  - {source: q0, target: q9}
initial: {location: q0, state: {x: 0}}
"""


def test_shipped_specs_are_valid() -> None:
    result = hybrid("validate", *(str(SPECS / f"{n}.yaml") for n in SHIPPED))
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [f"OK {SPECS / n}.yaml" for n in SHIPPED]
    assert result.stderr == ""


def test_invalid_spec_prints_every_error_and_exits_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(BAD)
    result = hybrid("validate", str(SPECS / "bouncing_ball.yaml"), str(bad), cwd=tmp_path)
    assert result.returncode == 2
    assert result.stdout == f"OK {SPECS / 'bouncing_ball.yaml'}\n"
    lines = result.stderr.splitlines()
    assert len(lines) == 2
    assert lines[0].startswith(f"{bad}:5:18: locations.q1.flow.x: expression "
                               "\"__import__('os').system('touch PWNED')\":"
                               " calling anything but a plain function name is not allowed")
    assert lines[1] == f"{bad}:7:26: edges[0].target: unknown location 'q9'; known: q0, q1"
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "PWNED").exists()


def test_malformed_yaml(tmp_path: Path) -> None:
    bad = tmp_path / "m.yaml"
    bad.write_text("name: x\nlocations:\n  a: [1, 2\n")
    result = hybrid("validate", str(bad))
    assert result.returncode == 2
    assert result.stderr.startswith(f"{bad}:4:1: malformed YAML: expected ',' or ']'")


def test_missing_file_and_no_arguments(tmp_path: Path) -> None:
    result = hybrid("validate", str(tmp_path / "none.yaml"))
    assert result.returncode == 2
    assert result.stderr == f"{tmp_path / 'none.yaml'}: cannot read spec: No such file or directory\n"
    assert hybrid("validate").returncode == 2
