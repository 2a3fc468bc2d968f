"""docs/robot-plugin.md documents every field of the plug-in's sections, and its YAML
examples are valid."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from pydantic import BaseModel

from singularity_avoidance.chain import EndEffectorSpec, JointSpec, RobotSection
from singularity_avoidance.config import AvoidanceSpec, ManeuverSpec, RecoverySpec
from singularity_avoidance.spec import StateSpec
from singularity_avoidance.task import MoveSpec, TaskSpec

DOC = (Path(__file__).resolve().parents[2] / "docs" / "robot-plugin.md").read_text(encoding="utf-8")

#: model -> how the doc's tables name its fields (``prefix`` + field name).
MODELS: list[tuple[type[BaseModel], str]] = [
    (RobotSection, ""),
    (JointSpec, "joints[]."),
    (EndEffectorSpec, "end_effector."),
    (StateSpec, "states.<name>."),
    (TaskSpec, "task."),
    (MoveSpec, "moves[]."),
    (AvoidanceSpec, ""),
    (ManeuverSpec, "maneuver."),
    (RecoverySpec, "recovery."),
]


def _table_keys() -> set[str]:
    keys: set[str] = set()
    for line in DOC.splitlines():
        if line.startswith("| `"):
            keys.update(re.findall(r"`([^`]+)`", line.split("|")[1]))
    return keys


@pytest.mark.parametrize(("model", "prefix"), MODELS, ids=[m.__name__ for m, _ in MODELS])
def test_every_field_has_a_table_row(model: type[BaseModel], prefix: str) -> None:
    keys = _table_keys()
    def documented(name: str) -> bool:  # a row of its own, or rows of its sub-fields
        return name in keys or any(k.startswith((f"{name}.", f"{name}[].")) for k in keys)

    missing = [f for f in model.model_fields if not documented(f"{prefix}{f}")]
    assert not missing, f"{model.__name__}: fields without a row in docs/robot-plugin.md: {missing}"


def _yaml_block(section: str) -> Any:
    for block in re.findall(r"```yaml\n(.*?)```", DOC, flags=re.S):
        data = yaml.safe_load(block)
        if isinstance(data, dict) and section in data:
            return data[section]
    raise AssertionError(f"no yaml example of {section}:")


def test_the_examples_are_valid() -> None:
    RobotSection.model_validate(_yaml_block("robot"))
    for state in _yaml_block("states").values():
        StateSpec.model_validate(state)
    TaskSpec.model_validate(_yaml_block("task"))
    AvoidanceSpec.model_validate(_yaml_block("avoidance"))
