"""Locations and edges built from expression strings (used by the spec loader and by Python users).

:func:`location_from_text` and :func:`edge_from_text` parse each flow, invariant, algebraic
definition, guard and reset; the names they use are checked when the automaton is built.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from .components import Edge, Location
from .expressions import parse_condition, parse_expression

__all__ = ["edge_from_text", "location_from_text"]


def location_from_text(
    name: str,
    flow: Mapping[str, str | float],
    invariant: str | bool = True,
    *,
    algebraic: Mapping[str, str | float] | None = None,
    max_step: float | None = None,
    known: Iterable[str] | None = None,
) -> Location:
    """Build a :class:`Location` from expression strings (checked when the automaton is built)."""
    where = f"location {name!r}"
    return Location(
        name=name,
        flow={v: parse_expression(e, known, f"{where} flow {v!r}") for v, e in flow.items()},
        invariant=parse_condition(invariant, known, f"{where} invariant"),
        algebraic={
            z: parse_expression(e, None, f"{where} algebraic {z!r}") for z, e in (algebraic or {}).items()
        },
        max_step=max_step,
    )


def edge_from_text(
    source: str,
    target: str,
    label: str | None = None,
    guard: str | bool = True,
    reset: Mapping[str, str | float] | None = None,
    priority: int = 0,
) -> Edge:
    """Build an :class:`Edge` from expression strings (checked when the automaton is built)."""
    where = f"edge {source} -> {target}"
    return Edge(
        source=source,
        target=target,
        label=label,
        guard=parse_condition(guard, None, f"{where} guard"),
        reset={v: parse_expression(e, None, f"{where} reset {v!r}") for v, e in (reset or {}).items()},
        priority=priority,
    )
