"""The components of an automaton M = (L, X, A, W, E, Inv, Act), as immutable dataclasses.

A :class:`Location` (``L``) carries its invariant (``Inv``) and activities (``Act``: flow and
algebraic variables); an :class:`Edge` (``E``) its guard, reset, label and priority; an
:class:`Input` is one external variable of ``W``. Plug-ins supply flows, algebraic
variables, resets and signals as Python callables (:class:`CallableFlow`,
:class:`CallableAlgebraic`, :class:`CallableReset`, :class:`Signal`). The automaton that
holds them and checks them together is :class:`hybrid_automata.automaton.HybridAutomaton`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from .expressions import And, Condition, Expression, condition_text

__all__ = [
    "TRUE",
    "URGENCIES",
    "CallableAlgebraic",
    "CallableFlow",
    "CallableReset",
    "Edge",
    "FloatArray",
    "ImplicitAlgebraic",
    "InitialSet",
    "Input",
    "Location",
    "Signal",
]

FloatArray = NDArray[np.float64]

#: The condition that always holds (an empty conjunction).
TRUE: Condition = And(())


@dataclass(frozen=True)
class CallableFlow:
    """A flow supplied by a plug-in: ``fn(t, y) -> dy/dt`` over all variables, in order.

    ``uses`` names the variables the description refers to (for diagrams); ``description``
    is shown in diagrams and reports instead of per-variable expressions.
    """

    fn: Callable[[float, FloatArray], FloatArray]
    description: str = "plug-in flow"


@dataclass(frozen=True)
class CallableReset:
    """A reset supplied by a plug-in: ``fn(t, y) -> y_new`` over all variables, in order."""

    fn: Callable[[float, FloatArray], FloatArray]
    description: str = "plug-in reset"


@dataclass(frozen=True)
class CallableAlgebraic:
    """Algebraic variables supplied by a plug-in: ``fn(t, y) -> z`` (one value per name)."""

    names: tuple[str, ...]
    fn: Callable[[float, FloatArray], FloatArray]
    description: str = "plug-in algebraic variables"


@dataclass(frozen=True)
class ImplicitAlgebraic:
    """Index-1 algebraic equations ``0 = g_i(t, x, w, z)``, solved for ``z`` at each evaluation.

    ``unknowns`` are the algebraic variables ``z``, ``residuals`` one expression per unknown,
    ``guess`` the starting point of the first solve (later solves start from the last root).
    """

    unknowns: tuple[str, ...]
    residuals: tuple[Expression, ...]
    guess: tuple[float, ...]


@dataclass(frozen=True)
class Signal:
    """A named scalar observable ``fn(t, y, location) -> float``, usable in expressions.

    Plug-ins use signals to expose quantities (e.g. a performance index) to guards,
    invariants and verification properties.

    ``grid``, when given, is the same observable over many points in one call:
    ``grid(ts, Y, location) -> values`` with ``ts`` of shape (n,), ``Y`` of (n_vars, n) and
    values of (n,), equal to ``fn`` per column up to rounding. The simulator's crossing scan
    and the property checks use it. If it raises, or returns the wrong shape or a non-finite
    value, they fall back to ``fn`` point by point, which reports any error at its point.
    """

    name: str
    fn: Callable[[float, FloatArray, str], float]
    description: str = ""
    unit: str = ""
    grid: Callable[[FloatArray, FloatArray, str], FloatArray] | None = None


@dataclass(frozen=True)
class Input:
    """An external variable ``w(t)``: an expression of ``t`` and parameters, or a callable."""

    name: str
    value: Expression | Callable[[float], float]
    description: str = ""


@dataclass(frozen=True)
class Location:
    """A discrete state: its activities (flow and algebraic variables) and its invariant.

    ``flow`` maps every variable to its derivative expression, or is a :class:`CallableFlow`.
    ``algebraic`` holds explicit algebraic variables, evaluated in order (each may use the
    ones before it). ``implicit`` holds index-1 algebraic equations. ``max_step`` bounds the
    solver step in this location (``None``: the simulation default).
    """

    name: str
    flow: Mapping[str, Expression] | CallableFlow
    invariant: Condition = TRUE
    algebraic: Mapping[str, Expression] | CallableAlgebraic = field(
        default_factory=lambda: MappingProxyType({})
    )
    implicit: ImplicitAlgebraic | None = None
    max_step: float | None = None
    description: str = ""
    #: An urgent location lets no time pass (SpaceEx ``flow false``): an edge must fire at once.
    urgent: bool = False

    @property
    def algebraic_names(self) -> tuple[str, ...]:
        """Names of every algebraic variable of the location (explicit, then implicit)."""
        names: tuple[str, ...]
        if isinstance(self.algebraic, CallableAlgebraic):
            names = self.algebraic.names
        else:
            names = tuple(self.algebraic)
        if self.implicit is not None:
            names += self.implicit.unknowns
        return names

    def flow_text(self) -> dict[str, str]:
        """Readable flow: ``{variable: expression}`` or ``{"*": description}``."""
        if isinstance(self.flow, CallableFlow):
            return {"*": self.flow.description}
        return {k: v.text for k, v in self.flow.items()}


@dataclass(frozen=True)
class Edge:
    """A discrete transition ``source -> target``.

    ``guard`` enables the edge (urgent semantics: an enabled edge fires at once).
    ``reset`` maps variables to expressions evaluated on the state *before* the jump
    (unassigned variables keep their value), or is a :class:`CallableReset`.
    ``priority``: when several edges are enabled at once, the smallest priority fires;
    ties go to the edge declared first.
    ``urgency``: ``"urgent"`` fires as soon as the guard holds; ``"forced"`` (a SpaceEx "may"
    transition) fires only when the source invariant is about to be violated (or the source
    location is urgent); ``None`` takes the simulation's default (``simulation.transitions``).
    """

    source: str
    target: str
    label: str | None = None
    guard: Condition = TRUE
    reset: Mapping[str, Expression] | CallableReset = field(default_factory=lambda: MappingProxyType({}))
    priority: int = 0
    urgency: str | None = None

    def guard_text(self) -> str:
        return condition_text(self.guard)

    def reset_text(self) -> dict[str, str]:
        if isinstance(self.reset, CallableReset):
            return {"*": self.reset.description}
        return {k: v.text for k, v in self.reset.items()}


#: Values of :attr:`Edge.urgency` (``None``: the simulation default).
URGENCIES = ("urgent", "forced")


@dataclass(frozen=True)
class InitialSet:
    """A set of initial conditions: a box ``{variable: (low, high)}`` (variables not in the box
    keep their value of :attr:`HybridAutomaton.initial_state`) and the locations it may start
    in (empty: every location whose invariant holds at the point)."""

    box: Mapping[str, tuple[float, float]] = field(default_factory=lambda: MappingProxyType({}))
    locations: tuple[str, ...] = ()

    def center(self) -> dict[str, float]:
        return {v: 0.5 * (lo + hi) for v, (lo, hi) in self.box.items()}
