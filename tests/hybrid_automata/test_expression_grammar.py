"""The allow-list of the expression language: exactly the documented functions, each one
evaluating as its math counterpart; reserved names."""

from __future__ import annotations

import math

import pytest

from hybrid_automata.expression_grammar import FUNCTIONS, RESERVED

from .expression_helpers import value

FUNCTION_CASES = {
    "sin": ((0.3,), math.sin(0.3)),
    "cos": ((0.3,), math.cos(0.3)),
    "tan": ((0.3,), math.tan(0.3)),
    "asin": ((0.3,), math.asin(0.3)),
    "acos": ((0.3,), math.acos(0.3)),
    "atan": ((0.3,), math.atan(0.3)),
    "atan2": ((0.3, -0.7), math.atan2(0.3, -0.7)),
    "sinh": ((0.3,), math.sinh(0.3)),
    "cosh": ((0.3,), math.cosh(0.3)),
    "tanh": ((0.3,), math.tanh(0.3)),
    "exp": ((0.3,), math.exp(0.3)),
    "log": ((0.3,), math.log(0.3)),
    "sqrt": ((0.3,), math.sqrt(0.3)),
    "abs": ((-0.3,), 0.3),
    "min": ((0.3, -0.7), -0.7),
    "max": ((0.3, -0.7), 0.3),
    "sign": ((-0.3,), -1.0),
}


def test_function_table_is_exactly_the_documented_set() -> None:
    assert set(FUNCTIONS) == set(FUNCTION_CASES)
    assert {"pi", "t"} <= RESERVED and set(FUNCTIONS) <= RESERVED


@pytest.mark.parametrize("name", sorted(FUNCTION_CASES))
def test_every_function_on_variables(name: str) -> None:
    args, expected = FUNCTION_CASES[name]
    names = {f"a{i}": v for i, v in enumerate(args)}
    text = f"{name}({', '.join(names)})"
    assert value(text, **names) == pytest.approx(expected, rel=1e-14)
