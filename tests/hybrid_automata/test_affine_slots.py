"""The affine forms of a location's slots (their per-step signs are checked against a fine grid
in ``test_crossing_scan.test_claimed_signs_hold_on_a_fine_grid``)."""

from __future__ import annotations

import numpy as np

from hybrid_automata.affine_slots import AffineSlots
from hybrid_automata.dense_output import step_spans
from hybrid_automata.from_text import location_from_text
from hybrid_automata.model import HybridAutomaton
from hybrid_automata.runtime import CompiledAutomaton, CompiledLocation
from hybrid_automata.stepping import integrate_flow


def _location(invariant: str) -> CompiledLocation:
    loc = location_from_text("a", {"x": "v", "v": "-1"}, invariant)
    m = HybridAutomaton("m", ("x", "v"), (loc,), (), "a", {"x": 0.0, "v": 0.0})
    return CompiledAutomaton(m).locations["a"]


def _slots(loc: CompiledLocation, columns: list[int] | None = None) -> AffineSlots:
    cols = list(range(len(loc.atoms))) if columns is None else columns
    return AffineSlots(loc, cols, [loc.atoms[c].kind for c in cols], 1e-9)


def test_the_shape_lists_each_affine_slots_variables_coefficients_time_and_constant() -> None:
    loc = _location("x - 2*v + 0.5*t >= 1 and x*v <= 4 and v > -3")
    assert [a.s.text for a in loc.atoms] == ["0.5*t - 2*v + x - 1", "-v*x + 4", "v + 3"]
    slots = _slots(loc)
    assert slots.any
    structure, values, kinds = slots.shape() or ((), (), [])
    assert structure == (((0, 1), True), None, ((1,), False))
    assert values == (1.0, 1.0, -2.0, 2.0, 0.5, -1.0, 1.0, 1.0, 3.0)  # c, |c| per variable; e; d
    assert kinds == ["ge", "ge", "gt"]


def test_the_slots_are_read_in_their_own_order() -> None:
    loc = _location("x - 2*v + 0.5*t >= 1 and x*v <= 4 and v > -3")
    structure, values, kinds = _slots(loc, [2, 1]).shape() or ((), (), [])
    assert structure == (((1,), False), None) and values == (1.0, 1.0, 3.0) and kinds == ["gt", "ge"]


def test_slots_without_an_affine_atom_decide_nothing() -> None:
    loc = _location("x*v <= 4 and x*x >= 1")
    slots = _slots(loc)
    assert not slots.any and slots.shape() is None
    sol = integrate_flow(lambda t, y: np.array([y[1], -1.0]), 0.0, np.array([0.0, 1.0]), 1.0, method="RK45",
                         events=(), rtol=1e-6, atol=1e-9, max_step=0.25)
    spans = step_spans(sol.sol)
    assert spans is not None and slots.step_signs(spans) is None


def test_step_signs_are_remembered_for_the_same_spans_only() -> None:
    loc = _location("x >= -10 and v > -3")
    slots = _slots(loc)
    sol = integrate_flow(lambda t, y: np.array([y[1], -1.0]), 0.0, np.array([0.0, 1.0]), 1.0, method="RK45",
                         events=(), rtol=1e-6, atol=1e-9, max_step=0.25)
    spans = step_spans(sol.sol)
    assert spans is not None
    found = slots.step_signs(spans)
    assert found is not None and slots.step_signs(spans) is found
    signs, moving = found
    assert signs.shape == moving.shape == (2, len(sol.t) - 1)
    assert (signs == 1).all()  # x stays above -10 and v above -3 on [0, 1]: far from their bands
    assert moving[1].all()  # v falls at slope -1 throughout
    again = step_spans(sol.sol)
    assert again is not None and slots.step_signs(again) is not found
