"""Plug-in discovery through entry points.

Two entry-point groups extend the framework without editing it:

``hybrid_automata.commands``
    ``NAME = "module:register"``; ``register(subparsers)`` adds one sub-command to the
    ``hybrid`` command line (built-in commands use the same mechanism). The sub-parser sets
    ``handler=run`` with ``run(args) -> int`` (exit code: 0 ok, 1 failed run, 2 invalid input).

``hybrid_automata.plugins``
    ``NAME = "module:PLUGIN"``; a spec with ``plugin: NAME`` is built by that object, which
    follows the :class:`SpecPlugin` protocol: it owns some extra top-level sections of the
    spec and returns the :class:`~hybrid_automata.model.HybridAutomaton` they describe.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib.metadata import EntryPoint, entry_points
from typing import Any, Protocol, runtime_checkable

from .errors import PluginError, known_list
from .model import HybridAutomaton

__all__ = [
    "COMMANDS_GROUP",
    "PLUGINS_GROUP",
    "PluginContext",
    "SpecPlugin",
    "command_entry_points",
    "load_plugin",
    "plugin_names",
]

COMMANDS_GROUP = "hybrid_automata.commands"
PLUGINS_GROUP = "hybrid_automata.plugins"

Path = tuple[str | int, ...]


@dataclass
class PluginContext:
    """What a spec plug-in receives to build its automaton.

    ``document`` is the whole spec as plain data (``--set`` overrides already applied),
    ``source`` the file name for messages, ``generic`` the framework's own validated
    sections (parameters, variables, simulation ...) as plain data. ``locate(path)`` gives the
    ``(line, column)`` of an element (1-based) and ``issue(path, message)`` records a
    problem; the loader raises one :class:`~hybrid_automata.errors.SpecError` listing every
    recorded problem with ``file:line:column: path: message``.
    """

    document: Mapping[str, Any]
    source: str
    generic: Mapping[str, Any]
    locate: Callable[[Path], tuple[int, int]]
    issues: list[tuple[Path, str]] = field(default_factory=list)

    def issue(self, path: Path, message: str) -> None:
        self.issues.append((tuple(path), message))


@runtime_checkable
class SpecPlugin(Protocol):
    """A spec plug-in. ``sections`` maps each top-level key it owns to a one-line summary."""

    name: str
    sections: Mapping[str, str]

    def build(self, context: PluginContext) -> HybridAutomaton | None:
        """Build the automaton, or record issues in ``context`` and return ``None``."""
        ...


@functools.cache
def _entry_points(name: str) -> tuple[EntryPoint, ...]:
    return tuple(sorted(entry_points(group=name), key=lambda ep: ep.name))


def _group(name: str) -> list[EntryPoint]:
    """The entry points of group ``name``, sorted (read once per process: the package
    metadata scan costs milliseconds, and campaigns load a spec per example)."""
    return list(_entry_points(name))


def command_entry_points() -> list[EntryPoint]:
    """Entry points of every ``hybrid`` sub-command, sorted by name."""
    return _group(COMMANDS_GROUP)


def plugin_names() -> list[str]:
    return [ep.name for ep in _group(PLUGINS_GROUP)]


def load_plugin(name: str) -> SpecPlugin:
    """Load the spec plug-in registered as ``name``."""
    matches = [ep for ep in _group(PLUGINS_GROUP) if ep.name == name]
    if not matches:
        raise PluginError(f"unknown plug-in {name!r}; installed plug-ins: {known_list(plugin_names())}")
    try:
        obj = matches[0].load()
    except Exception as exc:  # a broken plug-in must not crash the framework
        raise PluginError(f"plug-in {name!r} failed to load: {type(exc).__name__}: {exc}") from exc
    if isinstance(obj, type):
        obj = obj()
    if not isinstance(obj, SpecPlugin):
        raise PluginError(f"plug-in {name!r} does not provide name, sections and build()")
    return obj
