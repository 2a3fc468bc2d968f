"""Initial sets: choosing the initial location of a point, sampling points, verify ranges.

An :class:`~hybrid_automata.model.InitialSet` is a box over some variables and a set of
candidate locations. A point of the box starts in the first candidate location (declaration
order; every location when the set names none) whose invariant holds there, boundary widened
by ``tol`` (SpaceEx reads invariants as closed sets).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any

import numpy as np

from .errors import InvalidInitialStateError
from .model import HybridAutomaton
from .runtime import CompiledAutomaton

__all__ = ["choose_location", "initial_vary_ranges", "sample_initial", "verify_data_with_initial_box"]


def choose_location(
    automaton: Any,
    state: Mapping[str, float],
    candidates: Iterable[str] = (),
    *,
    t0: float = 0.0,
    tol: float = 1e-9,
    compiled: CompiledAutomaton | None = None,
) -> str:
    """The first of ``candidates`` (default: every location) whose invariant holds at ``state``.

    ``automaton`` is a :class:`HybridAutomaton` or a network product (whose candidates must be
    given). Raises :class:`InvalidInitialStateError` when none does.
    """
    names = list(candidates) or [loc.name for loc in automaton.locations]
    return _first_holding(automaton, state, names, t0, tol, compiled)


def _first_holding(
    automaton: Any,
    state: Mapping[str, float],
    names: Iterable[str],
    t0: float,
    tol: float,
    compiled: CompiledAutomaton | None,
) -> str:
    ca = compiled or (
        automaton.compile_for_simulation()
        if hasattr(automaton, "compile_for_simulation")
        else CompiledAutomaton(automaton)
    )
    y = automaton.state_vector(state)
    tried = []
    for name in names:
        tried.append(name)
        loc = ca.locations[name].location
        if ca.holds(name, loc.invariant, t0, y, tol=tol):
            return name
    point = ", ".join(f"{k} = {v:.9g}" for k, v in state.items())
    raise InvalidInitialStateError(
        f"no initial location: the invariant of none of {', '.join(tried[:20])} holds at {point}"
    )


def network_locations(network: Any) -> Iterator[str]:
    """Every product location name of ``network`` (lazily, in component order)."""
    for key in itertools.product(*(tuple(c.locations) for c in network.components)):
        yield network.name_of(key)


def choose_network_location(product: Any, state: Mapping[str, float], t0: float = 0.0) -> str:
    """The first product location of ``product.network`` whose invariant holds at ``state``."""
    return _first_holding(product, state, network_locations(product.network), t0, 1e-9, None)


def sample_initial(
    automaton: HybridAutomaton,
    n: int,
    seed: int,
    choose: Callable[[dict[str, float]], str] | None = None,
) -> list[tuple[str, dict[str, float]]]:
    """``n`` points drawn uniformly from the automaton's initial box (seeded numpy generator),
    each with its initial location: ``choose(state)``, by default :func:`choose_location` over
    the initial set's candidate locations."""
    iset = automaton.initial_set
    if iset is None or not iset.box:
        raise InvalidInitialStateError(
            f"automaton {automaton.name!r} has no initial box to sample (add initial.box to the spec)"
        )
    rng = np.random.default_rng(seed)
    ca = CompiledAutomaton(automaton)
    out: list[tuple[str, dict[str, float]]] = []
    for _ in range(n):
        state = dict(automaton.initial_state)
        for v, (lo, hi) in iset.box.items():
            state[v] = float(rng.uniform(lo, hi)) if hi > lo else float(lo)
        location = choose(state) if choose else choose_location(automaton, state, iset.locations, compiled=ca)
        out.append((location, state))
    return out


def initial_vary_ranges(automaton: HybridAutomaton) -> dict[str, list[float]]:
    """The initial box as ``verify.vary.initial`` ranges (``{variable: [low, high]}``); fixed
    variables (low == high) are left out."""
    iset = automaton.initial_set
    if iset is None:
        return {}
    return {v: [float(lo), float(hi)] for v, (lo, hi) in iset.box.items() if hi > lo}


def verify_data_with_initial_box(data: Any, automaton: HybridAutomaton) -> Any:
    """The ``verify`` section with ``vary.initial`` set to the initial box when it varies no
    initial value itself (``hybrid verify`` then draws initial states from the initial set)."""
    ranges = initial_vary_ranges(automaton)
    if not ranges or not isinstance(data, dict):
        return data
    vary = data.get("vary")
    if vary is None:
        vary = {}
    if not isinstance(vary, dict) or vary.get("initial"):
        return data
    return {**data, "vary": {**vary, "initial": ranges}}
