"""Robustness trees of event functions: the compiled scalar form against the grid form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.events import Robustness

TREES = [
    ("slot", 0),
    ("min", [("slot", 0), ("slot", 1)]),
    ("max", [("band", 1, 1e-9), ("absm", 2, 2e-9), ("const", -math.inf)]),
    ("min", [("slot", 0), ("max", [("band", 1, 1e-9), ("slot", 2)]), ("const", 3.5)]),
    ("const", math.inf),
]


@pytest.mark.parametrize("node", TREES)
def test_scalar_equals_grid_column_by_column(node: tuple) -> None:  # type: ignore[type-arg]
    values = np.array([[0.3, -2.0, 1e-10], [-1e-10, 4.0, 7.0], [5.0, 1e-12, -3.0]])  # (slots, points)
    rob = Robustness(node)
    grid = rob.grid(values)
    for j in range(values.shape[1]):
        assert rob.scalar(list(values[:, j])) == grid[j]


def test_a_hand_computed_tree() -> None:
    rob = Robustness(("min", [("slot", 0), ("max", [("band", 1, 0.5), ("absm", 2, 1.0)])]))
    # min(s0, max(0.5 - |s1|, |s2| - 1))
    assert rob.scalar([2.0, 0.25, 0.0]) == 0.25
    assert rob.scalar([2.0, 3.0, -4.0]) == 2.0
    assert rob.scalar([-1.0, 0.0, 0.0]) == -1.0


@pytest.mark.parametrize("node", [n for n in TREES if n[0] != "const"])
def test_the_compiled_grid_form_equals_the_tree_walk(node: tuple) -> None:  # type: ignore[type-arg]
    """The numpy expression the scan evaluates: bit for bit the recursive grid form."""
    rng = np.random.default_rng(2)
    values = rng.normal(size=(3, 40)) * np.array([[1.0], [1e-9], [1e3]])
    values[:, :3] = [[0.0, -0.0, 1e-10], [1e-9, -1e-9, 0.0], [2e-9, -2e-9, 1e-12]]
    rob = Robustness(node)
    assert np.array_equal(np.asarray(rob.compiled_grid(values)), rob.grid(values))
