"""The spec plug-in ``singularity_avoidance``: builds the avoidance automaton from a spec.

A spec with ``plugin: singularity_avoidance`` describes a case study in four sections that
this plug-in owns (the framework validates the others, e.g. ``simulation`` and ``verify``):

``robot``      the planar serial chain and its initial posture (:mod:`.chain`);
``states``     kinematic states: secondary joints, singular vicinity, edge label (:mod:`.spec`);
``task``       the end-effector task (:mod:`.task`);
``avoidance``  locations L, thresholds and every reconstruction choice (:mod:`.config`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pydantic import BaseModel, ValidationError

from hybrid_automata.errors import HybridAutomatonError, known_list
from hybrid_automata.model import HybridAutomaton
from hybrid_automata.plugins import PluginContext

from .avoidance import CaseStudy, build_automaton
from .cache import DeterminantCache
from .config import AvoidanceSpec
from .kinematics import end_effector_pose
from .spec import _pydantic_problems, robot_document_from_data
from .states import KinematicState, classify
from .task import EndEffectorTask, TaskSpec

__all__ = ["PLUGIN", "SingularityAvoidancePlugin", "case_study_from_data"]

Path = tuple[str | int, ...]
Problems = list[tuple[Path, str]]


def _validate(model: type[BaseModel], data: Mapping[str, Any], key: str, problems: Problems) -> Any:
    raw = data.get(key)
    if raw is None:
        problems.append(((), f"missing required section {key!r}"))
        return None
    try:
        return model.model_validate(raw)
    except ValidationError as exc:
        problems.extend(_pydantic_problems(exc, model, raw, (key,)))
        return None


def case_study_from_data(
    data: Mapping[str, Any], source: str = "<spec>"
) -> tuple[CaseStudy | None, Problems]:
    """Validate the plug-in's sections of ``data``; return the case study or the problems."""
    document, problems = robot_document_from_data(data, source)
    task_spec: TaskSpec | None = _validate(TaskSpec, data, "task", problems)
    avoid: AvoidanceSpec | None = _validate(AvoidanceSpec, data, "avoidance", problems)
    if document is None or task_spec is None or avoid is None:
        return None, problems
    chain = document.chain
    joints = set(chain.names)
    declared = list(document.states)
    for i, loc in enumerate(avoid.locations):
        if loc not in document.states:
            problems.append(
                (("avoidance", "locations", i), f"unknown state {loc!r}; states: {known_list(declared)}")
            )
    if len(set(avoid.locations)) != len(avoid.locations):
        problems.append((("avoidance", "locations"), "a state is listed twice"))
    if avoid.initial is not None and avoid.initial not in avoid.locations:
        problems.append(
            (
                ("avoidance", "initial"),
                f"initial state {avoid.initial!r} is not a location; "
                f"locations: {known_list(avoid.locations)}",
            )
        )
    for i, name in enumerate(avoid.tie_break or []):
        if name not in avoid.locations:
            problems.append(
                (
                    ("avoidance", "tie_break", i),
                    f"unknown location {name!r}; locations: {known_list(avoid.locations)}",
                )
            )
    checks: list[tuple[Path, list[str]]] = [
        (("avoidance", "maneuver", "durations"), list(avoid.maneuver.durations)),
        (("avoidance", "maneuver", "alpha_joints"), list(avoid.maneuver.alpha_joints or [])),
        (("avoidance", "recovery", "posture"), list(avoid.recovery.posture)),
        (("avoidance", "recovery", "joints"), list(avoid.recovery.joints or [])),
    ]
    for path, names in checks:
        for name in names:
            if name not in joints:
                problems.append(((*path, name), f"unknown joint {name!r}; joints: {known_list(joints)}"))
    for j, T in avoid.maneuver.durations.items():
        if not T > 0:
            problems.append(
                (("avoidance", "maneuver", "durations", j), f"duration must be positive, got {T}")
            )
    states: dict[str, KinematicState] = {}
    for name in document.states:
        try:
            spec = document.states[name]
            states[name] = KinematicState.build(chain, name, spec.secondary, spec.vicinity)
        except HybridAutomatonError as exc:
            problems.append((("states", name, "vicinity"), str(exc)))
    if problems:
        return None, problems
    initial_secondary = document.initial_secondary or tuple(states[avoid.locations[0]].secondary)
    sets = classify(chain, initial_secondary, cache=DeterminantCache(disk=False))  # memo per process
    by_set = {frozenset(s.secondary): str(s.type) for s in sets}
    types = {name: by_set.get(frozenset(st.secondary), "unknown") for name, st in states.items()}
    posture = tuple(float(v) for v in chain.initial_posture)
    xi0 = end_effector_pose(chain, chain.initial_posture)
    task = EndEffectorTask.from_spec(task_spec, [float(v) for v in xi0])
    labels = {name: spec.label for name, spec in document.states.items() if spec.label is not None}
    cs = CaseStudy(
        name=str(data.get("name", "singularity_avoidance")),
        chain=chain,
        states=states,
        types=types,
        labels=labels,
        task=task,
        config=avoid,
        posture=posture,
        description=str(data.get("description", "")),
    )
    init = cs.initial_location
    if not cs.is_constant(init):
        g = states[init].gamma(chain.initial_posture)
        if g < avoid.gamma_tol:
            problems.append(
                (
                    ("robot", "initial"),
                    f"the initial posture gives gamma_{init} = {g:.6g} < "
                    f"gamma_tol = {avoid.gamma_tol:g}: it violates the invariant of {init!r}",
                )
            )
            return None, problems
    return cs, problems


class SingularityAvoidancePlugin:
    """Spec plug-in building :func:`~singularity_avoidance.avoidance.build_automaton`."""

    name = "singularity_avoidance"
    sections: Mapping[str, str] = {
        "robot": "planar serial chain: joints, geometry, initial posture",
        "states": "kinematic states: secondary joints, singular vicinity, entering-edge label",
        "task": "end-effector task: duration and moves",
        "avoidance": "locations, thresholds, CLIK gain, maneuvers, recovery, tie-break",
    }

    def build(self, context: PluginContext) -> HybridAutomaton | None:
        cs, problems = case_study_from_data(context.document, context.source)
        for path, message in problems:
            context.issue(path, message)
        if cs is None:
            return None
        return build_automaton(cs)


#: The object registered under the entry point ``hybrid_automata.plugins: singularity_avoidance``.
PLUGIN = SingularityAvoidancePlugin()
