"""The condition tree: rendering of And/Or/constants as text, atoms holding with a tolerance
and their negation."""

from __future__ import annotations

from hybrid_automata.condition_tree import And, Atom, Or, condition_text
from hybrid_automata.expressions import parse_condition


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
