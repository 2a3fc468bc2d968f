"""Hypothesis-driven search for counterexamples of one property.

Every varied name gets a strategy: ``floats(low, high)`` for a :class:`~.section.Range`,
``sampled_from(choices)`` for :class:`~.section.Choices`. For each property, hypothesis runs
an inner test function programmatically (``given`` + ``settings(max_examples=N,
database=None, deadline=None)`` + ``seed(S)``); the inner function builds the automaton for
the drawn values, simulates it and checks the property. When the property fails, hypothesis
shrinks the drawn values and replays the minimal failing example last; that example, the time
and location of its violation are the counterexample.

The search does not depend on pytest or on any hypothesis profile: its settings derive from
hypothesis' built-in ``default`` profile. With the same seed, the same examples are drawn in
any process, which is what makes ``--jobs`` reproducible.

The runs themselves, and their per-process cache, are :mod:`.runs`'s (its names are also
importable from here).
"""

from __future__ import annotations

import contextlib
import math
import shlex
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from hypothesis import HealthCheck, Phase, Verbosity, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

from .properties import Property, PropertyResult, Violation
from .runs import (
    AutomatonBuilder,
    Builder,
    Run,
    SpecBuilder,
    Values,
    check_run,
    clear_cache,
    format_value,
    override_value,
    run_example,
    simulations_made,
)
from .section import Choices, Range, Varied

__all__ = [
    "AutomatonBuilder",
    "Builder",
    "Counterexample",
    "Run",
    "SearchResult",
    "SpecBuilder",
    "clear_cache",
    "format_value",
    "hypothesis_search",
    "override_value",
    "reproduce_command",
    "run_example",
    "search_property",
    "simulations_made",
    "strategy_for",
]



@dataclass(frozen=True)
class Counterexample:
    """The minimal failing example: its values by group and the violation."""

    parameters: dict[str, Any]
    initial: dict[str, Any]
    plugin: dict[str, Any]
    violation: Violation

    @property
    def overrides(self) -> dict[str, Any]:
        return {**self.parameters, **self.initial, **self.plugin}

    def to_dict(self) -> dict[str, Any]:
        v = self.violation
        out: dict[str, Any] = {
            "parameters": dict(self.parameters),
            "initial": dict(self.initial),
            "t": v.t,
            "location": v.location,
            "value": v.value if v.value is None or math.isfinite(v.value) else str(v.value),
            "message": v.message,
            "j": v.j,
            "state": dict(v.state),
        }
        if self.plugin:
            out["plugin"] = dict(self.plugin)
        return out


@dataclass(frozen=True)
class SearchResult:
    """Verdict of one property: ``examples`` counts the examples drawn up to and including the
    first failure (all of them when it holds), ``shrinks`` the runs hypothesis made shrinking.
    ``simulations`` counts the simulations run for it in its process (not taken from that
    process's cache): a work unit's joint search puts all of its own on its first property's
    result, a shrink on the shrunk result; it depends on the executor, and is no part of the
    report."""

    name: str
    kind: str
    holds: bool
    examples: int
    shrinks: int = 0
    counterexample: Counterexample | None = None
    simulations: int = 0


def strategy_for(domain: Range | Choices) -> st.SearchStrategy[Any]:
    """``floats(low, high)`` for a range, ``sampled_from`` for choices."""
    if isinstance(domain, Range):
        return st.floats(domain.low, domain.high, allow_nan=False, allow_infinity=False)
    return st.sampled_from(list(domain.values))


class _Found(Exception):
    def __init__(self, values: Values, result: PropertyResult) -> None:
        super().__init__(result.violation.message if result.violation else "violated")
        self.values = values
        self.result = result


@contextlib.contextmanager
def _no_local_constants() -> Iterator[None]:
    """Keep hypothesis from mixing constants of the caller's loaded modules into the drawn
    values (hypothesis >= 6.131 scans every non-installed module in ``sys.modules``): the pool
    would depend on which modules a process happened to import, and a search in a worker
    process would draw other examples than the same search in the ``hybrid`` process."""
    try:
        from hypothesis.internal.conjecture import providers
    except ImportError:  # pragma: no cover - other hypothesis layouts
        yield
        return
    getter = getattr(providers, "_get_local_constants", None)
    cache = getattr(providers, "CONSTANTS_CACHE", None)
    if getter is None or not hasattr(providers, "Constants"):  # pragma: no cover
        yield
        return
    empty = providers.Constants()
    providers._get_local_constants = lambda: empty
    if cache is not None:
        cache.cache.clear()
    try:
        yield
    finally:
        providers._get_local_constants = getter
        if cache is not None:
            cache.cache.clear()


def _settings(examples: int) -> settings:
    return settings(
        settings.get_profile("default"),
        max_examples=examples,
        database=None,
        deadline=None,
        derandomize=False,
        phases=(Phase.explicit, Phase.generate, Phase.shrink),
        suppress_health_check=list(HealthCheck),
        verbosity=Verbosity.quiet,
        report_multiple_bugs=False,
        print_blob=False,
    )


def _settings_for(examples: int, phases: tuple[Phase, ...], database: Any = None) -> settings:
    return settings(_settings(examples), phases=phases, database=database)


def search_property(
    prop: Property,
    builder: Builder,
    varied: Sequence[Varied],
    *,
    examples: int,
    seed: int,
    constants: Mapping[str, str | float] | None = None,
    progress: Callable[[], None] | None = None,
    search: str = "random",
    shrink: bool = True,
) -> SearchResult:
    """Search up to ``examples`` examples for a violation of ``prop`` and shrink it (unless
    ``shrink=False``).

    ``search="random"``: hypothesis draws the examples; ``"guided"``: an optimizer drives
    them by the property's robustness (:func:`~.falsify.guided_search`), and hypothesis shrinks
    the first failing one."""
    if search == "guided":
        from .falsify import guided_search

        return guided_search(prop, builder, varied, examples=examples, seed=seed, constants=constants,
                             progress=progress, shrink=shrink)
    if search != "random":
        raise ValueError(f"unknown search {search!r} (random, guided)")
    found = hypothesis_search(prop, builder, varied, examples=examples, seed=seed, constants=constants,
                              progress=progress, shrink=shrink)
    assert found is not None
    return found


def values_strategy(varied: Sequence[Varied]) -> st.SearchStrategy[dict[str, Any]]:
    """One draw of every varied name (keys ``group\\x00name``, see :func:`drawn_values`)."""
    return st.fixed_dictionaries({f"{v.group}\x00{v.name}": strategy_for(v.domain) for v in varied})


def drawn_values(drawn: dict[str, Any]) -> Values:
    """The :data:`Values` of one draw of :func:`values_strategy`."""
    return {tuple(k.split("\x00", 1)): v for k, v in drawn.items()}  # type: ignore[misc]


def hypothesis_search(
    prop: Property,
    builder: Builder,
    varied: Sequence[Varied],
    *,
    examples: int,
    seed: int,
    constants: Mapping[str, str | float] | None = None,
    progress: Callable[[], None] | None = None,
    start: Values | None = None,
    shrink: bool = True,
) -> SearchResult | None:
    """Hypothesis search (``start=None``), or, given a failing ``start``, replay it through
    hypothesis' example database and shrink it (``None`` if it does not fail on replay)."""
    keys = [(v.group, v.name) for v in varied]
    strategy = values_strategy(varied)
    counts = {"calls": 0, "first": 0}

    def body(drawn: dict[str, Any]) -> None:
        counts["calls"] += 1
        values = drawn_values(drawn)
        result = check_run(prop, run_example(builder, values, constants))
        if progress is not None and not counts["first"] and start is None:
            progress()
        if not result.holds:
            if not counts["first"]:
                counts["first"] = counts["calls"]
            raise _Found(values, result)

    if start is None:
        phases = (Phase.explicit, Phase.generate) + ((Phase.shrink,) if shrink else ())
        test = _settings_for(examples, phases)(hypothesis_seed(seed)(given(strategy)(body)))
    else:
        from hypothesis.database import InMemoryExampleDatabase, choices_to_bytes

        db = InMemoryExampleDatabase()
        key = b"hybrid-automata-verify-replay"
        choices = [_choice(v.domain, start[k]) for k, v in zip(keys, varied, strict=True)
                   if not _constant(v.domain)]
        db.save(key, choices_to_bytes(choices))
        test = _settings_for(max(examples, 1), (Phase.reuse, Phase.shrink), db)(
            hypothesis_seed(seed)(given(strategy)(body)))
        test._hypothesis_internal_database_key = key  # type: ignore[attr-defined]  # as hypothesis.find does
    try:
        with _no_local_constants():
            test()
    except _Found as found:
        assert found.result.violation is not None
        groups: dict[str, dict[str, Any]] = {"parameters": {}, "initial": {}, "plugin": {}}
        for (group, name), value in found.values.items():
            groups[group][name] = value
        cx = Counterexample(groups["parameters"], groups["initial"], groups["plugin"], found.result.violation)
        shrinks = counts["calls"] - counts["first"]
        return SearchResult(prop.name, prop.kind, False, counts["first"], shrinks, cx)
    if start is not None:
        return None
    return SearchResult(prop.name, prop.kind, True, counts["calls"])


def _constant(domain: Range | Choices) -> bool:
    """Whether hypothesis draws nothing for ``strategy_for(domain)`` (``sampled_from`` of one
    value; a one-point float range is still drawn)."""
    return isinstance(domain, Choices) and len(domain.values) == 1


def _choice(domain: Range | Choices, value: Any) -> Any:
    """The hypothesis choice that draws ``value`` from ``strategy_for(domain)``: the float
    itself for a range, the index for choices."""
    if isinstance(domain, Range):
        return float(value)
    return list(domain.values).index(value)


def reproduce_command(spec_path: str, overrides: Mapping[str, Any], extra: Sequence[str] = ()) -> str:
    """``hybrid simulate SPEC --set NAME=VALUE ...`` (shell-quoted)."""
    parts = ["hybrid", "simulate", spec_path, *extra]
    for name, value in overrides.items():
        parts += ["--set", f"{name}={format_value(value)}"]
    return " ".join(shlex.quote(p) for p in parts)
