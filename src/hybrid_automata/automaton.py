"""The automaton M = (L, X, A, W, E, Inv, Act) itself: :class:`HybridAutomaton`.

It holds the components of :mod:`hybrid_automata.components`, freezes its mappings, has
:func:`hybrid_automata.model_validation.validate_automaton` check the whole at construction
and offers the look-ups the simulator and the tools use (locations, outgoing edges, signals,
state vectors, the expression namespace).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from .components import Edge, FloatArray, InitialSet, Input, Location, Signal
from .errors import UnknownLocationError, UnknownVariableError, known_list
from .model_validation import validate_automaton

__all__ = ["HybridAutomaton"]


def _freeze(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True)
class HybridAutomaton:
    """The automaton M = (L, X, A, W, E, Inv, Act), validated at construction.

    ``parameters`` are named constants usable in every expression. ``initial_location`` and
    ``initial_state`` (a value for every variable) define the initial condition.
    ``breakpoints`` are times where a flow is not smooth (e.g. where an input's profile
    changes): the integrator stops and restarts there, without a jump, so that no step
    straddles them. A callable ``breakpoints(t, y)`` may give state-dependent times.
    """

    name: str
    variables: tuple[str, ...]
    locations: tuple[Location, ...]
    edges: tuple[Edge, ...]
    initial_location: str
    initial_state: Mapping[str, float]
    labels: tuple[str, ...] = ()
    inputs: tuple[Input, ...] = ()
    parameters: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    signals: tuple[Signal, ...] = ()
    description: str = ""
    metadata: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    breakpoints: tuple[float, ...] | Callable[[float, FloatArray], Iterable[float]] = ()
    initial_set: InitialSet | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "variables", tuple(self.variables))
        object.__setattr__(self, "locations", tuple(self.locations))
        object.__setattr__(self, "edges", tuple(self.edges))
        object.__setattr__(self, "labels", tuple(self.labels))
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "signals", tuple(self.signals))
        object.__setattr__(self, "parameters", _freeze({k: float(v) for k, v in self.parameters.items()}))
        object.__setattr__(self, "initial_state", _freeze(dict(self.initial_state)))
        object.__setattr__(self, "metadata", _freeze(self.metadata))
        if not callable(self.breakpoints):
            object.__setattr__(self, "breakpoints", tuple(sorted(float(b) for b in self.breakpoints)))
        validate_automaton(self)

    # -- look-ups -------------------------------------------------------------------------
    @property
    def location_names(self) -> tuple[str, ...]:
        return tuple(loc.name for loc in self.locations)

    def location(self, name: str) -> Location:
        """The location called ``name``; :class:`UnknownLocationError` otherwise."""
        for loc in self.locations:
            if loc.name == name:
                return loc
        raise UnknownLocationError(
            f"unknown location {name!r}; known locations: {known_list(self.location_names)}"
        )

    def outgoing(self, name: str) -> tuple[tuple[int, Edge], ...]:
        """``(index, edge)`` pairs leaving ``name``, in firing order (priority, then index)."""
        out = [(i, e) for i, e in enumerate(self.edges) if e.source == name]
        return tuple(sorted(out, key=lambda p: (p[1].priority, p[0])))

    def signal(self, name: str) -> Signal:
        for s in self.signals:
            if s.name == name:
                return s
        raise UnknownVariableError(
            f"unknown signal {name!r}; known signals: {known_list(s.name for s in self.signals)}"
        )

    def state_vector(self, state: Mapping[str, float]) -> FloatArray:
        """The state ``{name: value}`` as a vector in the order of :attr:`variables`."""
        return np.array([float(state[v]) for v in self.variables], dtype=float)

    def state_dict(self, y: Iterable[float]) -> dict[str, float]:
        """The vector ``y`` as ``{name: value}`` (Python floats)."""
        if isinstance(y, np.ndarray) and y.dtype == np.float64 and y.shape == (len(self.variables),):
            return dict(zip(self.variables, y.tolist(), strict=True))  # (floats already)
        return {v: float(x) for v, x in zip(self.variables, y, strict=True)}

    @property
    def namespace(self) -> tuple[str, ...]:
        """Every name an expression may use (besides ``t`` and ``pi``), location-independent."""
        return (
            *self.parameters,
            *self.variables,
            *(w.name for w in self.inputs),
            *(s.name for s in self.signals),
        )

    def with_changes(self, **changes: Any) -> HybridAutomaton:
        """A validated copy with some fields replaced (e.g. ``initial_state=...``)."""
        fields = {f: getattr(self, f) for f in self.__dataclass_fields__}
        fields.update(changes)
        return HybridAutomaton(**fields)

    # -- display (see hybrid_automata.display) ---------------------------------------------
    def __repr__(self) -> str:
        from .display import automaton_repr

        return automaton_repr(self)

    def _repr_svg_(self) -> str:
        """The diagram in a notebook (Graphviz, else matplotlib)."""
        from .display import automaton_svg

        return automaton_svg(self)
