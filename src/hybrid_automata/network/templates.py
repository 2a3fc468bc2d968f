"""Components (templates of automata) and their instances.

A :class:`Component` is an automaton written with its own local names: variables, labels,
parameters (constants with optional default values), locations and edges, every expression as
text of the expression language. An :class:`Instance` binds a component into a network: each
template variable or label is renamed to a network name (unbound ones become local to the
instance: ``<instance>_<name>``), and each parameter takes a per-instance value (a number) or is
renamed to a network parameter. :func:`instantiate` applies the renaming to every expression
(by rewriting the checked Python AST, so a name is renamed only where it is a name).
"""

from __future__ import annotations

import ast
from collections.abc import Mapping
from dataclasses import dataclass, field

from ..errors import ModelError, known_list
from ..expressions import FUNCTIONS, RESERVED

__all__ = [
    "Component",
    "ComponentEdge",
    "ComponentLocation",
    "Instance",
    "InstantiatedComponent",
    "instantiate",
    "rename_text",
]


@dataclass(frozen=True)
class ComponentLocation:
    """A location of a component: the flows of the variables the component controls (text), the
    invariant (text) and whether it is urgent (no time may pass)."""

    name: str
    flow: Mapping[str, str]
    invariant: str = "true"
    urgent: bool = False
    #: Explicit algebraic variables (local to the instance: renamed ``<instance>_<name>``
    #: unless bound), e.g. location indicators.
    algebraic: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class ComponentEdge:
    """An edge of a component (texts in the component's own names)."""

    source: str
    target: str
    label: str | None = None
    guard: str = "true"
    reset: Mapping[str, str] = field(default_factory=dict)
    priority: int = 0
    urgency: str | None = None


@dataclass(frozen=True)
class Component:
    """A template automaton. ``parameters`` maps each parameter to its default (``None``: every
    instance must give a value). The variables it controls are those its flows define."""

    name: str
    variables: tuple[str, ...]
    locations: tuple[ComponentLocation, ...]
    edges: tuple[ComponentEdge, ...] = ()
    labels: tuple[str, ...] = ()
    parameters: Mapping[str, float | None] = field(default_factory=dict)
    description: str = ""

    @property
    def controlled(self) -> tuple[str, ...]:
        """Variables whose derivative some location of the component defines."""
        seen = {v for loc in self.locations for v in loc.flow}
        return tuple(v for v in self.variables if v in seen)


@dataclass(frozen=True)
class Instance:
    """``component`` bound into a network as ``name``.

    ``bind`` maps template variables, labels and parameters to network names; ``constants``
    gives per-instance parameter values (a number). Unbound variables and labels become local:
    ``<name>_<template name>``.
    """

    name: str
    component: Component
    bind: Mapping[str, str] = field(default_factory=dict)
    constants: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class InstantiatedComponent:
    """An instance with every name rewritten to network names (texts ready to parse)."""

    name: str
    component: str
    variables: tuple[str, ...]
    controlled: tuple[str, ...]
    labels: tuple[str, ...]
    locations: Mapping[str, ComponentLocation]
    edges: tuple[ComponentEdge, ...]
    parameters: Mapping[str, float]

    @property
    def location_names(self) -> tuple[str, ...]:
        return tuple(self.locations)

    def outgoing(self, location: str) -> list[ComponentEdge]:
        return [e for e in self.edges if e.source == location]


class _Renamer(ast.NodeTransformer):
    def __init__(self, mapping: Mapping[str, str]) -> None:
        self.mapping = mapping

    def visit_Call(self, node: ast.Call) -> ast.AST:
        node.args = [self.visit(a) for a in node.args]  # the function name is never renamed
        return node

    def visit_Name(self, node: ast.Name) -> ast.AST:
        new = self.mapping.get(node.id)
        if new is None:
            return node
        try:
            value = float(new)
        except ValueError:
            return ast.copy_location(ast.Name(id=new, ctx=node.ctx), node)
        return ast.copy_location(ast.Constant(value=value), node)


def rename_text(text: str, mapping: Mapping[str, str], where: str = "") -> str:
    """``text`` with every name in ``mapping`` replaced (by a name, or by a number's text)."""
    if text.strip().lower() in ("true", "false"):
        return text.strip().lower()
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ModelError(f"{where}: cannot parse {text!r}: {exc.msg}") from None
    if not any(isinstance(n, ast.Name) and n.id in mapping for n in ast.walk(tree)):
        return text.strip()
    return ast.unparse(_Renamer(mapping).visit(tree))


def _renaming(inst: Instance) -> tuple[dict[str, str], dict[str, float]]:
    comp = inst.component
    own = set(comp.variables) | set(comp.labels) | set(comp.parameters)
    own |= {z for loc in comp.locations for z in loc.algebraic}
    unknown = sorted(set(inst.bind) - own)
    if unknown:
        raise ModelError(
            f"instance {inst.name!r}: binds unknown name {unknown[0]!r} of component {comp.name!r}; "
            f"known: {known_list(own)}"
        )
    bad_const = sorted(set(inst.constants) - set(comp.parameters))
    if bad_const:
        raise ModelError(
            f"instance {inst.name!r}: constant {bad_const[0]!r} is not a parameter of component "
            f"{comp.name!r}; parameters: {known_list(comp.parameters)}"
        )
    mapping: dict[str, str] = {}
    algebraic = [z for loc in comp.locations for z in loc.algebraic]
    for name in (*comp.variables, *comp.labels, *algebraic):
        mapping[name] = inst.bind.get(name, f"{inst.name}_{name}")
    params: dict[str, float] = {}
    for p, default in comp.parameters.items():
        if p in inst.constants:
            mapping[p] = repr(float(inst.constants[p]))
        elif p in inst.bind:
            mapping[p] = inst.bind[p]
        elif default is not None:
            mapping[p] = repr(float(default))
        else:
            raise ModelError(
                f"instance {inst.name!r}: parameter {p!r} of component {comp.name!r} has no value "
                "(give it under constants, or bind it to a network parameter)"
            )
    for old, new in mapping.items():
        if new in RESERVED and new not in FUNCTIONS and not _is_number(new):
            raise ModelError(f"instance {inst.name!r}: {old!r} is bound to the reserved name {new!r}")
    return mapping, params


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def instantiate(inst: Instance) -> InstantiatedComponent:
    """Rewrite ``inst.component`` in network names (see :class:`Instance`)."""
    comp = inst.component
    mapping, params = _renaming(inst)
    where = f"instance {inst.name!r} ({comp.name})"

    def ren(text: str, what: str) -> str:
        return rename_text(str(text), mapping, f"{where} {what}")

    locations: dict[str, ComponentLocation] = {}
    for loc in comp.locations:
        locations[loc.name] = ComponentLocation(
            loc.name,
            {mapping[v]: ren(e, f"location {loc.name!r} flow {v!r}") for v, e in loc.flow.items()},
            ren(loc.invariant, f"location {loc.name!r} invariant"),
            loc.urgent,
            {mapping[z]: ren(e, f"location {loc.name!r} algebraic {z!r}") for z, e in loc.algebraic.items()},
        )
    edges = tuple(
        ComponentEdge(
            e.source,
            e.target,
            mapping.get(e.label, e.label) if e.label is not None else None,
            ren(e.guard, f"edge {e.source} -> {e.target} guard"),
            {mapping[v]: ren(x, f"edge {e.source} -> {e.target} reset {v!r}") for v, x in e.reset.items()},
            e.priority,
            e.urgency,
        )
        for e in comp.edges
    )
    return InstantiatedComponent(
        name=inst.name,
        component=comp.name,
        variables=tuple(mapping[v] for v in comp.variables),
        controlled=tuple(mapping[v] for v in comp.controlled),
        labels=tuple(mapping[lab] for lab in comp.labels),
        locations=locations,
        edges=edges,
        parameters=params,
    )
