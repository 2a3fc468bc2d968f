"""The verify: section: schema, file:line:column errors, names and expressions."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from conftest import write_ball
from hybrid_automata.errors import SpecError
from hybrid_automata.verify import Choices, Range, VerifySection, load_plan


def test_ranges_and_choices() -> None:
    sec = VerifySection.model_validate({
        "vary": {"parameters": {"e": [0.5, 0.9], "k": [1, 2, 3], "m": {"choices": [1, 2]}}},
        "properties": [{"name": "p", "max_jumps": 3}],
    })
    assert sec.vary.parameters == {"e": Range(0.5, 0.9), "k": Choices((1, 2, 3)), "m": Choices((1, 2))}
    assert [(v.group, v.name) for v in sec.varied()] == [("parameters", "e"), ("parameters", "k"),
                                                         ("parameters", "m")]
    assert sec.examples == 50 and sec.seed == 0


@pytest.mark.parametrize(
    ("prop", "message"),
    [
        ({"name": "p"}, "needs exactly one of always, invariants"),
        ({"name": "p", "always": "x >= 0", "max_jumps": 2}, "got always, max_jumps"),
        ({"name": "p", "termination": ["zeno", "crash"]}, "unknown termination cause(s) 'crash'"),
        ({"name": "p", "max_jumps": 2, "tolerance": 0.1}, "tolerance does not apply to max_jumps"),
    ],
)
def test_property_shape_errors(prop: dict[str, object], message: str) -> None:
    with pytest.raises(ValidationError) as info:
        VerifySection.model_validate({"properties": [prop]})
    assert message in str(info.value)


def test_errors_have_file_line_column(tmp_path: Path) -> None:
    spec = write_ball(tmp_path, '    - {name: p, always: "x >= 0", resolutoin: {points: 5}}\n')
    with pytest.raises(SpecError) as info:
        load_plan(str(spec))
    (line,) = info.value.errors
    # the first property is on line 21 of the generated file; the bad key starts in column 35
    assert line.startswith(f"{spec}:21:35: ")
    assert "verify.properties[0].resolutoin: unknown key 'resolutoin'; allowed:" in line
    assert "resolution" in line and "always" in line


def test_empty_range_is_located(tmp_path: Path) -> None:
    spec = write_ball(tmp_path, "    - {name: p, max_jumps: 3}\n")
    spec.write_text(spec.read_text().replace("e: [0.5, 0.95]", "e: [0.95, 0.5]"))
    with pytest.raises(SpecError) as info:
        load_plan(str(spec))
    (line,) = info.value.errors
    assert line.startswith(f"{spec}:17:21: ")
    assert "verify.vary.parameters.e: empty range: low 0.95 > high 0.5" in line


def test_unknown_names_and_bad_expressions(tmp_path: Path) -> None:
    spec = write_ball(tmp_path, '    - {name: p, always: "speed >= 0"}\n'
                                '    - {name: q, continuous: [x, "__import__(1)"]}\n')
    spec.write_text(spec.read_text().replace("initial: {x: [0.5, 3.0]}", "initial: {h: [0.5, 3.0]}"))
    with pytest.raises(SpecError) as info:
        load_plan(str(spec))
    errors = info.value.errors
    assert len(errors) == 3, errors
    assert "verify.vary.initial.h: unknown variable 'h'; known variables: v, x" in errors[0]
    assert "verify.properties[0].always:" in errors[1] and "speed" in errors[1]
    assert "verify.properties[1].continuous[1]:" in errors[2]


def test_missing_section(tmp_path: Path) -> None:
    spec = write_ball(tmp_path, "    - {name: p, max_jumps: 3}\n")
    spec.write_text(spec.read_text().split("verify:")[0])
    with pytest.raises(SpecError, match="no verify section"):
        load_plan(str(spec))
