"""Formal hybrid automata M = (L, X, A, W, E, Inv, Act): model, safe expressions,
event-accurate simulation, YAML specs, diagrams and property-based verification.

The framework knows nothing about any application; plug-ins (entry-point group
``hybrid_automata.plugins``) add spec sections, signals and commands.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("hybrid-automata")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = ["__version__"]
