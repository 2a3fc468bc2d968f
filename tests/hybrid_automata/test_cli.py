"""Which sub-command entry points ``hybrid_automata.cli.build_parser`` loads."""

from __future__ import annotations

import argparse
from typing import Any

import pytest

from hybrid_automata import cli, plugins

from .fresh_imports import imported_after


def _commands(parser: argparse.ArgumentParser) -> set[str]:
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return set(action.choices)


def _installed() -> set[str]:
    return {ep.name for ep in plugins.command_entry_points()}


@pytest.mark.parametrize("command", ["validate", "simulate", "verify", "schema"])
def test_a_command_loads_its_own_entry_point_only(command: str) -> None:
    assert _commands(cli.build_parser([command, "spec.yaml"])) == {command}


@pytest.mark.parametrize("argv", [None, [], ["--help"], ["-h", "verify"], ["nosuch", "spec.yaml"]])
def test_without_a_known_command_every_entry_point_is_loaded(argv: list[str] | None) -> None:
    assert _commands(cli.build_parser(argv)) == _installed()


def test_the_version_needs_no_command(capsys: pytest.CaptureFixture[str]) -> None:
    assert _commands(cli.build_parser(["--version"])) == set()
    with pytest.raises(SystemExit) as done:
        cli.main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.startswith("hybrid ")


class _EntryPoint:
    def __init__(self, name: str, registers: str) -> None:
        self.name, self.registers, self.loads = name, registers, 0

    def load(self) -> Any:
        def register(sub: Any) -> None:
            sub.add_parser(self.registers).set_defaults(handler=lambda _args: 0)

        self.loads += 1
        return register


def test_an_entry_point_registering_another_name_loads_all(monkeypatch: pytest.MonkeyPatch) -> None:
    odd, other = _EntryPoint("odd", registers="even"), _EntryPoint("other", registers="other")
    monkeypatch.setattr(plugins, "command_entry_points", lambda: [odd, other])
    assert _commands(cli.build_parser(["odd"])) == {"even", "other"}
    assert (odd.loads, other.loads) == (1, 1)
    assert _commands(cli.build_parser(["other"])) == {"other"}
    assert (odd.loads, other.loads) == (1, 2)


def test_a_framework_command_does_not_import_the_robot_plug_in() -> None:
    code = "from hybrid_automata.cli import main\nassert main(['validate', 'specs/bouncing_ball.yaml']) == 0"
    assert imported_after(code, ["singularity_avoidance"]) == []
