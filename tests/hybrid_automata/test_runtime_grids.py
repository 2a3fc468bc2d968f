"""The compiled runtime over a grid of points: equal to the point functions, constant
atoms broadcast."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.runtime import CompiledAutomaton

from .examples import bouncing_ball, thermostat
from .runtime_oracle import check_location, rich_automaton


def test_constant_atoms_broadcast_over_the_grid() -> None:
    loc = location_from_text("a", {"x": "1"}, "2 > 1 and t >= 0")
    m = HybridAutomaton("c", ("x",), (loc,), (edge_from_text("a", "a", None, "3 >= 3", {}),), "a", {"x": 0.0})
    cl = CompiledAutomaton(m).locations["a"]
    ts = np.linspace(0.0, 1.0, 4)
    grid = cl.atom_values_grid(ts, np.zeros((1, 4)))
    assert grid.shape == (3, 4)
    np.testing.assert_array_equal(grid, [[0.0] * 4, [1.0] * 4, ts])
    np.testing.assert_array_equal(cl.flow_grid(ts, np.zeros((1, 4))), [[1.0] * 4])


@pytest.mark.parametrize("make", [bouncing_ball, thermostat])
def test_grid_equals_point_on_standard_models(make: Callable[[], HybridAutomaton]) -> None:
    m = make()
    ca = CompiledAutomaton(m)
    rng = np.random.default_rng(0)
    for name in m.location_names:
        cl = ca.locations[name]
        ts = rng.uniform(0, 5, 7)
        Y = rng.normal(0, 20, (len(m.variables), 7))
        grid = cl.atom_values_grid(ts, Y)
        fgrid = cl.flow_grid(ts, Y)
        for j in range(7):
            np.testing.assert_allclose(grid[:, j], cl.atom_values(ts[j], Y[:, j]), rtol=1e-13, atol=1e-13)
            np.testing.assert_allclose(fgrid[:, j], cl.flow(ts[j], Y[:, j]), rtol=1e-13, atol=1e-13)
            check_location(ca, name, float(ts[j]), Y[:, j])


def test_grid_with_externals_equals_point() -> None:
    calls = [0]
    ca = CompiledAutomaton(rich_automaton(calls))
    cl = ca.locations["a"]
    ts = np.linspace(0.0, 2.0, 6)
    Y = np.vstack([np.linspace(-1, 3, 6), np.linspace(2, -2, 6)])
    grid = cl.atom_values_grid(ts, Y)
    fgrid = cl.flow_grid(ts, Y)
    for j in range(6):
        np.testing.assert_allclose(grid[:, j], cl.atom_values(ts[j], Y[:, j]), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(fgrid[:, j], cl.flow(ts[j], Y[:, j]), rtol=1e-9, atol=1e-12)
