"""Value types shared by the spec models: expressions, conditions, numbers, names."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BeforeValidator, Field, WithJsonSchema
from pydantic_core import PydanticCustomError

__all__ = ["ConditionText", "ExprText", "Name", "Number", "PositiveNumber"]


def _expression_value(value: Any) -> Any:
    if isinstance(value, bool) or not isinstance(value, str | int | float):
        raise PydanticCustomError(
            "expression_type", "expected an expression (text) or a number, got {got}", {"got": repr(value)}
        )
    return value


def _condition_value(value: Any) -> Any:
    if not isinstance(value, str | bool):
        raise PydanticCustomError(
            "condition_type", "expected a condition (text) or true/false, got {got}", {"got": repr(value)}
        )
    return value


#: An expression: text in the safe expression language, or a plain number.
ExprText = Annotated[
    Any,
    BeforeValidator(_expression_value),
    WithJsonSchema(
        {"anyOf": [{"type": "string"}, {"type": "number"}],
         "description": "expression of the safe expression language, or a number"}
    ),
]
#: A condition: a boolean expression, or ``true`` / ``false``.
ConditionText = Annotated[
    Any,
    BeforeValidator(_condition_value),
    WithJsonSchema(
        {"anyOf": [{"type": "string"}, {"type": "boolean"}],
         "description": "condition: comparisons combined with and/or/not, or true/false"}
    ),
]
Number = Annotated[float, Field(strict=True)]
PositiveNumber = Annotated[float, Field(strict=True, gt=0)]
Name = Annotated[str, Field(strict=True, min_length=1)]
