"""One hypothesis run draws a batch's examples for all its properties.

Searched one at a time (:func:`~.search.search_property`), every property of a batch runs
hypothesis' engine over the same examples: with one seed hypothesis draws the same values
for each, since every example before a property's first failure passes. The runs are
simulated once (the per-process cache), but the engine's own work per example (about half a
millisecond for two floats) is paid once per property.

:func:`search_properties` draws the examples once. Its test function checks each property
that has not failed yet and never fails itself, so hypothesis draws exactly the sequence a
passing property's own search draws. A property's first failure is therefore at the same
example, with the same values, as in its own search. That example is then shrunk on its own
through hypothesis' example database (:func:`~.search.hypothesis_search` with ``start``),
as the guided search does. The draw stops early once every property has failed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from hypothesis import Phase, given
from hypothesis import seed as hypothesis_seed

from .properties import Property, PropertyResult
from .runs import Builder, Values, check_run, run_example
from .search import (
    Counterexample,
    SearchResult,
    _no_local_constants,
    _settings_for,
    drawn_values,
    hypothesis_search,
    search_property,
    values_strategy,
)
from .section import Varied

__all__ = ["failed_result", "search_properties"]


class _AllFailed(Exception):
    """Every property has failed: nothing is left to draw for."""


def search_properties(
    props: Sequence[Property],
    builder: Builder,
    varied: Sequence[Varied],
    *,
    examples: int,
    seed: int,
    constants: Mapping[str, str | float] | None = None,
    progress: Callable[[], None] | None = None,
    search: str = "random",
    shrink: bool = True,
) -> list[SearchResult]:
    """:func:`~.search.search_property` for each of ``props`` (in order), the examples of the
    random search drawn once for all of them. The guided search drives its draws by each
    property's robustness, so it still searches them one at a time."""
    if search != "random" or len(props) < 2:
        return [
            search_property(p, builder, varied, examples=examples, seed=seed, constants=constants,
                            progress=progress, search=search, shrink=shrink)
            for p in props
        ]
    strategy = values_strategy(varied)
    calls = 0
    first: list[tuple[int, Values, PropertyResult] | None] = [None] * len(props)

    def body(drawn: dict[str, Any]) -> None:
        nonlocal calls
        calls += 1
        values = drawn_values(drawn)
        run = run_example(builder, values, constants)
        for i, prop in enumerate(props):
            if first[i] is not None:
                continue
            result = check_run(prop, run)
            if progress is not None:
                progress()
            if not result.holds:
                first[i] = (calls, values, result)
        if all(f is not None for f in first):
            raise _AllFailed

    draw = _settings_for(examples, (Phase.explicit, Phase.generate))
    test = draw(hypothesis_seed(seed)(given(strategy)(body)))
    try:
        with _no_local_constants():
            test()
    except _AllFailed:
        pass
    out = []
    for prop, found in zip(props, first, strict=True):
        if found is None:
            out.append(SearchResult(prop.name, prop.kind, True, calls))
            continue
        at, values, result = found
        out.append(failed_result(prop, builder, varied, examples=examples, seed=seed, constants=constants,
                                 values=values, result=result, calls=at, shrink=shrink))
    return out


def failed_result(
    prop: Property,
    builder: Builder,
    varied: Sequence[Varied],
    *,
    examples: int,
    seed: int,
    constants: Mapping[str, str | float] | None,
    values: Values,
    result: PropertyResult,
    calls: int,
    shrink: bool,
) -> SearchResult:
    """The verdict of ``prop`` refuted by ``values`` at the ``calls``-th example: shrunk by
    hypothesis from there (unless ``shrink=False``), or the example itself when it does not
    fail on replay."""
    shrunk = None
    if shrink:
        shrunk = hypothesis_search(prop, builder, varied, examples=examples, seed=seed, constants=constants,
                                   start=values)
    if shrunk is not None and shrunk.counterexample is not None:
        return SearchResult(prop.name, prop.kind, False, calls, shrunk.shrinks, shrunk.counterexample)
    assert result.violation is not None
    groups: dict[str, dict[str, Any]] = {"parameters": {}, "initial": {}, "plugin": {}}
    for (group, name), value in values.items():
        groups[group][name] = value
    cx = Counterexample(groups["parameters"], groups["initial"], groups["plugin"], result.violation)
    return SearchResult(prop.name, prop.kind, False, calls, 0, cx)
