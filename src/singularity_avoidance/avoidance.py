"""The singularity-avoidance hybrid automaton of dos Santos et al. (CCA 2006, §IV).

One location per kinematic state (a choice of three secondary joints). In every location the
activity is the Davies solution ``Ψs = −Ns⁻¹ Np Ψp`` with the closed-loop end-effector rates
``Ψ*e = ξ̇d + K (ξd − ξ)``; the primary robot joints follow quintic maneuvers (eq. 9) stored
in the continuous state as *plan variables* (zero flow, set by resets):
``plan_<joint>_{t0,p0,v0,a0,pf,T}``.

Switching rule (§IV): in a state whose determinant depends on joints the invariant is
``γ_i ≥ γ_tol``; in a type-3 state (constant determinant) it is ``Σ_{k≠i} γ_k ≤ γ_saf``.
When it fails, the edge to the state of maximum γ fires (ties: ``tie_break`` order, through
edge priorities). Edge labels name the target (β → q0, α → q1, θ → q2, π → q3). The texts of
the guards and invariants, and the optional entry margin, are in :mod:`.switching`; the flows,
signals and resets in :mod:`.dynamics`.

Guards and invariants are ordinary expressions over the signals ``gamma_<state>`` that this
module supplies as Python callables; the framework locates their crossings as solver events.
At a switch the reset starts a quintic for each joint that becomes primary, from its current
position, velocity and acceleration, so every joint velocity is continuous.

Frames and units: world frame, metres, radians, seconds; twists ``[ω, v_ox, v_oy]`` about the
world origin (see :mod:`.twists`).
"""

from __future__ import annotations

import numpy as np

from hybrid_automata.expressions import parse_condition
from hybrid_automata.model import (
    CallableFlow,
    CallableReset,
    Edge,
    HybridAutomaton,
    Location,
)

from .dynamics import PLAN_FIELDS, AvoidanceDynamics, CaseStudy, RobotKinematics, plan_name, quintic_rate
from .switching import SwitchingRule

__all__ = [
    "PLAN_FIELDS",
    "AvoidanceDynamics",
    "CaseStudy",
    "RobotKinematics",
    "build_automaton",
    "plan_name",
    "quintic_rate",
]



def build_automaton(cs: CaseStudy) -> HybridAutomaton:
    """The singularity-avoidance automaton of ``cs`` (see the module docstring)."""
    dyn = AvoidanceDynamics(cs)
    cfg = cs.config
    L = list(cs.locations)
    order = list(cfg.tie_break or L)
    names = cs.chain.names
    variables = [*names, *(plan_name(j, f) for j in names for f in PLAN_FIELDS)]
    rule = SwitchingRule.of(L, cs.is_constant, cfg.switching.entry_margin)
    parameters = {"gamma_tol": cfg.gamma_tol, "gamma_saf": cfg.gamma_saf}
    if rule.uses_entry:
        parameters["gamma_entry"] = cfg.gamma_tol + (cfg.switching.entry_margin or 0.0)
    signals = dyn.signals()
    known = [*parameters, *variables, *(s.name for s in signals)]

    locations: list[Location] = []
    edges: list[Edge] = []
    for s in L:
        locations.append(
            Location(
                name=s,
                flow=CallableFlow(dyn.flow(s), "Ψs = −Ns⁻¹ Np Ψp"),
                invariant=parse_condition(rule.invariant(s), known, f"location {s!r} invariant"),
                description=f"secondary joints {', '.join(cs.states[s].secondary)} ({cs.types.get(s, '?')})",
            )
        )
        for target in L:
            if target == s:
                continue
            guard = rule.guard(s, target)
            edges.append(
                Edge(
                    source=s,
                    target=target,
                    label=cs.labels.get(target),
                    guard=parse_condition(guard, known, f"edge {s} -> {target} guard"),
                    reset=CallableReset(
                        dyn.reset(s, target), "quintic maneuvers of the new primary joints (eq. 9)"
                    ),
                    priority=order.index(target) if target in order else len(order),
                )
            )

    q0 = np.array(cs.posture, dtype=float)
    initial_state: dict[str, float] = dict(zip(names, map(float, q0), strict=True))
    for j, name in enumerate(names):
        hold = {"t0": 0.0, "p0": q0[j], "v0": 0.0, "a0": 0.0, "pf": q0[j], "T": 1.0}
        for f in PLAN_FIELDS:
            initial_state[plan_name(name, f)] = float(hold[f])
    labels = tuple(dict.fromkeys(lab for t in L if (lab := cs.labels.get(t)) is not None))
    return HybridAutomaton(
        name=cs.name,
        variables=tuple(variables),
        locations=tuple(locations),
        edges=tuple(edges),
        initial_location=cs.initial_location,
        initial_state=initial_state,
        labels=labels,
        parameters=parameters,
        signals=tuple(signals),
        description=cs.description,
        metadata={
            "plugin": "singularity_avoidance",
            "joints": list(names),
            "plot_variables": list(names),
            "case_study": cs,
        },
        breakpoints=dyn.breakpoints,
    )
