"""Value checks: constant expressions that are undefined or not finite real numbers."""

from __future__ import annotations

import re

import pytest

from hybrid_automata.errors import ExpressionError
from hybrid_automata.expressions import parse_expression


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
