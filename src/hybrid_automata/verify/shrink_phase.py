"""A campaign's second phase: shrink each refuted property's reported counterexample only.

The report keeps, for a refuted property, the counterexample of its lowest failing batch
(:func:`~.campaign.merge_results`). Shrinking inside every unit would shrink the first
failure of every failing batch, and all but one of those shrinks would be thrown away. So the
units search without shrinking (``WorkUnit.shrink=False``: each failing property's result
holds its first failing example as drawn), and a :class:`ShrinkUnit` per refuted property
then shrinks the example of its lowest failing batch, exactly as that unit would have:
hypothesis replays the example with the batch's seed and shrinks it
(:func:`~.joint_search.failed_result`). The shrink units are independent, plain picklable
data, run by :func:`run_shrink` on the same executor as the units, so the shrinks of
different properties run in parallel.

The counterexamples are the ones an in-unit shrink gives; ``shrinks`` counts the runs of the
one shrink that is reported.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from .properties import PropertyResult
from .runs import Values, simulations_made
from .search import SearchResult

if TYPE_CHECKING:
    from .campaign import WorkUnit

__all__ = ["ShrinkScheduler", "ShrinkUnit", "run_shrink", "shrink_units", "with_shrunk"]


@dataclass(frozen=True)
class ShrinkUnit:
    """Shrink property ``prop`` (its index in the plan) from ``found``, the first failure of
    the batch of ``unit``. Picklable."""

    unit: WorkUnit
    prop: int
    found: SearchResult

    @property
    def batch(self) -> int:
        return self.unit.batch


def shrink_units(
    units: Sequence[WorkUnit], results: Sequence[Sequence[SearchResult] | None]
) -> list[ShrinkUnit]:
    """One :class:`ShrinkUnit` per property refuted in some unit (``results`` aligned with
    ``units``; ``None`` for a unit that failed): its lowest failing batch, in property order."""
    lowest: dict[int, tuple[WorkUnit, SearchResult]] = {}
    for unit, found in sorted(zip(units, results, strict=True), key=lambda p: p[0].batch):
        if found is None:
            continue
        for i, result in enumerate(found):
            if not result.holds and result.counterexample is not None and i not in lowest:
                lowest[i] = (unit, result)
    return [ShrinkUnit(unit, i, result) for i, (unit, result) in sorted(lowest.items())]


class ShrinkScheduler:
    """Decides each refuted property's :class:`ShrinkUnit` as soon as the units' results
    allow, while other units still run: property ``i`` is decided once some batch ``b``
    refutes it and every batch below ``b`` is done (holding it, or failed as a unit). The
    units decided are those of :func:`shrink_units` over all results."""

    def __init__(self, units: Sequence[WorkUnit]) -> None:
        self._units = sorted(units, key=lambda u: u.batch)
        self._done: dict[int, list[SearchResult] | None] = {}
        self._decided: set[int] = set()

    def unit_done(self, unit: WorkUnit, results: list[SearchResult] | None) -> list[ShrinkUnit]:
        """Record ``unit``'s results (``None``: the unit failed) and return the shrink units
        decided by them, in property order."""
        self._done[unit.batch] = results
        prefix = self._prefix()
        found = shrink_units(prefix, [self._done[u.batch] for u in prefix])
        fresh = [t for t in found if t.prop not in self._decided]
        self._decided.update(t.prop for t in fresh)
        return fresh

    def _prefix(self) -> list[WorkUnit]:
        """The units done so far with every lower batch done too."""
        out = []
        for unit in self._units:
            if unit.batch not in self._done:
                break
            out.append(unit)
        return out


def run_shrink(task: ShrinkUnit) -> SearchResult:
    """The shrunk result of ``task`` (:func:`~.joint_search.failed_result` with the batch's
    examples and seed). A top-level function, like :func:`~.campaign.run_unit`."""
    from .campaign import plan_for
    from .joint_search import failed_result

    plan = plan_for(task.unit)
    prop = plan.properties[task.prop]
    cx = task.found.counterexample
    assert cx is not None
    values: Values = {}
    for group, named in (("parameters", cx.parameters), ("initial", cx.initial), ("plugin", cx.plugin)):
        for name, value in named.items():
            values[(group, name)] = value
    before = simulations_made()
    result = failed_result(prop, plan.builder, plan.varied, examples=task.unit.examples, seed=task.unit.seed,
                           constants=plan.section.constants, values=values,
                           result=PropertyResult(prop.name, False, cx.violation), calls=task.found.examples,
                           shrink=True)
    return replace(result, simulations=result.simulations + simulations_made() - before)


def with_shrunk(
    units: Sequence[WorkUnit],
    results: Sequence[list[SearchResult] | None],
    tasks: Sequence[ShrinkUnit],
    shrunk: Sequence[SearchResult | None],
) -> list[list[SearchResult] | None]:
    """``results`` with each task's batch result replaced by its shrunk one (``shrunk``
    aligned with ``tasks``; ``None``, a shrink that failed, keeps the example as drawn)."""
    out: list[Any] = [list(r) if r is not None else None for r in results]
    position = {u.batch: k for k, u in enumerate(units)}
    for task, result in zip(tasks, shrunk, strict=True):
        if result is not None:
            out[position[task.unit.batch]][task.prop] = result
    return out
