"""Formal hybrid automata M = (L, X, A, W, E, Inv, Act): model, safe expressions,
event-accurate simulation, YAML specs, diagrams and property-based verification.

The main API is importable from the package itself (loaded on first use, so that
``import hybrid_automata`` and the ``hybrid`` command start fast)::

    from hybrid_automata import load_spec, simulate
    spec = load_spec("specs/bouncing_ball.yaml")
    trajectory = simulate(spec.automaton, spec.options)

In a notebook an automaton shows its diagram and a trajectory a summary with a plot.
``simulate`` and ``render`` are also the names of their modules: the package binds the
modules and makes them callable, so both ``simulate(automaton, options)`` and
``hybrid_automata.simulate.SimulationOptions`` work.
The framework knows nothing about any application; plug-ins (entry-point group
``hybrid_automata.plugins``) add spec sections, signals and commands.
"""

from __future__ import annotations

import inspect
import sys
import types
from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

try:
    __version__ = version("hybrid-automata")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

#: Public name -> module that defines it (imported lazily by ``__getattr__``).
_EXPORTS: dict[str, str] = {
    "load_spec": "spec",
    "LoadedSpec": "spec",
    "simulate": "simulate",
    "SimulationOptions": "simulate",
    "HybridAutomaton": "model",
    "Location": "model",
    "Edge": "model",
    "Input": "model",
    "Signal": "model",
    "location_from_text": "model",
    "edge_from_text": "model",
    "Trajectory": "trajectory",
    "Segment": "trajectory",
    "Jump": "trajectory",
    "Termination": "trajectory",
    "parse_expression": "expressions",
    "parse_condition": "expressions",
    "render": "render",
    "write_diagram": "render",
    "plot_trajectory": "plot",
    "trajectory_figure": "plot",
    "HybridAutomatonError": "errors",
    "SpecError": "errors",
}

__all__ = [
    "Edge",
    "HybridAutomaton",
    "HybridAutomatonError",
    "Input",
    "Jump",
    "LoadedSpec",
    "Location",
    "Segment",
    "Signal",
    "SimulationOptions",
    "SpecError",
    "Termination",
    "Trajectory",
    "__version__",
    "edge_from_text",
    "load_spec",
    "location_from_text",
    "parse_condition",
    "parse_expression",
    "plot_trajectory",
    "render",
    "simulate",
    "trajectory_figure",
    "write_diagram",
]

if TYPE_CHECKING:  # pragma: no cover
    from .errors import HybridAutomatonError, SpecError
    from .expressions import parse_condition, parse_expression
    from .model import Edge, HybridAutomaton, Input, Location, Signal, edge_from_text, location_from_text
    from .plot import plot_trajectory, trajectory_figure
    from .render import render, write_diagram
    from .simulate import SimulationOptions, simulate
    from .spec import LoadedSpec, load_spec
    from .trajectory import Jump, Segment, Termination, Trajectory


#: Submodules named like the function they define: ``hybrid_automata.simulate`` is both.
_CALLABLE_MODULES = frozenset({"simulate", "render"})


class _CallableModule(types.ModuleType):
    """A submodule named like its main function: calling the module calls the function, so
    ``from hybrid_automata import simulate; simulate(automaton, options)`` works while
    ``hybrid_automata.simulate.SimulationOptions`` (and ``import ... as``, ``monkeypatch``) keep
    seeing the module."""

    def _function(self) -> Any:
        return getattr(self, self.__name__.rpartition(".")[2])

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self._function()(*args, **kwargs)

    @property
    def __signature__(self) -> inspect.Signature:
        return inspect.signature(self._function())


class _Package(types.ModuleType):
    """The package module: makes the submodules of :data:`_CALLABLE_MODULES` callable when
    the import system binds them to the package."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _CALLABLE_MODULES and type(value) is types.ModuleType:
            value.__class__ = _CallableModule
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'hybrid_automata' has no attribute {name!r}")
    loaded = import_module(f".{module}", __name__)
    if name in _CALLABLE_MODULES:
        return loaded  # bound (and made callable) by the import itself
    value = getattr(loaded, name)
    globals()[name] = value  # later look-ups skip __getattr__
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
