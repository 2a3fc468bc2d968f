"""Resting-aware atom values: slopes along the computed solution, and off it."""

from __future__ import annotations

import numpy as np
import scipy.integrate

from hybrid_automata.model import HybridAutomaton
from hybrid_automata.simulate import SimulationOptions, _Runner

from .small_automata import E, L


def _slots_of_a_self_loop() -> tuple[object, object]:
    """``x' = v, v' = 0`` with invariant ``x >= 0`` and a self-loop that stops the motion."""
    loc = L("a", {"x": "v", "v": 0}, "x >= 0")
    edge = E("a", "a", guard="v >= 1", reset={"v": 0})
    m = HybridAutomaton("loop", ("x", "v"), (loc,), (edge,), "a", {"x": 1.0, "v": 1.0})
    runner = _Runner(m, SimulationOptions(t_end=1.0), None)
    compiled = runner.ca.locations["a"]
    return runner.discrete.slots(compiled), compiled


def _moving_solution() -> object:
    """A finished segment's dense output along which ``x`` moves at 5 per second."""
    sol = scipy.integrate.solve_ivp(lambda t, y: [5.0, 0.0], (0.0, 1.0), [0.0, 5.0], dense_output=True)
    return sol.sol


def test_a_reset_state_rests_by_its_own_flow_not_by_the_solution_tangent() -> None:
    """At the reset state ``x = 0, v = 0`` the flow does not move ``x``: the atom ``x >= 0``
    rests on its boundary and holds (``psi = band > 0``). The solution the point does not lie
    on moves ``x`` at 5: read along it, the atom would be moving (``psi = s = 0``)."""
    slots, _ = _slots_of_a_self_loop()
    slot = next(i for i, a in enumerate(slots.atoms) if a.text == "x >= 0")  # type: ignore[attr-defined]
    reset_state = np.array([0.0, 0.0])
    slots.following, slots.trajectory = True, _moving_solution()  # type: ignore[attr-defined]
    try:
        off = slots.off_solution(0.5, reset_state)[slot]  # type: ignore[attr-defined]
        along = slots.at(0.5, reset_state)[slot]  # type: ignore[attr-defined]
    finally:
        slots.following, slots.trajectory = False, None  # type: ignore[attr-defined]
    assert off > 0.0
    assert along == 0.0
    assert slots.at(0.5, reset_state)[slot] == off  # type: ignore[attr-defined]  # not following: the flow


def test_off_solution_is_at_when_not_following() -> None:
    slots, _ = _slots_of_a_self_loop()
    y = np.array([0.3, 1.0])
    assert slots.off_solution(0.2, y) == slots.at(0.2, y)  # type: ignore[attr-defined]
