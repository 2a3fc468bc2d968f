"""Resting-aware atom values: slopes along the computed solution, and off it."""

from __future__ import annotations

import numpy as np
import pytest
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
    fresh, _ = _slots_of_a_self_loop()
    assert fresh.at(0.5, reset_state)[slot] == off  # type: ignore[attr-defined]  # not following: the flow
    slots.following, slots.trajectory = True, _moving_solution()  # type: ignore[attr-defined]
    try:
        assert slots.off_solution(0.5, reset_state)[slot] == off  # type: ignore[attr-defined]
    finally:
        slots.following, slots.trajectory = False, None  # type: ignore[attr-defined]
    assert off > 0.0
    assert along == 0.0  # why a point off the solution must not be asked through ``at``


def test_off_solution_is_at_when_not_following() -> None:
    slots, _ = _slots_of_a_self_loop()
    y = np.array([0.3, 1.0])
    assert slots.off_solution(0.2, y) == slots.at(0.2, y)  # type: ignore[attr-defined]


def test_a_self_loops_target_term_reads_the_flow_at_the_reset_state() -> None:
    """The edge event's target-invariant term of a self-loop, evaluated while the location
    flows (slopes along the solution): at the reset state ``x = 0, v = 0`` the invariant
    ``x >= 0`` rests and holds, so the term is its band (> 0), not 0 as the solution's
    tangent would make it."""
    from hybrid_automata.segment_events import target_term

    loc = L("a", {"x": "v", "v": 0}, "x >= 0")
    edge = E("a", "a", guard="v >= 1", reset={"v": 0})
    m = HybridAutomaton("loop", ("x", "v"), (loc,), (edge,), "a", {"x": 0.0, "v": 1.0})
    runner = _Runner(m, SimulationOptions(t_end=1.0), None)
    on_solution = np.array([0.0, 1.0])
    found = target_term(runner.discrete, 0, 0.5, on_solution)
    assert found is not None
    term, _ = found
    own = runner.discrete.slots(runner.ca.locations["a"])
    own.following, own.trajectory = True, _moving_solution()
    try:
        assert term(0.5, on_solution) > 0.0
    finally:
        own.following, own.trajectory = False, None


def test_the_slope_in_a_solver_step_is_the_tangents() -> None:
    """Inside an RK45 step the affine atoms' slopes come from ``C Q`` once per step; they are
    ``C . tangent + e`` summed in another order (equal to rounding)."""
    import hybrid_automata.stepping as stepping

    slots, compiled = _slots_of_a_self_loop()
    solver = scipy.integrate.RK45(lambda t, y: np.array([y[1], -y[0]]), 0.0, np.array([1.0, 0.5]), 10.0)
    solver.step()
    interp = solver.dense_output()
    C, e = compiled.functions.affine_slope_rows  # type: ignore[attr-defined]
    slots.following = True  # type: ignore[attr-defined]
    stepping._CONTEXT.interpolant = interp
    try:
        for t in np.linspace(interp.t_min, interp.t_max, 5):
            tangent = stepping.interpolant_tangent(interp, float(t))
            for col in range(len(e)):
                got = slots._slope_in_step(float(t), col)  # type: ignore[attr-defined]
                assert got is not None
                assert got == pytest.approx(float(C[col] @ tangent + e[col]), rel=1e-13, abs=1e-15)
        assert slots._slope_in_step(interp.t_max + 1.0, 0) is None  # type: ignore[attr-defined]
    finally:
        stepping._CONTEXT.interpolant = None
        slots.following = False  # type: ignore[attr-defined]
    assert slots._slope_in_step(float(interp.t_min), 0) is None  # type: ignore[attr-defined]


def _slots_of_a_division() -> tuple[object, object]:
    """Atoms ``x >= 0`` (resting-aware), ``1/(x - 2) > -5`` (undefined at ``x = 2``) and
    ``v <= 3`` of one location."""
    loc = L("a", {"x": "v", "v": 0}, "x >= 0 and 1/(x - 2) > -5")
    edge = E("a", "a", guard="v <= 3", reset={"v": 0})
    m = HybridAutomaton("div", ("x", "v"), (loc,), (edge,), "a", {"x": 1.0, "v": 1.0})
    runner = _Runner(m, SimulationOptions(t_end=1.0), None)
    return runner.discrete.slots(runner.ca.locations["a"]), runner


@pytest.mark.parametrize("following", [False, True])
def test_the_point_function_is_at(following: bool) -> None:
    """Far from every boundary, within reach of a band, resting on it, at the memo's point
    again: the bare point function and ``at`` (each on its own slots) give the same lists."""
    fast, _ = _slots_of_a_division()
    slow, _ = _slots_of_a_division()
    at = fast.point_function()  # type: ignore[attr-defined]
    points = [(0.1, [1.0, 1.0]), (0.2, [1e-12, 1.0]), (0.3, [0.0, 0.0]), (0.3, [0.0, 0.0]), (0.4, [5.0, 3.0])]
    for sv in (fast, slow):
        sv.following, sv.trajectory = following, _moving_solution() if following else None  # type: ignore[attr-defined]
    for t, y in points:
        state = np.array(y)
        assert at(t, state) == slow.at(t, state)  # type: ignore[attr-defined]
        assert fast.raw(t, state) == slow.raw(t, state)  # type: ignore[attr-defined]
    if not following:  # at rest on x = 0 (the flow does not move it): psi is not the raw value there
        rest = np.array([0.0, 0.0])
        assert any(a != b for a, b in zip(at(0.3, rest), fast.raw(0.3, rest), strict=True))  # type: ignore[attr-defined]


def test_the_point_function_reports_an_undefined_atom_as_at_does() -> None:
    from hybrid_automata.boundary import BoundaryError

    fast, _ = _slots_of_a_division()
    slow, _ = _slots_of_a_division()
    state = np.array([2.0, 1.0])
    with pytest.raises(BoundaryError) as by_at:
        slow.at(0.5, state)  # type: ignore[attr-defined]
    with pytest.raises(BoundaryError) as by_point:
        fast.point_function()(0.5, state)  # type: ignore[attr-defined]
    assert str(by_point.value) == str(by_at.value) and "1/(x - 2)" in str(by_at.value)


@pytest.mark.parametrize("following", [False, True])
def test_a_value_function_is_its_tree_of_at(following: bool) -> None:
    """A robustness tree written into the slot values' code gives the tree of ``at``'s
    values, bit for bit, at the points of :func:`test_the_point_function_is_at` (memo hits
    included), and reports an undefined atom as ``at`` does."""
    from hybrid_automata.boundary import BoundaryError
    from hybrid_automata.events import Robustness

    fast, _ = _slots_of_a_division()
    slow, _ = _slots_of_a_division()
    trees = [
        Robustness(("slot", 0)),
        Robustness(("min", [("slot", 0), ("slot", 1)])),
        Robustness(("max", [("slot", 2), ("min", [("slot", 0), ("const", -1.5)])])),
        Robustness(("band", 1, 0.25)),
    ]
    functions = [fast.value_function(tree.source, tree.compiled) for tree in trees]  # type: ignore[attr-defined]
    for sv in (fast, slow):
        sv.following, sv.trajectory = following, _moving_solution() if following else None  # type: ignore[attr-defined]
    points = [(0.1, [1.0, 1.0]), (0.2, [1e-12, 1.0]), (0.3, [0.0, 0.0]), (0.3, [0.0, 0.0]), (0.4, [5.0, 3.0])]
    for t, y in points:
        state = np.array(y)
        expected = [tree.compiled(slow.at(t, state)) for tree in trees]  # type: ignore[attr-defined]
        assert [fn(t, state) for fn in functions] == expected
    with pytest.raises(BoundaryError, match=r"1/\(x - 2\)"):
        functions[1](0.5, np.array([2.0, 1.0]))
