"""Pydantic models of the generic spec format, and its JSON Schema.

Every model forbids unknown keys. Expressions are kept as text here (numbers are accepted
where an expression is expected); :mod:`.compilation` parses and checks them
(for :mod:`.build_automaton`). The JSON Schema
shipped as ``spec.schema.json`` is generated from these models by :func:`spec_json_schema`
(a test checks that the shipped file is up to date).
"""

from __future__ import annotations

import json
import types
import typing
from pathlib import Path as FilePath
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictInt, StrictStr

from .network_schema import ComponentSpec, InstanceSpec
from .primitives import ConditionText, ExprText, Name, Number, PositiveNumber

__all__ = [
    "SCHEMA_FILE",
    "EdgeSpec",
    "ImplicitSpec",
    "InitialSpec",
    "LocationSpec",
    "SimulationSpec",
    "SpecDocument",
    "ZenoSpec",
    "allowed_keys",
    "model_at",
    "spec_json_schema",
    "write_schema",
]

#: The JSON Schema shipped with the package.
SCHEMA_FILE = FilePath(__file__).with_name("spec.schema.json")


METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA", "Euler")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ImplicitSpec(_Strict):
    """One implicit algebraic variable ``z``: ``0 = residual(t, x, w, z)``, solved from ``guess``."""

    residual: ExprText
    guess: Number = 0.0


class LocationSpec(_Strict):
    """A location: ``flow`` gives dx/dt for every variable; ``invariant`` must hold while in it."""

    flow: dict[Name, ExprText] = Field(description="variable -> derivative expression (every variable)")
    invariant: ConditionText = Field(
        default=True, description="condition that must hold while in the location"
    )
    algebraic: dict[Name, ExprText] = Field(
        default_factory=dict, description="explicit algebraic variables z = h(t, x, w), evaluated in order"
    )
    implicit: dict[Name, ImplicitSpec] = Field(
        default_factory=dict, description="implicit algebraic variables: z -> {residual, guess}"
    )
    max_step: PositiveNumber | None = Field(default=None, description="largest solver step in this location")
    description: StrictStr = ""
    urgent: StrictBool = Field(default=False, description="no time may pass in this location")


class EdgeSpec(_Strict):
    """An edge ``source -> target``; fires as soon as ``guard`` holds (urgent semantics)."""

    source: Name
    target: Name
    label: Name | None = None
    guard: ConditionText = True
    reset: dict[Name, ExprText] = Field(
        default_factory=dict, description="variable -> new value from the state before the jump"
    )
    priority: StrictInt = Field(default=0, description="smallest fires first when several edges are enabled")
    urgency: Literal["urgent", "forced"] | None = Field(
        default=None, description="urgent: fire once enabled; forced: only when the invariant ends"
    )


class InitialSpec(_Strict):
    """The initial condition: a location and a value for every variable, and optionally an
    initial set (``box`` of ``[low, high]`` per variable, ``locations``) sampled by
    ``hybrid simulate --sample`` and varied by ``hybrid verify``. Without ``location`` the run
    starts in the first location (of ``locations``, else of all) whose invariant holds at the
    point; a variable missing from ``state`` starts at the centre of its box. For a network,
    ``location`` may map instance -> location."""

    location: Name | dict[Name, Name] | None = None
    state: dict[Name, Number] = Field(default_factory=dict)
    box: dict[Name, tuple[Number, Number]] = Field(default_factory=dict)
    locations: list[Name] = Field(default_factory=list)


class ZenoSpec(_Strict):
    """Zeno detection: ``jumps`` jumps within ``window`` time units end the run."""

    jumps: Annotated[int, Field(strict=True, ge=1)] = 10
    window: PositiveNumber = 1e-2


class SimulationSpec(_Strict):
    """Simulation options (see :class:`hybrid_automata.simulate.SimulationOptions`)."""

    t_end: Number = 10.0
    method: Literal["RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA", "Euler"] = "RK45"
    rtol: PositiveNumber = 1e-8
    atol: PositiveNumber = 1e-10
    max_step: PositiveNumber | None = Field(
        default=None, description="default: (t_end - t0)/100; .inf: unbounded"
    )
    max_jumps: Annotated[int, Field(strict=True, ge=1)] = 10_000
    zeno: ZenoSpec = Field(default_factory=lambda: ZenoSpec())
    event_tol: PositiveNumber = Field(
        default=1e-9, description="relative boundary band: |s| <= event_tol * (1 + scale of s)"
    )
    euler_dt: PositiveNumber = 2e-3
    target_invariant: Literal["check", "ignore"] = Field(
        default="check",
        description="check: an edge is enabled only if the target invariant holds after the reset",
    )
    record: Literal["dense", "samples", "jumps"] = Field(
        default="dense", description="what a run keeps: dense output, solver points, or segment end points"
    )
    max_memory_mb: PositiveNumber = Field(
        default=512.0, description="stop with cause memory_limit when the recorded trajectory passes this"
    )
    transitions: Literal["urgent", "forced"] = Field(
        default="urgent", description="default urgency of edges without 'urgency'"
    )


class SpecDocument(_Strict):
    """A hybrid automaton spec. Without ``plugin``, ``variables``, ``locations`` and
    ``initial`` are required; a plug-in may build the automaton from its own sections."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        title="hybrid automaton spec",
    )

    name: Name
    description: StrictStr = ""
    plugin: Name | None = Field(
        default=None, description="installed plug-in (entry point group hybrid_automata.plugins)"
    )
    parameters: dict[Name, Number] = Field(default_factory=dict, description="named constants")
    variables: list[Name] | None = Field(default=None, description="continuous state variables, in order")
    inputs: dict[Name, ExprText] = Field(
        default_factory=dict, description="external inputs w(t): expressions of t and parameters"
    )
    signals: dict[Name, ExprText] = Field(
        default_factory=dict,
        description="derived quantities (expressions of t, variables, inputs, earlier signals)",
    )
    labels: list[Name] = Field(default_factory=list, description="edge labels")
    locations: dict[Name, LocationSpec] | None = None
    edges: list[EdgeSpec] = Field(default_factory=list)
    initial: InitialSpec | None = None
    components: dict[Name, ComponentSpec] | None = Field(default=None, description="network templates")
    network: dict[Name, InstanceSpec] | None = Field(default=None, description="instances of components")
    simulation: SimulationSpec = Field(default_factory=lambda: SimulationSpec())
    verify: Any = Field(default=None, description="verification section (checked by hybrid verify)")


def _unwrap(annotation: Any) -> list[Any]:
    """The model classes and containers reachable from a field annotation."""
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        return _unwrap(typing.get_args(annotation)[0])
    if origin is typing.Union or origin is types.UnionType:
        return [x for a in typing.get_args(annotation) for x in _unwrap(a)]
    return [annotation]


def model_at(path: tuple[str | int, ...]) -> type[BaseModel] | None:
    """The model class describing the mapping at ``path`` of a spec document, if any."""
    current: list[Any] = [SpecDocument]
    for part in path:
        nxt: list[Any] = []
        for ann in current:
            if isinstance(ann, type) and issubclass(ann, BaseModel):
                if isinstance(part, str) and part in ann.model_fields:
                    nxt.extend(_unwrap(ann.model_fields[part].annotation))
            elif typing.get_origin(ann) is dict and isinstance(part, str):
                nxt.extend(_unwrap(typing.get_args(ann)[1]))
            elif typing.get_origin(ann) is list and isinstance(part, int):
                nxt.extend(_unwrap(typing.get_args(ann)[0]))
        current = nxt
    for ann in current:
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            return ann
    return None


def allowed_keys(path: tuple[str | int, ...]) -> list[str]:
    """Keys allowed in the mapping at ``path`` (empty if unknown)."""
    model = model_at(path)
    return sorted(model.model_fields) if model is not None else []


def spec_json_schema() -> dict[str, Any]:
    """The JSON Schema of the generic spec format (plug-in sections are not included)."""
    schema = SpecDocument.model_json_schema()
    # A plug-in adds its own top-level sections: unknown top-level keys are only an error,
    # and variables/locations/initial only required, when there is no plug-in.
    schema.pop("additionalProperties", None)
    schema["if"] = {"not": {"required": ["plugin"]}}
    schema["then"] = {
        "required": ["variables", "initial"],
        "propertyNames": {"enum": sorted(SpecDocument.model_fields)},
    }
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["$id"] = "https://hybrid-automata.invalid/spec.schema.json"
    return schema


def schema_text() -> str:
    """The schema as the text of ``spec.schema.json``."""
    return json.dumps(spec_json_schema(), indent=2, sort_keys=True) + "\n"


def write_schema(path: str | FilePath = SCHEMA_FILE) -> None:
    """Regenerate ``spec.schema.json``
    (or run ``hybrid schema -o src/hybrid_automata/spec/spec.schema.json``)."""
    from ..io import atomic_write_text

    atomic_write_text(path, schema_text())


__all__ += ["METHODS", "schema_text"]
