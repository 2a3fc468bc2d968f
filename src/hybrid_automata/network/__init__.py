"""Networks of automata: components (templates), instances with renaming and per-instance
constants, parallel composition by label synchronisation and shared variables, composed on
the fly for simulation (:class:`ProductAutomaton`) or flattened (:func:`flatten`)."""

from __future__ import annotations

from .compose import Network
from .product import ProductAutomaton, flatten, simulate_network
from .templates import Component, ComponentEdge, ComponentLocation, Instance, instantiate

__all__ = [
    "Component",
    "ComponentEdge",
    "ComponentLocation",
    "Instance",
    "Network",
    "ProductAutomaton",
    "flatten",
    "instantiate",
    "simulate_network",
]
