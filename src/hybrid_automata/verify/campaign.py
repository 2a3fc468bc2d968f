"""Verification campaigns: every property of a spec, in one process or many.

Work is cut into :class:`WorkUnit` objects (spec path, a batch of examples with its seed,
``--set`` overrides; each unit searches every property): plain picklable data handed to the top-level function
:func:`run_unit`, which reloads the spec itself. That makes the work spawn-safe for
:class:`concurrent.futures.ProcessPoolExecutor` and equally usable with any other executor
(``dask.distributed.Client.map(run_unit, units)``, see ``docs/verification.md``).

Units are fixed by the spec, ``examples``, ``seed`` and ``batch_size`` alone, never by the
number of jobs, and results are merged in unit order: ``--jobs 2`` gives exactly the verdicts
(and counterexamples) of ``--jobs 1``. A campaign's units do not shrink; the reported
counterexamples are shrunk afterwards (:mod:`.shrink_phase`), on the same executor
(:mod:`.local_run` for ``--jobs``, :mod:`.dask_backend` for ``--dask``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any

from ..errors import InvalidOptionError, SpecError
from ..expressions import RESERVED
from ..model import HybridAutomaton
from ..spec.yaml_source import format_path
from .dask_backend import UnitFailure
from .joint_search import search_properties
from .local_run import heap_frozen, run_in_pool, worker_context
from .properties import Property, build_property
from .runs import SpecBuilder, simulations_made
from .search import SearchResult, reproduce_command
from .section import Path, Varied, VerifySection, check_names, parse_verify_section
from .shrink_phase import run_shrink, shrink_units, with_shrunk

__all__ = [
    "BATCH_SEED_STRIDE",
    "DEFAULT_BATCHES",
    "SEARCHES",
    "CampaignResult",
    "Plan",
    "PropertyVerdict",
    "WorkUnit",
    "automaton_namespace",
    "load_plan",
    "make_units",
    "merge_results",
    "plan_for",
    "run_campaign",
    "run_unit",
]

#: The search strategies of ``--search``.
SEARCHES: tuple[str, ...] = ("random", "guided")

#: Seed of batch ``k`` of a property: ``seed + k * BATCH_SEED_STRIDE``.
BATCH_SEED_STRIDE = 1_000_003


def automaton_namespace(automaton: HybridAutomaton) -> list[str]:
    """Every name a property may use: parameters, variables, inputs, signals, the algebraic
    variables of every location (explicit, implicit and plug-in supplied) and ``t``."""
    names = list(automaton.namespace)
    for loc in automaton.locations:
        names.extend(loc.algebraic_names)
        if loc.implicit is not None:
            names.extend(loc.implicit.unknowns)
    names.append("t")
    return sorted(set(names) - (set(RESERVED) - {"t"}))


@dataclass(frozen=True)
class Plan:
    """A spec's verification plan: its validated section and executable properties."""

    spec_path: str
    section: VerifySection
    properties: tuple[Property, ...]
    varied: tuple[Varied, ...]
    overrides: tuple[tuple[str, str], ...] = ()
    t_end: float | None = None

    @property
    def builder(self) -> SpecBuilder:
        return SpecBuilder(self.spec_path, self.overrides, self.t_end)


def _override_items(overrides: Mapping[str, Any] | None) -> tuple[tuple[str, str], ...]:
    return tuple((str(k), str(v)) for k, v in (overrides or {}).items())


def load_plan(
    spec_path: str, overrides: Mapping[str, Any] | None = None, t_end: float | None = None
) -> Plan:
    """Load ``spec_path`` and validate its ``verify`` section (``SpecError`` otherwise)."""
    from ..spec import load_spec

    spec = load_spec(spec_path, overrides=overrides, t_end=t_end)
    data = spec.document.get("verify")
    if data is None:
        raise SpecError([f"{spec_path}:1:1: verify: the spec has no verify section "
                         "(see docs/verification.md)"])
    from ..initial_sets import verify_data_with_initial_box

    data = verify_data_with_initial_box(data, spec.automaton)  # vary over initial.box by default
    section = parse_verify_section(data, spec.error,
                                   key_error=lambda p, m: spec.source.error(p, m, key=True))
    m = spec.automaton
    check_names(section, parameters=m.parameters, variables=m.variables, namespace=automaton_namespace(m),
                error=spec.error, locations=[loc.name for loc in m.locations],
                formula_error=_formula_error(spec))
    props = tuple(build_property(p) for p in section.properties)
    return Plan(spec_path, section, props, tuple(section.varied()), _override_items(overrides), t_end)


def _formula_error(spec: Any) -> Callable[[Path, int, str], str]:
    """Formats an STL syntax error at ``file:line:column`` of the offending character when the
    formula is a one-line scalar, else at the formula's node."""
    try:
        with open(spec.path, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
    except (OSError, TypeError, UnicodeDecodeError):
        lines = []

    def fmt(path: Path, offset: int, message: str) -> str:
        line, col = spec.locate(path)
        formula = spec.document
        for key in path:
            formula = formula[key]
        text = lines[line - 1] if 0 < line <= len(lines) else ""
        start = col - 1
        if text[start:start + 1] in ("'", '"'):
            start += 1
        if "\n" in formula or text[start:start + len(formula)] != formula:
            return spec.error(path, message)
        return f"{spec.path}:{line}:{start + offset + 1}: {format_path(path)}: {message}"

    return fmt


@dataclass(frozen=True)
class WorkUnit:
    """One batch of examples for every property: plain data, picklable, spawn-safe."""

    spec_path: str
    batch: int
    examples: int
    seed: int
    overrides: tuple[tuple[str, str], ...] = ()
    t_end: float | None = None
    search: str = "random"
    #: Whether the unit shrinks its failures itself; a campaign's units do not, it shrinks the
    #: reported ones afterwards (:mod:`.shrink_phase`).
    shrink: bool = True


#: Batches a search is cut into when no batch size is given (fixed, so that ``--jobs`` never
#: changes which examples are drawn).
DEFAULT_BATCHES = 4


def make_units(
    plan: Plan, examples: int, seed: int, batch_size: int | None = None, search: str = "random",
    shrink: bool = True,
) -> list[WorkUnit]:
    """Units in a fixed order (by batch): ``batch_size`` examples each, or ``examples`` cut into
    :data:`DEFAULT_BATCHES` batches. Batch ``k`` searches with seed ``seed + k *
    BATCH_SEED_STRIDE``; ``search`` is ``random`` or ``guided``; ``shrink``: whether each
    unit shrinks its failures."""
    if search not in SEARCHES:
        raise InvalidOptionError(f"--search must be one of {', '.join(SEARCHES)}, got {search!r}")
    size = batch_size if batch_size is not None else math.ceil(examples / DEFAULT_BATCHES)
    size = max(1, min(size, examples))
    n_batches = math.ceil(examples / size)
    return [
        WorkUnit(plan.spec_path, k, min(size, examples - k * size), seed + k * BATCH_SEED_STRIDE,
                 plan.overrides, plan.t_end, search, shrink)
        for k in range(n_batches)
    ]


_PLANS: dict[tuple[str, tuple[tuple[str, str], ...], float | None], Plan] = {}


def plan_for(unit: WorkUnit) -> Plan:
    """The plan of ``unit``'s spec, loaded once per process."""
    key = (unit.spec_path, unit.overrides, unit.t_end)
    plan = _PLANS.get(key)
    if plan is None:
        plan = load_plan(unit.spec_path, dict(unit.overrides), unit.t_end)
        _PLANS[key] = plan
    return plan


def run_unit(unit: WorkUnit, progress: Callable[[], None] | None = None) -> list[SearchResult]:
    """Search one batch for every property (in spec order; the examples drawn once for all of
    them, :mod:`~.joint_search`, and each run simulated once). A top-level function: safe to
    pickle and to run in a spawned process or on a Dask worker."""
    plan = plan_for(unit)
    before = simulations_made()
    results = search_properties(plan.properties, plan.builder, plan.varied, examples=unit.examples,
                                seed=unit.seed, constants=plan.section.constants, progress=progress,
                                search=unit.search, shrink=unit.shrink)
    if results:  # the unit's simulations, on its first property's result (SearchResult.simulations)
        results[0] = replace(results[0], simulations=results[0].simulations + simulations_made() - before)
    return results


@dataclass(frozen=True)
class PropertyVerdict:
    """The merged result of one property over all its batches."""

    name: str
    kind: str
    holds: bool
    examples: int
    shrinks: int
    result: SearchResult | None  # the failing batch (lowest index), or None when it holds
    reproduce: str

    def to_dict(self) -> dict[str, Any]:
        cx = self.result.counterexample if self.result is not None else None
        return {
            "name": self.name,
            "kind": self.kind,
            "holds": self.holds,
            "examples": self.examples,
            "shrinks": self.shrinks,
            "counterexample": cx.to_dict() if cx is not None else None,
            "reproduce": self.reproduce,
        }


@dataclass(frozen=True)
class CampaignResult:
    """Every property's verdict, in spec order."""

    spec_path: str
    seed: int
    examples: int
    verdicts: tuple[PropertyVerdict, ...]
    extra: dict[str, Any] = field(default_factory=dict)
    #: Units that kept failing (worker errors), in batch order; their examples are missing.
    failures: tuple[UnitFailure, ...] = ()
    #: Simulations the campaign ran, over all its processes (each process's cache spares
    #: repeats within it), and its wall time in seconds (the spec's first load excluded).
    #: They depend on the executor and the machine: no part of the report's JSON.
    simulations: int = 0
    wall_time_s: float = 0.0

    @property
    def holds(self) -> bool:
        return not self.failures and all(v.holds for v in self.verdicts)


def merge_results(
    plan: Plan, units: Sequence[WorkUnit], results: Sequence[Sequence[SearchResult]]
) -> list[PropertyVerdict]:
    """Merge unit results (aligned with ``units``) into one verdict per property; a refuted
    property keeps the counterexample of its lowest failing batch."""
    verdicts = []
    for i, prop in enumerate(plan.properties):
        mine = sorted(((u.batch, r[i]) for u, r in zip(units, results, strict=True)), key=lambda p: p[0])
        failing = [r for _, r in mine if not r.holds]
        first = failing[0] if failing else None
        reproduce = ""
        if first is not None and first.counterexample is not None:
            reproduce = reproduce_command(plan.spec_path, {**dict(plan.overrides),
                                                           **first.counterexample.overrides},
                                          ("--t-end", repr(plan.t_end)) if plan.t_end is not None else ())
        verdicts.append(PropertyVerdict(
            prop.name, prop.kind, first is None, sum(r.examples for _, r in mine),
            sum(r.shrinks for _, r in mine), first, reproduce))
    return verdicts


def run_campaign(
    plan: Plan,
    *,
    examples: int | None = None,
    seed: int | None = None,
    jobs: int = 1,
    batch_size: int | None = None,
    progress: Callable[[int], None] | None = None,
    search: str = "random",
    dask: str | None = None,
) -> CampaignResult:
    """Check every property of ``plan``: in this process (``jobs=1``), in ``jobs`` worker
    processes, or on Dask (``dask``: a scheduler address or ``local[:N]``, see
    :mod:`.dask_backend`). The report does not depend on which.

    Two phases on the same executor: the units search without shrinking, then each refuted
    property's reported counterexample (its lowest failing batch's) is shrunk
    (:mod:`.shrink_phase`; with ``jobs``, each shrink as soon as it is decided).
    ``progress(n)`` is called with the number of examples just completed. A unit that fails
    (an error in a worker, retried once locally, ``retries=2`` on Dask) is reported in
    ``CampaignResult.failures``; a shrink that fails keeps the example as drawn and is
    reported the same way.
    """
    started = time.perf_counter()
    n = examples if examples is not None else plan.section.examples
    s = seed if seed is not None else plan.section.seed
    units = make_units(plan, n, s, batch_size, search, shrink=False)
    _PLANS.setdefault((plan.spec_path, plan.overrides, plan.t_end), plan)
    per_unit = len(plan.properties)
    results: list[Any]
    if dask is not None:
        from .dask_backend import dask_client, map_on_dask

        done_cb = (lambda k: progress(units[k].examples * per_unit)) if progress is not None else None
        with dask_client(dask) as client:
            results, failures = map_on_dask(client, run_unit, units, progress=done_cb)
            tasks = shrink_units(units, results)
            shrunk, shrink_failures = map_on_dask(client, run_shrink, tasks)
    elif jobs <= 1 or len(units) == 1:
        tick = (lambda: progress(1)) if progress is not None else None
        with heap_frozen():
            results = [run_unit(unit, tick) for unit in units]
            failures = []
            tasks = shrink_units(units, results)
            shrunk, shrink_failures = [run_shrink(t) for t in tasks], []
    else:
        workers = min(jobs, len(units))

        def unit_done(unit: WorkUnit) -> None:
            if progress is not None:
                progress(unit.examples * per_unit)

        with heap_frozen(), ProcessPoolExecutor(max_workers=workers, mp_context=worker_context()) as pool:
            results, failures, tasks, shrunk, shrink_failures = run_in_pool(pool, workers, units, run_unit,
                                                                            unit_done)
    simulations = sum(r.simulations for found in results if found is not None for r in found)
    simulations += sum(r.simulations for r in shrunk if r is not None)
    results = with_shrunk(units, results, tasks, shrunk)
    ok = [(u, r) for u, r in zip(units, results, strict=True) if r is not None]
    verdicts = merge_results(plan, [u for u, _ in ok], [r for _, r in ok])
    failures = sorted([*failures, *(UnitFailure(f.batch, f"shrinking a counterexample failed: {f.error}")
                                    for f in shrink_failures)], key=lambda f: f.batch)
    return CampaignResult(plan.spec_path, s, n, tuple(verdicts), failures=tuple(failures),
                          simulations=simulations, wall_time_s=time.perf_counter() - started)
