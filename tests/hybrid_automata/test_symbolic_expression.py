"""Expression: its names, substitution of parameters and vectorised compilation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.expressions import parse_expression

from .expression_helpers import value


def test_min_max_take_several_arguments_and_vectorise() -> None:
    assert value("min(a, b, c, d)", a=3, b=-1, c=2, d=0) == -1
    assert value("max(a, b, c)", a=3, b=-1, c=2) == 3
    args, fn = parse_expression("sin(x) + x*t", known=["x"]).compile({})
    assert args == ("t", "x")
    out = fn(np.array([0.0, 1.0]), np.array([0.5, 2.0]))
    np.testing.assert_allclose(out, [math.sin(0.5), math.sin(2.0) + 2.0], rtol=1e-15)


def test_parameters_are_substituted_at_compile_time() -> None:
    expr = parse_expression("-g*m + v", known=["g", "m", "v"])
    assert expr.names == {"g", "m", "v"}
    args, fn = expr.compile({"g": 9.81, "m": 2.0})
    assert args == ("v",)
    assert fn(1.0) == pytest.approx(1.0 - 19.62)
