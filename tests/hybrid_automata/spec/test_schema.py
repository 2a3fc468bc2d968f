"""The pydantic models and the shipped JSON Schema."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pydantic import ValidationError

from hybrid_automata.spec import SCHEMA_FILE, SpecDocument, schema_text, spec_json_schema
from hybrid_automata.spec.schema import EdgeSpec, LocationSpec, SimulationSpec, allowed_keys, model_at
from hybrid_automata.spec.yaml_source import load_yaml

ROOT = Path(__file__).resolve().parents[3]
SHIPPED = ["bouncing_ball", "thermostat", "water_tanks"]


def test_shipped_schema_file_equals_the_generated_schema() -> None:
    assert SCHEMA_FILE.read_text(encoding="utf-8") == schema_text()


def test_schema_is_valid_json_schema_with_every_key() -> None:
    schema = spec_json_schema()
    for key in ("name", "description", "parameters", "variables", "inputs", "labels", "locations",
                "edges", "initial", "simulation", "plugin", "verify", "signals"):
        assert key in schema["properties"], key
    assert schema["then"]["required"] == ["variables", "initial"]
    assert set(schema["$defs"]["SimulationSpec"]["properties"]) == {
        "t_end", "method", "rtol", "atol", "max_step", "max_jumps", "zeno", "event_tol", "euler_dt",
        "target_invariant", "max_memory_mb", "record", "transitions"}
    assert set(schema["$defs"]["EdgeSpec"]["properties"]) == {
        "source", "target", "label", "guard", "reset", "priority", "urgency"}


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_specs_validate_against_the_json_schema(name: str) -> None:
    import jsonschema  # in the [test] extra: these tests must run, not skip
    data, _ = load_yaml((ROOT / "specs" / f"{name}.yaml").read_text(), name)
    jsonschema.validate(data, json.loads(SCHEMA_FILE.read_text()))


def test_json_schema_rejects_unknown_top_level_keys_without_plugin() -> None:
    import jsonschema  # in the [test] extra: these tests must run, not skip
    schema = spec_json_schema()
    doc = {"name": "x", "variables": [], "locations": {}, "initial": {"location": "a"}}
    jsonschema.validate(doc, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**doc, "bogus": 1}, schema)
    jsonschema.validate({"name": "x", "plugin": "robot", "robot": {}}, schema)


@pytest.mark.parametrize(
    ("model", "data", "kind"),
    [
        (LocationSpec, {"flow": {"x": 1}, "flw": 2}, "extra_forbidden"),
        (EdgeSpec, {"source": "a"}, "missing"),
        (EdgeSpec, {"source": "a", "target": "b", "priority": 1.5}, "int_type"),
        (SimulationSpec, {"rtol": -1.0}, "greater_than"),
        (SimulationSpec, {"method": "RK99"}, "literal_error"),
        (SimulationSpec, {"t_end": "10"}, "float_type"),
        (LocationSpec, {"flow": {"x": True}}, "expression_type"),
        (LocationSpec, {"flow": {"x": 1}, "invariant": 3}, "condition_type"),
    ],
)
def test_models_reject_bad_input(model: type, data: dict, kind: str) -> None:
    with pytest.raises(ValidationError) as info:
        model.model_validate(data)  # type: ignore[attr-defined]
    assert [e["type"] for e in info.value.errors()] == [kind]


def test_defaults() -> None:
    doc = SpecDocument.model_validate({"name": "x"})
    assert doc.simulation.t_end == 10.0 and doc.simulation.zeno.jumps == 10
    assert doc.edges == [] and doc.locations is None


def test_model_at_and_allowed_keys() -> None:
    assert model_at(("locations", "q0")) is LocationSpec
    assert model_at(("edges", 3)) is EdgeSpec
    assert model_at(("parameters",)) is None
    assert allowed_keys(("simulation", "zeno")) == ["jumps", "window"]
    assert "locations" in allowed_keys(())
