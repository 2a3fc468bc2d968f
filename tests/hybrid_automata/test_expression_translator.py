"""The translator: arithmetic, comparisons as signed atoms, negation normal form, and the
specific rejection of every construct outside the allow-list."""

from __future__ import annotations

import math
import re

import pytest

from hybrid_automata.condition_tree import And, Atom, Or, condition_atoms, condition_text
from hybrid_automata.errors import (
    ExpressionSyntaxError,
    ForbiddenExpressionError,
    UnknownFunctionError,
    UnknownSymbolError,
)
from hybrid_automata.expressions import parse_condition, parse_expression

from .expression_helpers import truth, value


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("1 + 2*3 - 4/8", 6.5),
        ("2**3**2", 512.0),
        ("-x**2", -9.0),
        ("+x - -1", 4.0),
        ("(x + 1) * (x - 1)", 8.0),
        ("1e-3 * x", 3e-3),
        ("2*pi", 2 * math.pi),
        ("t + x", 3.5),
    ],
)
def test_arithmetic(text: str, expected: float) -> None:
    assert value(text, x=3.0, t=0.5) == pytest.approx(expected, rel=1e-15)


def test_pi_and_t_are_known_without_declaration() -> None:
    expr = parse_expression("sin(pi*t)", known=[])
    assert expr.names == {"t"}


@pytest.mark.parametrize(
    ("text", "kind", "s_at_x2"),
    [
        ("x >= 1", "ge", 1.0),
        ("x > 1", "gt", 1.0),
        ("x <= 1", "ge", -1.0),
        ("x < 1", "gt", -1.0),
        ("x == 1", "eq", 1.0),
        ("x != 1", "ne", 1.0),
    ],
)
def test_comparison_atoms_are_positive_where_they_hold(text: str, kind: str, s_at_x2: float) -> None:
    cond = parse_condition(text, known=["x"])
    assert isinstance(cond, Atom)
    assert cond.kind == kind
    assert cond.text == text
    _args, fn = cond.s.compile({})
    assert float(fn(2.0)) == s_at_x2


def test_chained_comparison_is_a_conjunction() -> None:
    cond = parse_condition("0 <= x < 1", known=["x"])
    assert isinstance(cond, And)
    assert [a.text for a in condition_atoms(cond)] == ["0 <= x", "x < 1"]
    assert truth(cond, x=0.0) and truth(cond, x=0.5)
    assert not truth(cond, x=1.0) and not truth(cond, x=-0.1)


def test_not_and_or_go_to_negation_normal_form() -> None:
    cond = parse_condition("not (x > 0 and y <= 1)", known=["x", "y"])
    assert isinstance(cond, Or)
    assert [(a.kind, a.text) for a in condition_atoms(cond)] == [("ge", "x <= 0"), ("gt", "y > 1")]
    assert condition_text(cond) == "x <= 0 or y > 1"
    chained = parse_condition("not (0 <= x < 1)", known=["x"])
    assert isinstance(chained, Or)
    assert [a.text for a in condition_atoms(chained)] == ["0 > x", "x >= 1"]
    double = parse_condition("not not (x >= 0 or y == 2)", known=["x", "y"])
    assert isinstance(double, Or)
    assert [a.kind for a in condition_atoms(double)] == ["ge", "eq"]
    for x in (-1.0, 0.0, 0.5, 1.0, 2.0):
        for y in (0.0, 1.0, 2.0):
            assert truth(cond, x=x, y=y) == (not (x > 0 and y <= 1))
            assert truth(chained, x=x, y=y) == (not (0 <= x < 1))


FORBIDDEN = [
    ("x.real", "attribute access", "x.real"),
    ("x.__class__", "attribute access", "x.__class__"),
    ("x[0]", "subscripting", "x[0]"),
    ("lambda: 1", "a lambda", "lambda: 1"),
    ("[a for a in x]", "a comprehension", "[a for a in x]"),
    ("{a: 1 for a in x}", "a comprehension", "{a: 1 for a in x}"),
    ("sum(a for a in x)", "", ""),  # unknown function, checked below
    ("__x + 1", "the name '__x'", "__x"),
    ("__import__('os')", "the name '__import__'", "__import__"),
    ("max(x, key=1)", "a keyword argument", "key=1"),
    ("'abc'", "the constant 'abc'", "'abc'"),
    ("x ^ 2", "the operator '^'", "x ^ 2"),
    ("x & 1", "the operator '&'", "x & 1"),
    ("~x", "the operator '~'", "~x"),
    ("(x := 1)", "an assignment expression", "x := 1"),
    ("f'{x}'", "an f-string", "f'{x}'"),
    ("x if x else 1", "a conditional expression", "x if x else 1"),
    ("(x, 1)", "a tuple", "(x, 1)"),
    ("sin", "the function 'sin' used without a call", "sin"),
    ("x.sin(1)", "calling anything but a plain function name", "x.sin"),
    ("max(*x)", "a starred argument", "max(*x)"),
    ("x < 1", "a comparison or logical operator", "x < 1"),
    ("not x", "'not' inside an arithmetic expression", "not x"),
    ("None", "the constant None", "None"),
    ("True + 1", "the constant True", "True"),
]


@pytest.mark.parametrize(("text", "what", "part"), [c for c in FORBIDDEN if c[1]])
def test_forbidden_constructs_name_expression_and_part(text: str, what: str, part: str) -> None:
    with pytest.raises(ForbiddenExpressionError) as info:
        parse_expression(text, known=["x"], where="location 'a' flow 'x'")
    msg = str(info.value)
    assert msg.startswith("location 'a' flow 'x': ")
    assert f"expression {text!r}" in msg
    assert what in msg and "is not allowed" in msg
    assert f"(offending part: {part!r})" in msg


@pytest.mark.parametrize("text", ["foo(x)", "open('/tmp/x', 'w')", "eval('1')", "sum(a for a in x)"])
def test_unknown_functions_list_the_allowed_ones(text: str) -> None:
    with pytest.raises(UnknownFunctionError) as info:
        parse_expression(text, known=["x"], where="guard")
    fname = text.split("(")[0]
    msg = str(info.value)
    assert msg.startswith(f"guard: expression {text!r}: unknown function {fname!r}")
    assert "allowed functions: abs, acos, asin, atan, atan2, cos, cosh, exp, log, max, min, sign, sin," in msg


def test_unknown_name_lists_known_names() -> None:
    with pytest.raises(UnknownSymbolError) as info:
        parse_expression("x + q", known=["x", "g"], where="edge 0 reset 'v'")
    assert str(info.value) == (
        "edge 0 reset 'v': expression 'x + q': unknown name 'q'; known names: g, pi, t, x"
    )
    # ``known=None`` accepts any name (checked later against the automaton).
    assert parse_expression("x + q").names == {"x", "q"}


def test_wrong_argument_count() -> None:
    with pytest.raises(ExpressionSyntaxError, match=r"expression 'atan2\(x\)': atan2\(\) takes 2 argument"):
        parse_expression("atan2(x)", known=["x"])
    with pytest.raises(ExpressionSyntaxError, match=r"sin\(\) takes 1 argument\(s\), got 2"):
        parse_expression("sin(x, x)", known=["x"])
    with pytest.raises(ExpressionSyntaxError, match=r"min\(\) takes 2 or 3 or more argument\(s\), got 1"):
        parse_expression("min(x)", known=["x"])


@pytest.mark.parametrize("text", ["10**10**10", "10**-10**10", "(10**200)**200", "9**9**9**9"])
def test_huge_numeric_powers_are_rejected_quickly(text: str) -> None:
    # sympy would otherwise evaluate the exact integer and never finish.
    with pytest.raises(ForbiddenExpressionError, match="a power outside the floating-point range"):
        parse_expression(text)


@pytest.mark.parametrize(
    "text",
    ["x + 1", "sin(x)", "x"],
)
def test_arithmetic_where_condition_expected(text: str) -> None:
    with pytest.raises(ExpressionSyntaxError, match=re.escape(f"got the arithmetic expression {text!r}")):
        parse_condition(text, known=["x"])


def test_condition_rejections_are_specific() -> None:
    with pytest.raises(ForbiddenExpressionError, match=r"offending part: 'x\.y'"):
        parse_condition("x.y > 0", known=["x"])
    with pytest.raises(UnknownSymbolError, match="unknown name 'zz'"):
        parse_condition("x > 0 and zz < 1", known=["x"])
    with pytest.raises(ForbiddenExpressionError, match="a lambda"):
        parse_condition("(lambda: 1) > 0", known=["x"])
