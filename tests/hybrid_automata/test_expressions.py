"""The entry points of the expression language: numbers and texts accepted, syntax and length
errors, no eval of user text, and the cache of parsed texts."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from hybrid_automata.errors import ExpressionError, ExpressionSyntaxError
from hybrid_automata.expressions import condition_atoms, parse_condition, parse_expression


def test_numbers_are_accepted_directly() -> None:
    assert parse_expression(2.5).sym == 2.5
    assert parse_expression(3).names == frozenset()
    with pytest.raises(ExpressionSyntaxError, match="non-finite"):
        parse_expression(math.inf)
    with pytest.raises(ExpressionSyntaxError, match="expected a number"):
        parse_expression(True)  # type: ignore[arg-type]


@pytest.mark.parametrize("text", ["1 +", "x = 1", "import os", "x; y", ""])
def test_syntax_errors(text: str) -> None:
    with pytest.raises(ExpressionSyntaxError, match=re.escape(f"expression {text!r} does not parse")):
        parse_expression(text, known=["x", "y"])


def test_too_long_expression() -> None:
    with pytest.raises(ExpressionSyntaxError, match="too long"):
        parse_expression("+".join(["x"] * 6000), known=["x"])


def test_non_text_is_rejected() -> None:
    with pytest.raises(ExpressionSyntaxError, match=r"expected an expression as text, got \[1\]"):
        parse_condition([1])  # type: ignore[arg-type]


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
