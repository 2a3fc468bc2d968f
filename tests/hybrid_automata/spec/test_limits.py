"""Hostile YAML: control characters, deep nesting, recursive aliases, alias bombs, huge files.

Each must end with one ``file:line:col`` message (a ``SpecError``, exit 2), never a
``RecursionError`` or unbounded memory.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from hybrid_automata.errors import SpecError
from hybrid_automata.spec import load_spec, load_yaml
from hybrid_automata.spec.limits import MAX_SPEC_CHARS, MAX_YAML_DEPTH, MAX_YAML_NODES


def _error(text: str) -> str:
    with pytest.raises(SpecError) as info:
        load_yaml(text, "s.yaml")
    assert len(info.value.errors) == 1
    return info.value.errors[0]


def test_a_control_character_is_reported_where_it_is() -> None:
    message = _error("name: a\nvariables: [x\x01]\n")
    assert message.startswith("s.yaml:2:14: malformed YAML: unacceptable character U+0001")


def test_a_recursive_alias_is_rejected() -> None:
    assert _error("&r [*r]").startswith("s.yaml:1:5: malformed YAML: recursive alias *r")
    assert "recursive alias *m" in _error("a: &m {b: *m}")


@pytest.mark.parametrize("depth", [MAX_YAML_DEPTH + 1, 2000])
def test_deep_flow_nesting_is_rejected(depth: int) -> None:
    message = _error("a: " + "[" * depth + "]" * depth)
    assert f"nested deeper than {MAX_YAML_DEPTH} levels" in message
    assert message.startswith(f"s.yaml:1:{3 + MAX_YAML_DEPTH}:")


def test_deep_block_nesting_is_rejected() -> None:
    text = "".join("  " * i + f"k{i}:\n" for i in range(1000)) + "  " * 1000 + "1\n"
    assert f"nested deeper than {MAX_YAML_DEPTH} levels" in _error(text)


def test_nesting_up_to_the_limit_is_fine() -> None:
    depth = MAX_YAML_DEPTH - 1  # the top-level mapping is one level
    data, _ = load_yaml("a: " + "[" * depth + "1" + "]" * depth)
    for _ in range(depth + 1):
        data = data["a"] if isinstance(data, dict) else data[0]
    assert data == 1


def test_an_alias_bomb_is_stopped_while_composing() -> None:
    lines = ["l0: &l0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]" for i in range(1, 12)]
    message = _error("\n".join(lines))
    assert f"larger than {MAX_YAML_NODES} nodes once aliases are expanded" in message
    assert message.startswith("s.yaml:6:")  # 9**6 nodes at line 6 pass the limit


def test_ordinary_aliases_still_work() -> None:
    data, _ = load_yaml("base: &b {x: 1}\nuse: [*b, *b]\nmerged: {<<: *b, y: 2}")
    assert data["use"] == [{"x": 1}, {"x": 1}] and data["merged"] == {"x": 1, "y": 2}


def test_a_spec_file_larger_than_the_limit_is_rejected(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * MAX_SPEC_CHARS + "\nname: a\n")
    with pytest.raises(SpecError, match=r"big.yaml:1:1: spec file too large"):
        load_spec(big)
