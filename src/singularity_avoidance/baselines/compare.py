"""The hybrid method against the baselines, on the same task and initial posture.

For each spec (a case study of the ``singularity_avoidance`` plug-in) :func:`compare` runs:

* ``hybrid``: the spec's own avoidance automaton;
* ``fixed state``: the initial location's secondary set for the whole run, the other joints
  held at rest (as the automaton holds its primary joints at t = 0), no switching;
* ``DLS``: damped least squares on that same secondary set (:class:`.DampedLeastSquares`);
* ``pseudoinverse``: minimum-norm rates over every joint (:class:`.Pseudoinverse`).

Robot, task, initial posture, CLIK gain K, initial secondary set and simulation options
(method, tolerances, ``max_step``) all come from the spec through the plug-in, and every run
goes through the framework's simulator. Baselines depend only on those inputs, so specs that
share them (e.g. the three- and four-state case studies) share one baseline run.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hybrid_automata.runtime import CompiledAutomaton
from hybrid_automata.simulate import SimulationOptions, simulate
from hybrid_automata.spec import LoadedSpec, load_spec
from hybrid_automata.trajectory import Trajectory

from ..analysis import RunAnalysis, analyse, case_study_of
from ..avoidance import CaseStudy
from .jacobian import end_effector_jacobian
from .metrics import RunSeries, run_metrics
from .model import BaselineModel, baseline_automaton
from .resolvers import DampedLeastSquares, DampingVariant, FixedState, Pseudoinverse, RateResolver

__all__ = [
    "BASELINES",
    "CompareOptions",
    "Comparison",
    "compare",
    "default_epsilon",
    "make_resolver",
    "run_baseline",
    "run_hybrid",
]

FloatArray = npt.NDArray[np.float64]

#: Baseline methods, in table order.
BASELINES: tuple[str, ...] = ("fixed state", "DLS", "pseudoinverse")


@dataclass(frozen=True)
class CompareOptions:
    """Options of a comparison.

            ``lambda_max`` (m, the unit of σ) and ``epsilon`` are the DLS damping parameters:
            with ``variant="sigma"`` ``epsilon`` is the σ_min threshold ε (default: σ_min of the
            initial state's J_s at its singular-vicinity posture q_sv, so that DLS starts damping about
            where the hybrid method leaves the state); with ``variant="manipulability"`` it is w0
            (default: ``|det J_s(q_sv)|``). ``pinv_weight`` weighs the rates of the joints outside the
    initial secondary set (the 2P4R's base) in the pseudoinverse's norm (1: plain minimum norm).
    ``t_end`` overrides the spec's horizon (s); ``per_segment``
        is the number of uniform samples per flow segment (besides the integrator's points);
        ``hybrid_analysis`` keeps the hybrid runs' :class:`~..analysis.RunAnalysis` (for its figures).
    """

    lambda_max: float = 0.5
    epsilon: float | None = None
    variant: DampingVariant = "sigma"
    pinv_weight: float = 1.0
    t_end: float | None = None
    per_segment: int = 500
    hybrid_analysis: bool = True


@dataclass
class Comparison:
    """Every run of a comparison: sampled series (one per method and scenario) and the hybrid
    method's :class:`~..analysis.RunAnalysis` per scenario (for its own figures)."""

    series: list[RunSeries] = field(default_factory=list)
    analyses: list[RunAnalysis] = field(default_factory=list)
    dls: dict[str, dict[str, float | str]] = field(default_factory=dict)

    @property
    def rows(self) -> list[dict[str, Any]]:
        return [s.metrics for s in self.series]


def _initial_secondary(cs: CaseStudy) -> tuple[str, ...]:
    return tuple(cs.states[cs.initial_location].secondary)


def default_epsilon(cs: CaseStudy, variant: DampingVariant = "sigma") -> float:
    """The DLS threshold matching the hybrid method's vicinity: σ_min (``sigma``) or
    ``|det|`` (``manipulability``) of the initial state's J_s at its singular-vicinity posture."""
    state = cs.states[cs.initial_location]
    js = end_effector_jacobian(cs.chain, np.array(state.vicinity))[:, cs.chain.indices(state.secondary)]
    if variant == "sigma":
        return float(np.linalg.svd(js, compute_uv=False)[-1])
    return abs(float(np.linalg.det(js)))


def make_resolver(method: str, cs: CaseStudy, options: CompareOptions) -> RateResolver:
    """The resolver of baseline ``method`` (one of :data:`BASELINES`) for case study ``cs``."""
    secondary = _initial_secondary(cs)
    if method == "fixed state":
        return FixedState(cs.chain, secondary, name=f"fixed state {cs.initial_location}")
    if method == "DLS":
        eps = options.epsilon if options.epsilon is not None else default_epsilon(cs, options.variant)
        return DampedLeastSquares(
            cs.chain, secondary, lambda_max=options.lambda_max, epsilon=eps, variant=options.variant
        )
    if method == "pseudoinverse":
        if options.pinv_weight == 1.0:
            return Pseudoinverse(cs.chain)
        heavy = {j: options.pinv_weight for j in cs.chain.names if j not in secondary}
        return Pseudoinverse(cs.chain, name=f"pseudoinverse (weight {options.pinv_weight:g})", weights=heavy)
    raise ValueError(f"unknown baseline {method!r}; baselines: {', '.join(BASELINES)}")


def _joint_rates_of(automaton: Any, n_joints: int) -> Callable[[float, FloatArray, str], FloatArray]:
    compiled = CompiledAutomaton(automaton)

    def rates(t: float, y: FloatArray, loc: str) -> FloatArray:
        return compiled.locations[loc].flow(t, y)[:n_joints]

    return rates


def _options(spec: LoadedSpec, options: CompareOptions) -> SimulationOptions:
    return spec.options if options.t_end is None else spec.options.with_changes(t_end=options.t_end)


def run_hybrid(
    spec: LoadedSpec, scenario: str, options: CompareOptions
) -> tuple[RunSeries, RunAnalysis | None]:
    """Simulate the spec's avoidance automaton; its series and (``options.hybrid_analysis``)
    its :class:`RunAnalysis`."""
    cs = case_study_of(spec.automaton)
    trajectory = simulate(spec.automaton, _options(spec, options))
    series = run_metrics(
        method="hybrid",
        scenario=scenario,
        chain=cs.chain,
        task=cs.task,
        trajectory=trajectory,
        rates=_joint_rates_of(spec.automaton, cs.chain.n),
        secondary_of=lambda loc: cs.states[loc].secondary,
        initial_secondary=_initial_secondary(cs),
        per_segment=options.per_segment,
    )
    analysis = analyse(spec.automaton, trajectory, scenario) if options.hybrid_analysis else None
    return series, analysis


def run_baseline(
    method: str, cs: CaseStudy, sim: SimulationOptions, scenario: str, options: CompareOptions
) -> tuple[RunSeries, Trajectory]:
    """Simulate baseline ``method`` on the task and posture of ``cs``."""
    resolver = make_resolver(method, cs, options)
    model = BaselineModel(cs.chain, cs.task, cs.config.clik_gain, resolver)
    automaton = baseline_automaton(model, f"{cs.name}_{method.replace(' ', '_')}")
    trajectory = simulate(automaton, sim)
    all_joints = method == "pseudoinverse"
    series = run_metrics(
        method=resolver.name if all_joints else method,
        scenario=scenario,
        chain=cs.chain,
        task=cs.task,
        trajectory=trajectory,
        rates=_joint_rates_of(automaton, cs.chain.n),
        secondary_of=lambda loc: None if all_joints else resolver.secondary,
        initial_secondary=_initial_secondary(cs),
        damping=resolver.damping if method == "DLS" else None,
        per_segment=options.per_segment,
    )
    return series, trajectory


def _baseline_key(cs: CaseStudy, sim: SimulationOptions) -> tuple[Any, ...]:
    """Everything a baseline run depends on (the vicinity sets DLS's default ε)."""
    initial = cs.states[cs.initial_location]
    return (cs.chain, cs.task, cs.posture, cs.config.clik_gain, initial.secondary, initial.vicinity, sim)


def compare(
    specs: Sequence[str | Path | LoadedSpec],
    options: CompareOptions | None = None,
    *,
    log: Callable[[str], None] | None = None,
) -> Comparison:
    """Run the hybrid method of every spec and the baselines on their tasks (shared when equal)."""
    opts = options or CompareOptions()
    say = log or (lambda message: print(message, file=sys.stderr))
    loaded = [s if isinstance(s, LoadedSpec) else load_spec(s) for s in specs]
    result = Comparison()
    baselines: list[RunSeries] = []
    done: dict[tuple[Any, ...], list[RunSeries]] = {}
    for spec in loaded:
        cs = case_study_of(spec.automaton)
        scenario = cs.name
        say(f"compare: {scenario}: hybrid ...")
        series, analysis = run_hybrid(spec, scenario, opts)
        result.series.append(series)
        if analysis is not None:
            result.analyses.append(analysis)
        sim = _options(spec, opts)
        key = _baseline_key(cs, sim)
        if key in done:
            for shared in done[key]:
                shared.metrics["scenarios"].append(scenario)
            continue
        runs: list[RunSeries] = []
        for method in BASELINES:
            say(f"compare: {scenario}: {method} ...")
            baseline, _ = run_baseline(method, cs, sim, scenario, opts)
            baseline.metrics["scenarios"] = [scenario]
            runs.append(baseline)
        done[key] = runs
        resolver = make_resolver("DLS", cs, opts)
        assert isinstance(resolver, DampedLeastSquares)
        result.dls[scenario] = {
            "variant": resolver.variant,
            "lambda_max": resolver.lambda_max,
            "epsilon": resolver.epsilon,
            "formula": (
                "λ² = λ_max² (1 − (σ_min/ε)²) for σ_min < ε, else 0"
                if resolver.variant == "sigma"
                else "λ² = λ_max² (1 − w/w0)² for w = |det J_s| < w0, else 0"
            ),
        }
        baselines.extend(runs)
    result.series.extend(baselines)
    for s in result.series:
        s.metrics.setdefault("scenarios", [s.scenario])
    return result
