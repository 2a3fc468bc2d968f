"""The condition tree: rendering of And/Or/constants as text, atoms holding with a tolerance
and their negation."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from hybrid_automata.condition_tree import (
    And,
    Atom,
    Condition,
    Or,
    condition_text,
    decided_condition,
    evaluate_condition,
    evaluate_condition_decided_first,
)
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


_ATOMS = [parse_condition(f"x{i} >= 0", known=[f"x{i}"]) for i in range(4)]


def _trees(depth: int = 3) -> st.SearchStrategy[Condition]:
    leaves = st.sampled_from(_ATOMS)
    return st.recursive(
        leaves,
        lambda kids: st.one_of(st.lists(kids, max_size=3).map(lambda c: And(tuple(c))),
                               st.lists(kids, max_size=3).map(lambda c: Or(tuple(c)))),
        max_leaves=8,
    )


@given(_trees(), st.lists(st.sampled_from([True, False, None]), min_size=4, max_size=4),
       st.lists(st.booleans(), min_size=4, max_size=4))
def test_the_decided_pass_agrees_with_the_full_evaluation(
    cond: Condition, known_values: list[bool | None], hidden: list[bool]
) -> None:
    """Where the known atoms decide a tree, the full evaluation (any truths consistent with
    them) gives the same; the two-pass evaluation always equals the full one."""
    index = {id(a): i for i, a in enumerate(_ATOMS)}

    def known(a: Atom) -> bool | None:
        return known_values[index[id(a)]]

    def truth(a: Atom) -> bool:
        k = known(a)
        return hidden[index[id(a)]] if k is None else k

    decided = decided_condition(cond, known)
    full = evaluate_condition(cond, truth)
    if decided is not None:
        assert decided == full
    assert evaluate_condition_decided_first(cond, known, truth) == full


def test_a_clearly_false_conjunct_spares_the_costly_truths() -> None:
    """The ball's guard after the bounce: ``x <= 0`` on its band (undecided), ``v < 0``
    clearly false: the conjunction is false without the slope work of the first atom."""
    cond = parse_condition("x <= 0 and v < 0", known=["x", "v"])
    assert isinstance(cond, And)
    on_band, _ = cond.children  # and v < 0

    def known(a: Atom) -> bool | None:
        return None if a is on_band else False

    def costly(a: Atom) -> bool:
        raise AssertionError(f"the truth of {a.text!r} was computed")

    assert evaluate_condition_decided_first(cond, known, costly) is False
    assert decided_condition(And(()), known) is True and decided_condition(Or(()), known) is False
