"""Parallel composition of instantiated components, built on demand.

A product location is a tuple with one location per component. Its flow is the union of the
components' flows (each variable is controlled by at most one component; a variable no
component controls has derivative 0), its invariant the conjunction of theirs, and it is
urgent when any component location is. Its outgoing edges are

* for each edge whose label is ``None`` or belongs to no other component's alphabet: that edge
  alone (the other components stay where they are);
* for each label shared by several components: one edge per combination of one edge with that
  label from the current location of *every* component whose alphabet holds it (if one of them
  has no such edge, the label is blocked there). The guard is the conjunction, the reset the
  union (two components assigning one variable is an error), the priority the smallest,
  the urgency "urgent" when any participant is urgent.

The product is never built up front: :meth:`Network.location` and :meth:`Network.outgoing`
compute one product location and its edges when first asked, and cache them.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

from ..errors import ModelError, known_list
from ..expressions import Condition, parse_condition, parse_expression
from ..model import Edge, InitialSet, Location
from .templates import ComponentEdge, InstantiatedComponent

__all__ = ["Network", "ProductKey"]

#: A product location: one location name per component, in component order.
ProductKey = tuple[str, ...]

#: Separator of component location names in a product location's name.
SEPARATOR = "__"


def _condition(text: str, where: str) -> Condition:
    """Parse condition text; ``true``/``false`` are the constant conditions."""
    low = text.strip().lower()
    return parse_condition(True if low == "true" else False if low == "false" else text, None, where)


def _conj(texts: Sequence[str]) -> str:
    parts = [t for t in texts if t.strip().lower() != "true"]
    if not parts:
        return "true"
    if any(t.strip().lower() == "false" for t in parts):
        return "false"
    return parts[0] if len(parts) == 1 else " and ".join(f"({t})" for t in parts)


@dataclass
class Network:
    """Components composed in parallel over shared variables and labels.

    ``variables`` is the network's state (every component variable is one of them);
    ``parameters`` the network-level constants; ``initial_locations`` one location per
    component (or a product location name); ``initial_state`` a value per variable.
    """

    name: str
    components: tuple[InstantiatedComponent, ...]
    variables: tuple[str, ...]
    parameters: Mapping[str, float] = field(default_factory=dict)
    initial_locations: Mapping[str, str] = field(default_factory=dict)
    initial_state: Mapping[str, float] = field(default_factory=dict)
    initial_set: InitialSet | None = None
    description: str = ""
    metadata: Mapping[str, object] = field(default_factory=dict)
    #: False when the initial locations were chosen by invariant (no ``initial.location``):
    #: sampled points then choose theirs the same way.
    explicit_initial: bool = True

    def __post_init__(self) -> None:
        self._locations: dict[ProductKey, Location] = {}
        self._names: dict[str, ProductKey] = {}
        self._outgoing: dict[ProductKey, list[Edge]] = {}
        self._check()

    # -- structure ------------------------------------------------------------------------
    def _check(self) -> None:
        if not self.components:
            raise ModelError(f"network {self.name!r} needs at least one component")
        seen: set[str] = set()
        for c in self.components:
            if c.name in seen:
                raise ModelError(f"network {self.name!r}: duplicate instance name {c.name!r}")
            seen.add(c.name)
        variables = set(self.variables)
        self.controller: dict[str, str] = {}
        for c in self.components:
            unknown = [v for v in c.variables if v not in variables]
            if unknown:
                raise ModelError(
                    f"instance {c.name!r}: variable {unknown[0]!r} is not a network variable; "
                    f"network variables: {known_list(self.variables)}"
                )
            for v in c.controlled:
                if v in self.controller:
                    raise ModelError(
                        f"variable {v!r} is controlled by both {self.controller[v]!r} and {c.name!r} "
                        "(at most one component may define its flow; bind it as an input of the other)"
                    )
                self.controller[v] = c.name
        self.alphabet: dict[str, list[int]] = {}
        for i, c in enumerate(self.components):
            for lab in c.labels:
                self.alphabet.setdefault(lab, []).append(i)
        self.labels: tuple[str, ...] = tuple(self.alphabet)
        for c in self.components:
            for e in c.edges:
                if e.label is not None and e.label not in c.labels:
                    raise ModelError(
                        f"instance {c.name!r}: edge {e.source} -> {e.target} has unknown "
                        f"label {e.label!r}; labels: {known_list(c.labels)}"
                    )

    @property
    def varying(self) -> tuple[int, ...]:
        """Indices of the components with more than one location (they name product locations)."""
        idx = tuple(i for i, c in enumerate(self.components) if len(c.locations) > 1)
        return idx or (0,)

    def name_of(self, key: ProductKey) -> str:
        """The product location's name: its varying components' locations joined by ``__``."""
        name = SEPARATOR.join(key[i] for i in self.varying)
        other = self._names.setdefault(name, key)
        if other != key:
            raise ModelError(
                f"product locations {other} and {key} would both be named {name!r}; "
                "rename a component location (names must not contain '__')"
            )
        return name

    def key_of(self, name: str) -> ProductKey:
        """The product location called ``name`` (single-location components filled in)."""
        if name in self._names:
            return self._names[name]
        parts = name.split(SEPARATOR) if len(self.varying) > 1 else [name]
        if len(parts) != len(self.varying):
            raise ModelError(f"{name!r} is not a location of network {self.name!r}")
        key = [next(iter(c.locations)) for c in self.components]
        for i, part in zip(self.varying, parts, strict=True):
            if part not in self.components[i].locations:
                raise ModelError(
                    f"{name!r} is not a location of network {self.name!r}: instance "
                    f"{self.components[i].name!r} has no location {part!r}; its locations: "
                    f"{known_list(self.components[i].locations)}"
                )
            key[i] = part
        self.name_of(tuple(key))
        return tuple(key)

    def initial_key(self) -> ProductKey:
        key: list[str] = []
        for c in self.components:
            loc = self.initial_locations.get(c.name)
            if loc is None:
                if len(c.locations) == 1:
                    loc = next(iter(c.locations))
                else:
                    raise ModelError(
                        f"network {self.name!r}: no initial location for instance {c.name!r}; "
                        f"its locations: {known_list(c.locations)}"
                    )
            if loc not in c.locations:
                raise ModelError(
                    f"initial location {loc!r} of instance {c.name!r} is unknown; "
                    f"its locations: {known_list(c.locations)}"
                )
            key.append(loc)
        return tuple(key)

    # -- on-the-fly product ---------------------------------------------------------------
    def location(self, key: ProductKey) -> Location:
        """The product location ``key`` (built on first request)."""
        loc = self._locations.get(key)
        if loc is not None:
            return loc
        name = self.name_of(key)
        flows: dict[str, str] = {}
        algebraic: dict[str, str] = {}
        invariants: list[str] = []
        urgent = False
        for c, lname in zip(self.components, key, strict=True):
            cl = c.locations[lname]
            flows.update(cl.flow)
            algebraic.update(cl.algebraic)
            invariants.append(cl.invariant)
            urgent = urgent or cl.urgent
        where = f"location {name!r}"
        flow = {v: parse_expression(flows.get(v, "0"), None, f"{where} flow {v!r}") for v in self.variables}
        alg = {z: parse_expression(e, None, f"{where} algebraic {z!r}") for z, e in algebraic.items()}
        loc = Location(
            name,
            MappingProxyType(flow),
            _condition(_conj(invariants), f"{where} invariant"),
            MappingProxyType(alg),
            urgent=urgent,
        )
        self._locations[key] = loc
        return loc

    def outgoing(self, key: ProductKey) -> list[Edge]:
        """The edges leaving product location ``key``, in component then declaration order."""
        edges = self._outgoing.get(key)
        if edges is not None:
            return edges
        edges = []
        done_labels: set[str] = set()
        for i, c in enumerate(self.components):
            for e in c.outgoing(key[i]):
                if e.label is None or len(self.alphabet[e.label]) == 1:
                    edges.append(self._product_edge(key, [(i, e)]))
                elif e.label not in done_labels:
                    done_labels.add(e.label)
                    edges.extend(self._synchronised(key, e.label))
        self._outgoing[key] = edges
        return edges

    def _synchronised(self, key: ProductKey, label: str) -> list[Edge]:
        choices = []
        for i in self.alphabet[label]:
            options = [(i, e) for e in self.components[i].outgoing(key[i]) if e.label == label]
            if not options:
                return []
            choices.append(options)
        return [self._product_edge(key, list(combo)) for combo in itertools.product(*choices)]

    def _product_edge(self, key: ProductKey, parts: list[tuple[int, ComponentEdge]]) -> Edge:
        target = list(key)
        reset: dict[str, str] = {}
        owner: dict[str, str] = {}
        for i, e in parts:
            target[i] = e.target
            for v, text in e.reset.items():
                if v in reset:
                    raise ModelError(
                        f"synchronised edges of {owner[v]!r} and {self.components[i].name!r} both assign "
                        f"{v!r} (label {e.label!r})"
                    )
                reset[v], owner[v] = text, self.components[i].name
        source_name, target_name = self.name_of(key), self.name_of(tuple(target))
        where = f"edge {source_name} -> {target_name}"
        urgencies = [e.urgency for _, e in parts]
        urgency = "urgent" if "urgent" in urgencies else ("forced" if "forced" in urgencies else None)
        return Edge(
            source=source_name,
            target=target_name,
            label=parts[0][1].label,
            guard=_condition(_conj([e.guard for _, e in parts]), f"{where} guard"),
            reset=MappingProxyType(
                {v: parse_expression(x, None, f"{where} reset {v!r}") for v, x in reset.items()}
            ),
            priority=min(e.priority for _, e in parts),
            urgency=urgency,
        )

    def reachable(self, limit: int = 100_000) -> list[ProductKey]:
        """Product locations reachable from the initial one along edges (guards ignored)."""
        start = self.initial_key()
        order, seen, stack = [start], {start}, [start]
        if self.initial_set is not None:
            for name in self.initial_set.locations:
                k = self.key_of(name)
                if k not in seen:
                    seen.add(k)
                    order.append(k)
                    stack.append(k)
        while stack:
            key = stack.pop()
            for e in self.outgoing(key):
                nxt = self._names[e.target]
                if nxt not in seen:
                    if len(seen) >= limit:
                        raise ModelError(
                            f"network {self.name!r}: more than {limit} reachable product "
                            "locations; simulate it on the fly instead of flattening"
                        )
                    seen.add(nxt)
                    order.append(nxt)
                    stack.append(nxt)
        return order
