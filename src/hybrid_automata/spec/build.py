"""From a spec file to a :class:`~hybrid_automata.model.HybridAutomaton` and
:class:`~hybrid_automata.simulate.SimulationOptions`.

:func:`load_spec` reads the YAML (with positions), applies ``--set`` overrides, loads the
plug-in named by ``plugin:`` (whose sections become allowed top-level keys), validates the
generic sections with the pydantic models of :mod:`.schema` (:mod:`.validation`), builds the
automaton (:mod:`.build_automaton`, or :mod:`.build_network` for a network spec) and checks the
initial state. Every problem found is collected (:mod:`.diagnostics`) and raised at once as one
:class:`~hybrid_automata.errors.SpecError` whose lines read
``file:line:column: path: message``, e.g.
``specs/x.yaml:14:5: edges[2].target: unknown location 'q9'; known: q0, q1, q3``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import HybridAutomatonError, PluginError, SpecError
from ..model import HybridAutomaton, Location
from ..network import Network, flatten
from ..network.product import initial_stub
from ..plugins import PluginContext, SpecPlugin, load_plugin
from ..simulate import SimulationOptions
from .build_automaton import build_automaton
from .build_automaton import initial_set_of as initial_set_of
from .diagnostics import ErrorCollector, describe_path
from .limits import MAX_SPEC_CHARS
from .overrides import apply_overrides
from .schema import SimulationSpec
from .validation import validate_document, validation_messages
from .yaml_source import Path, SourceMap, load_yaml

__all__ = [
    "LoadedSpec",
    "build_automaton",
    "build_options",
    "describe_path",
    "load_spec",
    "validation_messages",
]


@dataclass
class LoadedSpec:
    """A loaded, validated spec.

    ``document`` is the whole spec as plain data with ``--set`` overrides applied (plug-in
    sections and ``verify`` included, unvalidated by the framework); ``source`` maps paths to
    positions; ``overridden`` maps each overridden path to its ``NAME=VALUE``.
    """

    path: str
    document: dict[str, Any]
    automaton: HybridAutomaton
    options: SimulationOptions
    plugin: SpecPlugin | None
    source: SourceMap
    overridden: dict[Path, str] = field(default_factory=dict)
    #: For a network spec (``components:``/``network:``): the network; ``automaton`` is then
    #: its flattened reachable product (or, loaded with ``flatten_network=False``, only the
    #: initial product location), and ``hybrid simulate`` composes it on the fly.
    network: Network | None = None

    def locate(self, path: Path) -> tuple[int, int]:
        """1-based ``(line, column)`` of the element at ``path`` (or its nearest ancestor)."""
        return self.source.locate(tuple(path))

    def error(self, path: Path, message: str) -> str:
        """``file:line:column: a.b[2].c: message`` for the element at ``path``."""
        return ErrorCollector(self.source, self.overridden).format(tuple(path), message)


def build_options(sim: SimulationSpec, t_end: float | None = None) -> SimulationOptions:
    """:class:`SimulationOptions` from the validated ``simulation`` section."""
    return SimulationOptions(
        t_end=float(t_end if t_end is not None else sim.t_end),
        method=sim.method,
        rtol=sim.rtol,
        atol=sim.atol,
        max_step=sim.max_step,
        max_jumps=sim.max_jumps,
        zeno_jumps=sim.zeno.jumps,
        zeno_window=sim.zeno.window,
        event_tol=sim.event_tol,
        euler_dt=sim.euler_dt,
        target_invariant=sim.target_invariant,
        max_memory_mb=sim.max_memory_mb,
        record=sim.record,
        transitions=sim.transitions,
    )


def _check_initial(automaton: Any, options: SimulationOptions, errors: ErrorCollector) -> None:
    """The initial state must satisfy the initial location's invariant, unless an edge leaves at once.
    ``automaton`` is a :class:`HybridAutomaton` or a network's on-the-fly product."""
    from ..runtime import CompiledAutomaton

    try:
        lazy = getattr(automaton, "compile_for_simulation", None)
        ca = lazy() if lazy is not None else CompiledAutomaton(automaton)
        y = automaton.state_vector(automaton.initial_state)
        loc = automaton.location(automaton.initial_location)
        if ca.holds(loc.name, loc.invariant, options.t0, y, tol=options.event_tol):
            return
        for _, edge in automaton.outgoing(loc.name):
            if ca.holds(loc.name, edge.guard, options.t0, y, tol=options.event_tol):
                return
    except (HybridAutomatonError, ArithmeticError, ValueError, np.linalg.LinAlgError):
        return  # reported by the simulator with its own cause
    errors.add(
        ("initial", "state"),
        f"the initial state violates the invariant of location {loc.name!r} "
        f"({_invariant_text(loc)}) and no edge is enabled",
    )


def _invariant_text(loc: Location) -> str:
    from ..expressions import condition_text

    return condition_text(loc.invariant)


#: Parsed spec texts (``(filename, text)`` -> plain data and source map): a campaign loads
#: the same file once per example with different overrides.
_PARSED: dict[tuple[str, str], tuple[Any, SourceMap]] = {}


def _parsed(text: str, filename: str) -> tuple[Any, SourceMap]:
    """``load_yaml(text, filename)``, memoised. The data is the memo's own: the caller must not
    change it (:func:`~.overrides.apply_overrides` works on a copy)."""
    key = (filename, text)
    hit = _PARSED.get(key)
    if hit is None:
        hit = load_yaml(text, filename)
        if len(_PARSED) >= 16:
            _PARSED.clear()  # (safe against other threads loading specs meanwhile)
        _PARSED[key] = hit
    return hit[0], hit[1]


def load_spec(
    path: str | os.PathLike[str],
    overrides: Mapping[str, Any] | None = None,
    t_end: float | None = None,
    *,
    flatten_network: bool = True,
) -> LoadedSpec:
    """Load, validate and build the spec file at ``path``.

    ``overrides`` maps ``--set`` names to values (text is read as YAML, see
    :mod:`.overrides`); ``t_end`` replaces ``simulation.t_end``. Raises
    :class:`~hybrid_automata.errors.SpecError` listing every problem found.
    For a network spec, ``automaton`` is the flattened reachable product; with
    ``flatten_network=False`` it is only the initial product location (see
    :func:`~hybrid_automata.network.product.initial_stub`): simulate ``network`` on the fly.
    """
    filename = os.fspath(path)
    try:
        with open(filename, encoding="utf-8") as fh:
            text = fh.read(MAX_SPEC_CHARS + 1)
    except OSError as exc:
        raise SpecError([f"{filename}: cannot read spec: {exc.strerror or exc}"]) from None
    except UnicodeDecodeError as exc:
        raise SpecError([f"{filename}: cannot read spec: not UTF-8 text ({exc.reason})"]) from None
    if len(text) > MAX_SPEC_CHARS:
        raise SpecError([f"{filename}:1:1: spec file too large (more than {MAX_SPEC_CHARS} characters)"])
    raw, source = _parsed(text, filename)
    if not isinstance(raw, dict):
        raise SpecError([f"{filename}:1:1: (top level): expected a mapping of spec sections, got "
                         f"{type(raw).__name__ if raw is not None else 'an empty document'}"])
    document, overridden = apply_overrides(raw, overrides or {}, filename)
    errors = ErrorCollector(source, overridden)

    plugin: SpecPlugin | None = None
    plugin_name = document.get("plugin")
    sections: tuple[str, ...] = ()
    if isinstance(plugin_name, str) and plugin_name:
        try:
            plugin = load_plugin(plugin_name)
        except PluginError as exc:
            errors.add(("plugin",), str(exc))
            errors.raise_if_any()
        assert plugin is not None
        sections = tuple(plugin.sections)
    generic = {k: v for k, v in document.items() if k not in sections}
    doc, broken = validate_document(generic, sections, errors)

    automaton: HybridAutomaton | None = None
    if plugin is not None:
        context = PluginContext(
            document=document, source=filename, generic=doc.model_dump(), locate=source.locate
        )
        try:
            automaton = plugin.build(context)
        except SpecError:
            raise
        except HybridAutomatonError as exc:
            errors.add(("plugin",), f"plug-in {plugin.name!r}: {exc}")
        except Exception as exc:  # a broken plug-in must not crash the loader with a traceback
            errors.add(("plugin",), f"plug-in {plugin.name!r} failed: {type(exc).__name__}: {exc}")
        for p, message in context.issues:
            errors.add(tuple(p), message)
        errors.raise_if_any()
    network: Network | None = None
    if automaton is None and (doc.components is not None or doc.network is not None):
        from .build_network import build_network

        network = build_network(doc, errors)
        errors.raise_if_any()
        assert network is not None
        try:
            automaton = flatten(network) if flatten_network else initial_stub(network)
        except HybridAutomatonError as exc:
            errors.add(("network",), str(exc))
    if automaton is None:
        automaton = build_automaton(doc, errors, broken)
    errors.raise_if_any()
    assert automaton is not None

    try:
        options = build_options(doc.simulation, t_end)
    except HybridAutomatonError as exc:
        where: Path = ("simulation", "t_end") if "t_end" in str(exc) else ("simulation",)
        message = str(exc) + (" (from --t-end)" if t_end is not None and "t_end" in str(exc) else "")
        errors.add(where, message)
        errors.raise_if_any()
        raise  # pragma: no cover
    if plugin is None:
        if network is not None and not flatten_network:
            from ..network import ProductAutomaton

            _check_initial(ProductAutomaton(network), options, errors)
        else:
            _check_initial(automaton, options, errors)
        errors.raise_if_any()
    return LoadedSpec(
        path=filename,
        document=document,
        automaton=automaton,
        options=options,
        plugin=plugin,
        source=source,
        overridden=overridden,
        network=network,
    )
