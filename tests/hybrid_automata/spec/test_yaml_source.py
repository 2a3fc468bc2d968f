"""YAML loading with positions: marks, YAML 1.2 scalars, duplicates, malformed input."""

from __future__ import annotations

import math

import pytest

from hybrid_automata.errors import SpecError
from hybrid_automata.spec.yaml_source import format_path, load_yaml, parse_scalar

TEXT = """\
name: t
params: {g: 9.81, on: 1}
edges:
  - {source: on, target: off}
  - source: a
    target: b
"""


def test_positions_of_values_and_keys() -> None:
    data, smap = load_yaml(TEXT, "f.yaml")
    assert data["edges"][1] == {"source": "a", "target": "b"}
    assert smap.locate(("name",)) == (1, 7)
    assert smap.locate(("params", "g")) == (2, 13)
    assert smap.locate(("params", "g"), key=True) == (2, 10)
    assert smap.locate(("edges", 0, "target")) == (4, 26)
    assert smap.locate(("edges", 1, "target")) == (6, 13)
    assert smap.locate(("edges", 1, "target"), key=True) == (6, 5)


def test_locate_falls_back_to_the_nearest_ancestor() -> None:
    _, smap = load_yaml(TEXT, "f.yaml")
    assert smap.locate(("edges", 1, "guard")) == smap.locate(("edges", 1)) == (5, 5)
    assert smap.locate(("nothing", "here")) == (1, 1)


def test_error_format() -> None:
    _, smap = load_yaml(TEXT, "f.yaml")
    assert smap.error(("edges", 0, "target"), "boom") == "f.yaml:4:26: edges[0].target: boom"


def test_yaml_12_booleans_and_floats() -> None:
    data, _ = load_yaml("a: [on, off, yes, no, true, False]\nb: 1e-10\nc: -2.5E+3\nd: .inf\ne: 12\n")
    assert data["a"] == ["on", "off", "yes", "no", True, False]
    assert data["b"] == 1e-10 and isinstance(data["b"], float)
    assert data["c"] == -2500.0
    assert math.isinf(data["d"])
    assert data["e"] == 12 and isinstance(data["e"], int)


def test_duplicate_key_is_an_error_with_its_position() -> None:
    with pytest.raises(SpecError) as info:
        load_yaml("a: 1\nb:\n  c: 1\n  c: 2\n", "d.yaml")
    assert info.value.errors == ["d.yaml:4:3: b.c: duplicate key 'c' (first at line 3)"]


def test_malformed_yaml_reports_line_and_column() -> None:
    with pytest.raises(SpecError) as info:
        load_yaml("name: x\nlocations: [a\n", "m.yaml")
    (line,) = info.value.errors
    assert line.startswith("m.yaml:3:1: malformed YAML: expected ',' or ']'")


def test_malformed_yaml_bad_indentation() -> None:
    with pytest.raises(SpecError) as info:
        load_yaml("a:\n  b: 1\n c: 2\n", "m.yaml")
    (line,) = info.value.errors
    assert line.startswith("m.yaml:3:2: malformed YAML:")


def test_python_tags_are_not_constructed() -> None:
    with pytest.raises(SpecError) as info:
        load_yaml("a: !!python/object/apply:os.system ['touch PWNED']\n", "p.yaml")
    assert info.value.errors == [
        "p.yaml:1:4: malformed YAML: unsupported tag 'tag:yaml.org,2002:python/object/apply:os.system'"]
    with pytest.raises(SpecError) as info:
        load_yaml("a: !!python/name:os.system\n", "p.yaml")
    assert info.value.errors[0].startswith("p.yaml:1:4: malformed YAML: could not determine a constructor")


def test_empty_document() -> None:
    assert load_yaml("", "e.yaml")[0] is None


def test_format_path() -> None:
    assert format_path(("edges", 2, "target")) == "edges[2].target"
    assert format_path(()) == "(top level)"


def test_parse_scalar() -> None:
    assert parse_scalar("0.7") == 0.7
    assert parse_scalar("RK23") == "RK23"
    assert parse_scalar("on") == "on"
    assert parse_scalar("{x: 1}") == {"x": 1}
    assert parse_scalar("x <= 0 and v < 0") == "x <= 0 and v < 0"
