"""One simulated example per set of drawn values: the builders that turn drawn values into
an automaton and its options, the per-process run cache, and a property's check on a run.

Runs are cached per process (keyed by the builder and the drawn values): properties searched
with one seed draw the same examples, so each run is simulated once for all of them.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from ..errors import HybridAutomatonError, SimulationError
from ..model import HybridAutomaton
from ..runtime import CompiledAutomaton
from ..simulate import SimulationOptions, simulate
from ..trajectory import Trajectory
from .properties import Property, PropertyResult, Violation, evaluate_constants
from .sampling import RunSignals

__all__ = [
    "AutomatonBuilder",
    "Builder",
    "Run",
    "SpecBuilder",
    "Values",
    "check_run",
    "clear_cache",
    "format_value",
    "override_value",
    "run_example",
    "simulations_made",
]

#: Drawn values: ``{(group, name): value}`` with group ``parameters``, ``initial`` or ``plugin``.
Values = dict[tuple[str, str], Any]


class Builder(Protocol):
    """Builds the automaton and simulation options for one set of drawn values."""

    def build(self, values: Values) -> tuple[HybridAutomaton, SimulationOptions]: ...

    def cache_key(self) -> Any: ...


def format_value(value: Any) -> str:
    """A ``--set`` value that reads back exactly (floats by ``repr``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def override_value(value: Any) -> Any:
    """``value`` as :meth:`SpecBuilder.build` hands it to the loader: a finite float as
    itself (what the YAML reading of its :func:`format_value` text gives, without the YAML
    parse that costs a fifth of a build), anything else as that text."""
    if type(value) is float and math.isfinite(value):
        return value
    return format_value(value)


@dataclass(frozen=True)
class SpecBuilder:
    """Loads ``path`` with the drawn values as ``--set`` overrides (after ``overrides``), exactly
    as ``hybrid simulate PATH --set NAME=VALUE ...`` does. Picklable."""

    path: str
    overrides: tuple[tuple[str, str], ...] = ()
    t_end: float | None = None

    def build(self, values: Values) -> tuple[HybridAutomaton, SimulationOptions]:
        from ..spec import load_spec

        ov: dict[str, Any] = dict(self.overrides)
        for (_group, name), value in values.items():
            ov[name] = override_value(value)
        spec = load_spec(self.path, overrides=ov, t_end=self.t_end)
        return spec.automaton, spec.options

    def cache_key(self) -> Any:
        return ("spec", self.path, self.overrides, self.t_end)


@dataclass(frozen=True, eq=False)
class AutomatonBuilder:
    """Varies an automaton built in Python: ``parameters`` and ``initial`` values are replaced
    with :meth:`HybridAutomaton.with_changes`; ``plugin`` paths are not supported."""

    automaton: HybridAutomaton
    options: SimulationOptions = field(default_factory=SimulationOptions)

    def build(self, values: Values) -> tuple[HybridAutomaton, SimulationOptions]:
        params = dict(self.automaton.parameters)
        state = dict(self.automaton.initial_state)
        for (group, name), value in values.items():
            if group == "parameters":
                params[name] = float(value)
            elif group == "initial":
                state[name] = float(value)
            else:
                raise SimulationError(f"cannot vary {group} path {name!r} of an automaton built in Python")
        return self.automaton.with_changes(parameters=params, initial_state=state), self.options

    def cache_key(self) -> Any:
        return ("automaton", id(self))


@dataclass(frozen=True)
class Run:
    """One simulated example (or the error that prevented it)."""

    automaton: HybridAutomaton | None
    compiled: CompiledAutomaton | None
    trajectory: Trajectory | None
    constants: dict[str, float]
    error: str | None = None
    t0: float = 0.0
    #: Signal values over the run's sample grids, shared by every property checked on it.
    signals: RunSignals | None = None


_CACHE: OrderedDict[Any, Run] = OrderedDict()
_CACHE_SIZE = 256
#: Simulations this process has run (:func:`run_example`'s runs not taken from the cache).
_SIMULATIONS = [0]


def simulations_made() -> int:
    """How many simulations :func:`run_example` has run in this process so far."""
    return _SIMULATIONS[0]


def clear_cache() -> None:
    """Forget every cached run of this process."""
    _CACHE.clear()


def run_example(builder: Builder, values: Values, constants: Mapping[str, str | float] | None = None) -> Run:
    """Build and simulate one example (cached per process)."""
    key = (builder.cache_key(), tuple(sorted(values.items())), tuple(sorted((constants or {}).items())))
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    run: Run
    automaton: HybridAutomaton | None = None
    try:
        automaton, options = builder.build(values)
        ca = CompiledAutomaton(automaton)
        _SIMULATIONS[0] += 1
        traj = simulate(automaton, options, compiled=ca)  # first: the same run as `hybrid simulate`
        consts = evaluate_constants(constants or {}, automaton, ca, options.t0)
        run = Run(automaton, ca, traj, consts, None, options.t0, RunSignals(traj, ca))
    except HybridAutomatonError as exc:
        run = Run(automaton, None, None, {}, f"{type(exc).__name__}: {exc}")
    _CACHE[key] = run
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return run


def check_run(prop: Property, run: Run) -> PropertyResult:
    """``prop`` on ``run``; a run that could not be built or simulated is a violation."""
    if run.trajectory is None or run.compiled is None:
        loc = run.automaton.initial_location if run.automaton is not None else ""
        return PropertyResult(prop.name, False, Violation(run.t0, loc, None, f"run failed: {run.error}"))
    return prop.check(run.trajectory, run.compiled, run.constants, run.signals)
