"""The safe expression language: grammar, functions, NNF conditions, rejections, no eval."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from hybrid_automata.errors import (
    ExpressionError,
    ExpressionSyntaxError,
    ForbiddenExpressionError,
    UnknownFunctionError,
    UnknownSymbolError,
)
from hybrid_automata.expressions import (
    FUNCTIONS,
    RESERVED,
    And,
    Atom,
    Or,
    condition_atoms,
    condition_text,
    evaluate_condition,
    parse_condition,
    parse_expression,
)


def value(text: str, **names: float) -> float:
    args, fn = parse_expression(text, known=list(names)).compile({})
    return float(fn(*[names[a] for a in args]))


def truth(cond: object, **names: float) -> bool:
    def atom_truth(a: Atom) -> bool:
        args, fn = a.s.compile({})
        return a.holds(float(fn(*[names[n] for n in args])))

    return evaluate_condition(cond, atom_truth)  # type: ignore[arg-type]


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


def test_numbers_are_accepted_directly() -> None:
    assert parse_expression(2.5).sym == 2.5
    assert parse_expression(3).names == frozenset()
    with pytest.raises(ExpressionSyntaxError, match="non-finite"):
        parse_expression(math.inf)
    with pytest.raises(ExpressionSyntaxError, match="expected a number"):
        parse_expression(True)  # type: ignore[arg-type]


def test_pi_and_t_are_known_without_declaration() -> None:
    expr = parse_expression("sin(pi*t)", known=[])
    assert expr.names == {"t"}


# -- conditions ----------------------------------------------------------------------------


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


def test_nested_and_or_and_constants() -> None:
    cond = parse_condition("(x > 0 or y > 0) and not (x > 5)", known=["x", "y"])
    assert isinstance(cond, And)
    assert condition_text(cond) == "(x > 0 or y > 0) and x <= 5"
    assert parse_condition("True") == And(()) and parse_condition(True) == And(())
    assert parse_condition("not True") == Or(()) and parse_condition(False) == Or(())
    assert condition_text(And(())) == "true" and condition_text(Or(())) == "false"


def test_atom_holds_with_tolerance() -> None:
    ge = parse_condition("x >= 0", known=["x"])
    gt = parse_condition("x > 0", known=["x"])
    eq = parse_condition("x == 0", known=["x"])
    assert isinstance(ge, Atom) and isinstance(gt, Atom) and isinstance(eq, Atom)
    assert ge.holds(0.0) and not gt.holds(0.0) and eq.holds(0.0)
    assert ge.holds(-1e-10, tol=1e-9) and not ge.holds(-1e-8, tol=1e-9)
    assert gt.holds(-1e-10, tol=1e-9) and not gt.holds(-1e-8, tol=1e-9) and not gt.holds(-1e-10)
    assert eq.holds(1e-10, tol=1e-9) and not eq.holds(1e-8, tol=1e-9)
    ne = parse_condition("x != 0", known=["x"])
    assert isinstance(ne, Atom) and ne.holds(1e-8, tol=1e-9) and not ne.holds(1e-10, tol=1e-9)
    assert ge.negated().kind == "gt" and eq.negated().kind == "ne"


# -- rejections ------------------------------------------------------------------------------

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


@pytest.mark.parametrize("text", ["1 +", "x = 1", "import os", "x; y", ""])
def test_syntax_errors(text: str) -> None:
    with pytest.raises(ExpressionSyntaxError, match=re.escape(f"expression {text!r} does not parse")):
        parse_expression(text, known=["x", "y"])


@pytest.mark.parametrize(
    ("text", "what"),
    [
        ("1/0", "undefined"),
        ("log(0)", "undefined"),
        ("sqrt(-1)", "not a finite real number"),
        ("(-8)**(1/3)", "not a finite real number"),
        ("exp(1000)", "not a finite real number"),
    ],
)
def test_undefined_constants(text: str, what: str) -> None:
    with pytest.raises(ExpressionError, match=re.escape(f"expression {text!r} is {what}")):
        parse_expression(text)


@pytest.mark.parametrize("text", ["10**10**10", "10**-10**10", "(10**200)**200", "9**9**9**9"])
def test_huge_numeric_powers_are_rejected_quickly(text: str) -> None:
    # sympy would otherwise evaluate the exact integer and never finish.
    with pytest.raises(ForbiddenExpressionError, match="a power outside the floating-point range"):
        parse_expression(text)


def test_too_long_expression() -> None:
    with pytest.raises(ExpressionSyntaxError, match="too long"):
        parse_expression("+".join(["x"] * 6000), known=["x"])


def test_non_text_is_rejected() -> None:
    with pytest.raises(ExpressionSyntaxError, match=r"expected an expression as text, got \[1\]"):
        parse_condition([1])  # type: ignore[arg-type]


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


def test_no_eval_of_user_text(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Payloads that would create a file if evaluated are rejected and create nothing."""
    target = tmp_path / "pwned"
    payloads = [
        f"open({str(target)!r}, 'w').write('x')",
        f"__import__('pathlib').Path({str(target)!r}).touch()",
        f"[c for c in ().__class__.__base__.__subclasses__()][0]({str(target)!r})",
        f"(lambda: open({str(target)!r}, 'w'))()",
        f"x if open({str(target)!r}, 'w') else 1",
    ]
    import builtins

    def no_eval(*args: object, **kwargs: object) -> None:
        raise AssertionError("eval/exec called on user text")

    for payload in payloads:
        with pytest.raises(ExpressionError):
            parse_expression(payload, known=["x"])
        with pytest.raises(ExpressionError):
            parse_condition(f"{payload} > 0", known=["x"])
    assert not target.exists()
    # Parsing a valid expression needs neither eval nor exec (compilation is sympy's printer).
    monkeypatch.setattr(builtins, "eval", no_eval)
    expr = parse_expression("sin(x) + 2*x", known=["x"])
    assert expr.names == {"x"}
    cond = parse_condition("0 <= x < 1 or not x > 2", known=["x"])
    assert len(condition_atoms(cond)) == 3


def test_parsed_texts_are_remembered_per_known_names() -> None:
    """A spec loaded again (a campaign loads it per example) is not parsed again; the names
    it may use are part of the key, and a failure is raised every time."""
    first = parse_expression("2*x + y", known=["x", "y"])
    assert parse_expression("2*x + y", known=("y", "x")) is first
    cond = parse_condition("x <= 1 and y > 0", known=["x", "y"])
    assert parse_condition(" x <= 1 and y > 0 ", known=["x", "y"]) is cond
    assert parse_condition("x <= 1 and y > 0") is not cond  # any name: another entry
    for _ in range(2):
        with pytest.raises(ExpressionError, match="unknown name"):
            parse_expression("2*x + y", known=["x"])
