"""Boolean conditions in negation normal form: the tree of :class:`And`, :class:`Or` and
:class:`Atom` leaves ``s >= 0`` (``> 0``, ``== 0``, ``!= 0``), and the walks over it
(atoms, evaluation, text)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from .symbolic_expression import Expression

__all__ = [
    "And",
    "Atom",
    "AtomKind",
    "Condition",
    "Or",
    "condition_atoms",
    "condition_text",
    "decided_condition",
    "evaluate_condition",
    "evaluate_condition_decided_first",
]

AtomKind = Literal["ge", "gt", "eq", "ne"]
_NEGATED: dict[str, AtomKind] = {"ge": "gt", "gt": "ge", "eq": "ne", "ne": "eq"}


@dataclass(frozen=True)
class Atom:
    """A leaf of a condition: ``s >= 0`` (``ge``), ``s > 0`` (``gt``), ``s == 0`` or ``s != 0``.

    ``text`` is the human-readable comparison (e.g. ``x <= 0``). The atom's signed function
    ``s`` is positive on the side where the comparison holds.
    """

    s: Expression
    kind: AtomKind
    text: str

    def negated(self) -> Atom:
        return Atom(self.s, _NEGATED[self.kind], f"not ({self.text})")

    def holds(self, value: float, tol: float = 0.0) -> bool:
        """Whether the atom holds when ``s == value``; ``tol`` widens the boundary.

        ``ge``/``gt`` hold for ``s >= -tol`` / ``s > -tol`` (``tol = 0``: the exact test),
        ``eq`` for ``|s| <= tol``; ``ne`` keeps its strict form ``|s| > tol``.
        """
        if self.kind == "ge":
            return value >= -tol
        if self.kind == "gt":
            return value > -tol
        if self.kind == "eq":
            return abs(value) <= tol
        return abs(value) > tol


@dataclass(frozen=True)
class And:
    """Conjunction of conditions (empty: true)."""

    children: tuple[Condition, ...]


@dataclass(frozen=True)
class Or:
    """Disjunction of conditions (empty: false)."""

    children: tuple[Condition, ...]


Condition = Atom | And | Or
"""A boolean condition in negation normal form."""


def condition_atoms(cond: Condition) -> list[Atom]:
    """Every atom of ``cond``, in order of appearance (duplicates kept)."""
    if isinstance(cond, Atom):
        return [cond]
    out: list[Atom] = []
    for c in cond.children:
        out.extend(condition_atoms(c))
    return out


def evaluate_condition(cond: Condition, truth: Callable[[Atom], bool]) -> bool:
    """Evaluate ``cond`` given a truth function for its atoms (short-circuit)."""
    if isinstance(cond, Atom):
        return truth(cond)
    if isinstance(cond, And):
        return all(evaluate_condition(c, truth) for c in cond.children)
    return any(evaluate_condition(c, truth) for c in cond.children)


def decided_condition(cond: Condition, known: Callable[[Atom], bool | None]) -> bool | None:
    """Kleene's three-valued evaluation: ``cond``'s truth where the atoms ``known`` decides
    (``True``/``False``) settle it, else ``None``. A conjunction is false once one child is,
    whatever the undecided ones; a disjunction true once one is (short-circuit)."""
    if isinstance(cond, Atom):
        return known(cond)
    stop = not isinstance(cond, And)  # the value that settles this node
    result: bool | None = not stop
    for c in cond.children:
        value = decided_condition(c, known)
        if value is stop:
            return stop
        if value is None:
            result = None
    return result


def evaluate_condition_decided_first(
    cond: Condition, known: Callable[[Atom], bool | None], truth: Callable[[Atom], bool]
) -> bool:
    """:func:`evaluate_condition` with ``truth``, after a pass with the cheaper ``known``
    (``None`` where it cannot tell; where it tells, it must agree with ``truth``): the costly
    truths are computed only when the decided atoms leave ``cond`` open."""
    decided = decided_condition(cond, known)
    return decided if decided is not None else evaluate_condition(cond, truth)


def condition_text(cond: Condition) -> str:
    """A readable rendering of ``cond`` in the expression language."""
    if isinstance(cond, Atom):
        return cond.text
    if not cond.children:
        return "true" if isinstance(cond, And) else "false"
    joiner = " and " if isinstance(cond, And) else " or "
    parts = []
    for c in cond.children:
        text = condition_text(c)
        parts.append(f"({text})" if isinstance(c, And | Or) and len(c.children) > 1 else text)
    return joiner.join(parts)
