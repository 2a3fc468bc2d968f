"""Tests of the symbolic classification of kinematic states, γ and α."""

from __future__ import annotations

import itertools
from collections import Counter

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings

from singularity_avoidance.chain import PlanarChain, UnknownJointError
from singularity_avoidance.davies import SingularSecondaryError
from singularity_avoidance.states import (
    KinematicState,
    StateType,
    alpha,
    classify,
    classify_type,
    gamma,
    secondary_determinant,
    secondary_sets,
)
from singularity_avoidance.symbolic import symbolic_determinant

from .sa_strategies import chains_and_postures

x, y, phi, q1, q2, q3, a1, a2 = sp.symbols("x y phi q1 q2 q3 a1 a2", real=True)


def _equal_up_to_sign(expr: sp.Expr, expected: sp.Expr) -> bool:
    return sp.simplify(expr - expected) == 0 or sp.simplify(expr + expected) == 0


@pytest.fixture
def table(chain_2p4r: PlanarChain) -> dict[frozenset[str], object]:
    return {frozenset(s.secondary): s for s in classify(chain_2p4r, ["q1", "q2", "q3"])}


@pytest.mark.parametrize(
    ("secondary", "expected", "kind", "depends"),
    [
        (("q1", "q2", "q3"), a1 * a2 * sp.sin(q2), "initial", ("q2",)),
        (("y", "q1", "q3"), a1 * sp.sin(phi + q1) + a2 * sp.sin(phi + q1 + q2), "type1",
         ("phi", "q1", "q2")),
        (("x", "q1", "q2"), a1 * sp.cos(phi + q1), "type2", ("phi", "q1")),
        (("x", "y", "phi"), sp.Integer(1), "type3", ()),
        (("phi", "q2", "q3"), a1 * a2 * sp.sin(q2), "equivalent", ("q2",)),
        (("phi", "q1", "q2"), sp.Integer(0), "always_singular", ()),
    ],
)
def test_paper_states(table: dict, secondary: tuple[str, ...], expected: sp.Expr, kind: str,
                      depends: tuple[str, ...]) -> None:
    row = table[frozenset(secondary)]
    assert _equal_up_to_sign(row.determinant, expected)
    assert row.determinant == expected  # the documented convention gives the paper's sign
    assert row.type == kind
    assert row.depends_on == depends


def test_paper_counts(table: dict) -> None:
    assert len(table) == 20
    assert Counter(str(r.type) for r in table.values()) == {
        "initial": 1, "equivalent": 1, "type1": 6, "type2": 4, "type3": 4,
        "always_singular": 4,
    }
    # always singular exactly when the set holds both phi and q1 (same axis)
    singular = {s for s, r in table.items() if r.type == StateType.ALWAYS_SINGULAR}
    assert singular == {s for s in table if {"phi", "q1"} <= s}


def test_determinants_print_as_in_the_paper(table: dict) -> None:
    assert str(table[frozenset({"q1", "q2", "q3"})].determinant) == "a1*a2*sin(q2)"
    assert str(table[frozenset({"x", "q1", "q2"})].determinant) == "a1*cos(phi + q1)"
    assert table[frozenset({"q1", "q2", "q3"})].latex == r"a_{1} a_{2} \sin{\left(q_{2} \right)}"


def test_initial_set_order_does_not_matter(chain_2p4r: PlanarChain) -> None:
    rows = classify(chain_2p4r, ["q3", "q1", "q2"])
    assert [r.secondary for r in rows if r.type == StateType.INITIAL] == [("q1", "q2", "q3")]


def test_initial_set_must_be_valid(chain_2p4r: PlanarChain) -> None:
    with pytest.raises(UnknownJointError, match="unknown joint 'q7'"):
        classify(chain_2p4r, ["q1", "q2", "q7"])
    with pytest.raises(SingularSecondaryError, match="identically zero"):
        classify(chain_2p4r, ["phi", "q1", "q2"])


@pytest.mark.parametrize(
    ("depends", "zero", "kind"),
    [
        ({"q2"}, False, "equivalent"),
        ({"q2", "phi"}, False, "type1"),
        ({"phi"}, False, "type2"),
        (set(), False, "type3"),
        (set(), True, "always_singular"),
    ],
)
def test_classify_type_rules(depends: set[str], zero: bool, kind: str) -> None:
    assert classify_type(sorted(depends), zero, ["q2"]) == kind


def test_proper_subset_of_initial_dependence_is_type1() -> None:
    assert classify_type(["q2"], False, ["q2", "q3"]) == StateType.TYPE1


def test_two_revolutes_on_one_axis_are_always_singular() -> None:
    chain = PlanarChain.from_dict({
        "joints": [
            {"name": "a", "type": "revolute"},
            {"name": "b", "type": "revolute"},
            {"name": "c", "type": "revolute", "offset": 1.0},
            {"name": "d", "type": "revolute", "offset": [0.0, 2.0]},
        ],
        "initial": {"a": 0.1, "b": 0.2, "c": 0.3, "d": 0.4},
    })
    rows = {r.secondary: r for r in classify(chain, ["b", "c", "d"])}
    assert rows[("a", "b", "c")].type == StateType.ALWAYS_SINGULAR
    assert rows[("a", "c", "d")].type == StateType.EQUIVALENT
    assert str(rows[("b", "c", "d")].determinant) == "a1*d1_y*cos(c)"


@settings(max_examples=15, deadline=None)
@given(chains_and_postures(max_joints=5))
def test_numeric_det_equals_symbolic(case: tuple[PlanarChain, np.ndarray]) -> None:
    chain, q = case
    symbols = [sp.Symbol(n, real=True) for n in (*chain.names, *chain.parameters)]
    values = [*q, *chain.parameters.values()]
    for secondary in secondary_sets(chain):
        det = symbolic_determinant(chain, secondary)
        symbolic = float(sp.lambdify(symbols, det, modules="math")(*values))
        numeric = secondary_determinant(chain, secondary, q)
        assert abs(numeric) == pytest.approx(abs(symbolic), rel=1e-9, abs=1e-9)


def test_secondary_sets_are_all_triples(chain_2p4r: PlanarChain) -> None:
    sets = secondary_sets(chain_2p4r)
    assert sets == list(itertools.combinations(chain_2p4r.names, 3))


def test_gamma_and_alpha(chain_2p4r: PlanarChain) -> None:
    q_sv = chain_2p4r.posture({"q2": 0.78})
    q = chain_2p4r.initial_posture
    expected = np.sin(1.2) / np.sin(0.78)
    assert gamma(chain_2p4r, ["q1", "q2", "q3"], q, q_sv) == pytest.approx(expected)
    assert alpha(chain_2p4r, ["q1", "q2", "q3"], q, q_sv) == pytest.approx(1 / expected)
    state = KinematicState.build(chain_2p4r, "q0", ["q1", "q2", "q3"], {"q2": 0.78})
    assert state.gamma(q_sv) == pytest.approx(1.0)
    assert state.gamma(chain_2p4r.posture({"q2": -1.2})) == pytest.approx(expected)
    assert state.alpha(chain_2p4r.posture({"q2": 0.0})) == float("inf")


def test_gamma_of_type1_state(chain_2p4r: PlanarChain) -> None:
    state = KinematicState.build(chain_2p4r, "q1", ["y", "q1", "q3"],
                                 {"phi": 0.0, "q1": 0.5, "q2": 0.0})
    q = chain_2p4r.initial_posture
    expected = (2.5 * np.sin(0.3) + 2.0 * np.sin(1.5)) / (4.5 * np.sin(0.5))
    assert state.gamma(q) == pytest.approx(expected)


def test_singular_vicinity_raises(chain_2p4r: PlanarChain) -> None:
    with pytest.raises(SingularSecondaryError, match=r"state 'q0'.*q2=0"):
        KinematicState.build(chain_2p4r, "q0", ["q1", "q2", "q3"], {"q2": 0.0})


def test_numeric_determinant_is_exactly_zero_within_rounding() -> None:
    from singularity_avoidance.states import numeric_determinant

    a = np.array([0.3, -1.7, 2.2])
    b = np.array([1.1, 0.4, -0.9])
    collinear = np.column_stack([a, b, (1 / 3) * a + np.sqrt(2) * b])  # rank 2, det rounds to ~1e-16
    assert numeric_determinant(collinear) == 0.0
    regular = np.column_stack([a, b, np.cross(a, b) * 1e-6])  # small but well above rounding
    assert numeric_determinant(regular) == pytest.approx(np.linalg.det(regular), rel=1e-12)
    assert numeric_determinant(regular) != 0.0
