"""A network as an automaton for the simulator (composed on the fly) and flattened.

:class:`ProductAutomaton` offers what the simulator reads of a
:class:`~hybrid_automata.model.HybridAutomaton` (names, initial condition, ``edges``,
``location``/``outgoing``) while building product locations only when the run enters them;
:meth:`ProductAutomaton.compile_for_simulation` is the simulator's hook. :func:`flatten` builds
the plain automaton of the product locations reachable from the initial ones.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any, cast

import numpy as np

from ..errors import InvalidInitialStateError, ModelError
from ..model import Edge, FloatArray, HybridAutomaton, InitialSet, Location
from ..runtime import CompiledAutomaton, LazyLocations
from ..trajectory import Trajectory
from .compose import Network

__all__ = ["ProductAutomaton", "flatten", "initial_chooser", "initial_stub", "simulate_network"]


class ProductAutomaton:
    """The on-the-fly product of ``network`` (edges are numbered as they are discovered)."""

    inputs: tuple[()] = ()
    signals: tuple[()] = ()
    breakpoints: tuple[float, ...] = ()

    def __init__(
        self,
        network: Network,
        initial_location: str | None = None,
        initial_state: Mapping[str, float] | None = None,
    ) -> None:
        self.network = network
        self.name = network.name
        self.description = network.description
        self.metadata = dict(network.metadata)
        self.variables = tuple(network.variables)
        self.labels = network.labels
        self.parameters = dict(network.parameters)
        self.initial_set = network.initial_set
        self.initial_location = initial_location or network.name_of(network.initial_key())
        self.initial_state = dict(initial_state if initial_state is not None else network.initial_state)
        missing = [v for v in self.variables if v not in self.initial_state]
        if missing:
            raise InvalidInitialStateError(
                f"network {self.name!r}: initial state misses {', '.join(missing)}"
            )
        self.edges: list[Edge] = []
        self._outgoing: dict[str, tuple[tuple[int, Edge], ...]] = {}

    # -- what the simulator and the runtime read ------------------------------------------
    def location(self, name: str) -> Location:
        return self.network.location(self.network.key_of(name))

    def outgoing(self, name: str) -> tuple[tuple[int, Edge], ...]:
        out = self._outgoing.get(name)
        if out is None:
            pairs = []
            for e in self.network.outgoing(self.network.key_of(name)):
                self.edges.append(e)
                pairs.append((len(self.edges) - 1, e))
            out = tuple(sorted(pairs, key=lambda p: (p[1].priority, p[0])))
            self._outgoing[name] = out
        return out

    @property
    def locations(self) -> tuple[Location, ...]:
        """The product locations built so far."""
        return tuple(self.network._locations.values())

    def state_vector(self, state: Mapping[str, float]) -> FloatArray:
        return np.array([float(state[v]) for v in self.variables], dtype=float)

    def state_dict(self, y: Iterable[float]) -> dict[str, float]:
        return {v: float(x) for v, x in zip(self.variables, y, strict=True)}

    def with_changes(self, **changes: Any) -> ProductAutomaton:
        """A copy with another ``initial_state`` and/or ``initial_location``."""
        unknown = set(changes) - {"initial_state", "initial_location"}
        if unknown:
            raise TypeError(f"a network product can only change its initial condition, not {sorted(unknown)}")
        return ProductAutomaton(
            self.network,
            changes.get("initial_location", self.initial_location),
            changes.get("initial_state", self.initial_state),
        )

    def compile_for_simulation(self) -> CompiledAutomaton:
        """The simulator's hook: a compiled automaton whose locations compile on first access."""
        return _LazyCompiled(self)


class _ProductLocations(Mapping[str, Location]):
    """``name -> Location`` of the product, composing a location when first asked for;
    iteration and ``len`` cover the locations composed so far."""

    def __init__(self, product: ProductAutomaton) -> None:
        self.product = product

    def __getitem__(self, name: str) -> Location:
        try:
            return self.product.location(name)
        except ModelError as exc:
            raise KeyError(name) from exc

    def __iter__(self) -> Iterator[str]:
        return iter([loc.name for loc in self.product.locations])

    def __len__(self) -> int:
        return len(self.product.locations)


class _LazyCompiled(CompiledAutomaton):
    def __init__(self, product: ProductAutomaton) -> None:
        # The base class maps ``automaton.locations`` (those composed so far, often none);
        # the runtime's LazyLocations accepts any mapping that builds locations on demand.
        super().__init__(cast(HybridAutomaton, product))
        self.locations = LazyLocations(self, _ProductLocations(product))


def simulate_network(product: ProductAutomaton, options: Any = None, **overrides: Any) -> Trajectory:
    """:func:`~hybrid_automata.simulate.simulate` on the on-the-fly product."""
    from ..simulate import simulate

    return simulate(cast(HybridAutomaton, product), options, **overrides)


def flatten(network: Network, *, limit: int = 100_000) -> HybridAutomaton:
    """The plain automaton of the product locations reachable from the initial ones (guards
    ignored), with the same edges in the same firing order as the on-the-fly product."""
    product = ProductAutomaton(network)
    keys = network.reachable(limit)
    names = [network.name_of(k) for k in keys]
    locations = [network.location(k) for k in keys]
    edges = [e for n in names for _, e in product.outgoing(n)]
    initial_set = network.initial_set
    return HybridAutomaton(
        name=network.name,
        variables=product.variables,
        locations=tuple(locations),
        edges=tuple(edges),
        initial_location=product.initial_location,
        initial_state=product.initial_state,
        labels=network.labels,
        parameters=network.parameters,
        description=network.description,
        metadata={**network.metadata, "network": [c.name for c in network.components]},
        initial_set=InitialSet(initial_set.box, initial_set.locations) if initial_set else None,
    )


def initial_stub(network: Network) -> HybridAutomaton:
    """A plain automaton with only the network's initial product location and no edges: its
    names, initial condition and initial box, without composing the product (for commands that
    simulate on the fly and only need those)."""
    product = ProductAutomaton(network)
    loc = network.location(network.initial_key())
    iset = network.initial_set
    return HybridAutomaton(
        name=network.name,
        variables=product.variables,
        locations=(loc,),
        edges=(),
        initial_location=product.initial_location,
        initial_state=product.initial_state,
        labels=network.labels,
        parameters=network.parameters,
        description=network.description,
        metadata={**network.metadata, "network": [c.name for c in network.components]},
        initial_set=InitialSet(iset.box, ()) if iset else None,
    )


def initial_chooser(product: ProductAutomaton) -> Callable[[dict[str, float]], str]:
    """The initial product location of a sampled point: the spec's when it names one, else the
    first candidate (``initial.locations``, else every product location) whose invariant holds."""
    from ..initial_sets import choose_location, choose_network_location

    network = product.network
    if network.explicit_initial:
        fixed = product.initial_location
        return lambda state: fixed
    candidates = network.initial_set.locations if network.initial_set else ()
    if candidates:
        return lambda state: choose_location(product, state, candidates)
    return lambda state: choose_network_location(product, state)
