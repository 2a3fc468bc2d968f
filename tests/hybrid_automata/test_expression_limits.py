"""Expressions too deep, too long or with out-of-range numbers: a clear ``ExpressionError``,
never a ``RecursionError`` (from ``ast.parse``, the translator or sympy) or a ``ValueError``."""

from __future__ import annotations

import pytest

from hybrid_automata.errors import ExpressionError
from hybrid_automata.expressions import (
    MAX_EXPRESSION_DEPTH,
    MAX_EXPRESSION_LENGTH,
    check_with_constants,
    parse_condition,
    parse_expression,
)

DEEP = [
    "-" * 1000 + "x",  # unary chain
    "x**" * 1000 + "x",  # power tower
    "sin(" * 200 + "x" + ")" * 200,
    "(" * 300 + "x" + ")" * 300,
    "+".join(["x"] * 4999),  # under the length limit, too deep for Python's parser
]


@pytest.mark.parametrize("text", DEEP, ids=["unary", "power", "calls", "parens", "sum4999"])
def test_deep_expressions_are_rejected(text: str) -> None:
    assert len(text) <= MAX_EXPRESSION_LENGTH
    with pytest.raises(ExpressionError, match=r"nested too deeply|too many nested parentheses"):
        parse_expression(text, ["x"])


def test_deep_not_chain_is_rejected() -> None:
    with pytest.raises(ExpressionError, match="nested too deeply"):
        parse_condition("not " * 1000 + "x > 0", ["x"])


def test_long_flat_chains_are_one_level() -> None:
    expr = parse_expression(" + ".join(f"{k}*x" for k in range(1, 400)), ["x"])
    args, fn = expr.compile({})
    assert args == ("x",) and fn(1.0) == pytest.approx(sum(range(1, 400)))
    assert parse_expression("x*" * 300 + "x", ["x"]).compile({})[1](1.0) == 1.0
    assert parse_expression("x - 1 - 2 - 3", ["x"]).compile({})[1](10.0) == 4.0
    assert parse_expression("x / 2 / 5 * 3", ["x"]).compile({})[1](10.0) == pytest.approx(3.0)


def test_nesting_at_the_limit_parses_and_compiles() -> None:
    text = "sin(" * (MAX_EXPRESSION_DEPTH - 2) + "x" + ")" * (MAX_EXPRESSION_DEPTH - 2)
    args, fn = parse_expression(text, ["x"]).compile({})
    assert args == ("x",) and abs(fn(0.5)) < 1


def test_too_long_expression_names_its_length() -> None:
    with pytest.raises(ExpressionError, match=f"too long .*at most {MAX_EXPRESSION_LENGTH}"):
        parse_expression("x+" * MAX_EXPRESSION_LENGTH + "x", ["x"])


@pytest.mark.parametrize("text", ["9" * 4000 + "*x", "10**300*10**300*x", "x > " + "9" * 400])
def test_numbers_outside_the_float_range_are_rejected(text: str) -> None:
    with pytest.raises(ExpressionError, match="outside the floating-point range"):
        if ">" in text:
            parse_condition(text, ["x"])
        else:
            parse_expression(text, ["x"])


def test_a_condition_dividing_by_zero_is_undefined() -> None:
    with pytest.raises(ExpressionError, match="undefined"):
        parse_condition("x >= 1/0", ["x"])


def test_constants_are_checked_after_substitution() -> None:
    expr = parse_expression("x/(a-b)", ["x", "a", "b"])
    check_with_constants(expr, {"a": 1.0, "b": 2.0})  # fine
    with pytest.raises(ExpressionError, match=r"'x/\(a-b\)' is undefined with a = 1, b = 1"):
        check_with_constants(expr, {"a": 1.0, "b": 1.0})
    with pytest.raises(ExpressionError, match=r"'log\(-k\)' is not a finite real number with k = 2"):
        check_with_constants(parse_expression("log(-k)", ["k"]), {"k": 2.0})
    with pytest.raises(ExpressionError, match=r"never a real number with k = 2"):
        check_with_constants(parse_expression("x + sqrt(-k)", ["x", "k"]), {"k": 2.0})
    check_with_constants(parse_expression("log(k)", ["k"]), {"k": 2.0})
