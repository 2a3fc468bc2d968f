"""Helpers of the expression tests: an expression's value and a condition's truth at given
values of its names."""

from __future__ import annotations

from hybrid_automata.condition_tree import Atom, evaluate_condition
from hybrid_automata.expressions import parse_expression


def value(text: str, **names: float) -> float:
    args, fn = parse_expression(text, known=list(names)).compile({})
    return float(fn(*[names[a] for a in args]))


def truth(cond: object, **names: float) -> bool:
    def atom_truth(a: Atom) -> bool:
        args, fn = a.s.compile({})
        return a.holds(float(fn(*[names[n] for n in args])))

    return evaluate_condition(cond, atom_truth)  # type: ignore[arg-type]
