"""Typed, immutable hybrid automata M = (L, X, A, W, E, Inv, Act).

* ``L``: :attr:`HybridAutomaton.locations` (:class:`Location`),
* ``X``: :attr:`HybridAutomaton.variables`, the continuous state (ordered; a state vector
  ``y`` holds them in this order),
* ``A``: :attr:`HybridAutomaton.labels`, the edge labels,
* ``W``: :attr:`HybridAutomaton.inputs`, external variables given as functions of time,
* ``E``: :attr:`HybridAutomaton.edges` (:class:`Edge`: source, target, label, guard, reset,
  priority),
* ``Inv``: each location's invariant (a :data:`~hybrid_automata.expressions.Condition`),
* ``Act``: each location's activities: the flow ``dx/dt = f(t, x, w, z)`` with optional
  algebraic variables ``z`` (explicit ``z = h(t, x, w)`` or implicit ``0 = g(t, x, w, z)``,
  index 1), which together form a semi-explicit DAE.

This module is the public face of the model: it re-exports the components
(:mod:`hybrid_automata.components`), the automaton (:mod:`hybrid_automata.automaton`) and the
constructors from text (:mod:`hybrid_automata.from_text`). An automaton is validated at
construction (:mod:`hybrid_automata.model_validation`): every defect raises a specific
subclass of :class:`~hybrid_automata.errors.ModelError` naming the offending element.
Plug-ins may supply flows, algebraic variables, resets, inputs and signals as Python
callables; these are trusted code, not user text.
"""

from __future__ import annotations

from .automaton import HybridAutomaton
from .components import (
    TRUE,
    CallableAlgebraic,
    CallableFlow,
    CallableReset,
    Edge,
    ImplicitAlgebraic,
    InitialSet,
    Input,
    Location,
    Signal,
)
from .components import URGENCIES as URGENCIES
from .components import FloatArray as FloatArray
from .expressions import Or
from .from_text import edge_from_text, location_from_text

__all__ = [
    "TRUE",
    "CallableAlgebraic",
    "CallableFlow",
    "CallableReset",
    "Edge",
    "HybridAutomaton",
    "ImplicitAlgebraic",
    "InitialSet",
    "Input",
    "Location",
    "Signal",
]
__all__ += ["Or", "edge_from_text", "location_from_text"]
