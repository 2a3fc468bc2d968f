"""Affine structure found symbolically: flows (a matrix product) and atoms (the scan's skip rule)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy

from hybrid_automata.affine_flow import affine_rows

x, v, t = sympy.symbols("x v t", real=True)


def test_affine_rows_read_coefficients_of_the_variables_and_time() -> None:
    exprs = (x - 2.0, -v, 3 * x + 0.5 * t - v, sympy.pi * x, sympy.sqrt(2) * v)
    C, e, affine = affine_rows(exprs, ("x", "v"))
    np.testing.assert_array_equal(affine, [True] * 5)
    np.testing.assert_allclose(C, [[1, 0], [0, -1], [3, -1], [np.pi, 0], [0, np.sqrt(2)]])
    np.testing.assert_allclose(e, [0, 0, 0.5, 0, 0])


def test_affine_rows_refuse_what_is_not_affine_with_number_coefficients() -> None:
    w = sympy.Symbol("w", real=True)  # an input or a signal: not a state variable
    exprs = (sympy.sin(x), x * v, sympy.Abs(x), sympy.Max(x, 1), x / v, w + x, t**2)
    exprs += (sympy.oo * x, sympy.I * x)
    C, e, affine = affine_rows(exprs, ("x", "v"))
    assert not affine.any()
    assert not C.any() and not e.any()
    assert not C.flags.writeable


def test_affine_slopes_are_the_probe_step_finite_difference_in_closed_form() -> None:
    """``c . dy + e`` for the affine atoms of a location (the resting test's slope) is the
    one-sided finite difference over the probe step, up to its rounding; a location with a
    non-affine atom keeps the finite difference for that one."""
    from hybrid_automata.boundary import atoms_ahead, probe_step
    from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
    from hybrid_automata.runtime import CompiledAutomaton

    m = HybridAutomaton(
        name="slopes",
        variables=("x", "v"),
        locations=(location_from_text("a", {"x": "v", "v": "-x"}, "x - 2*v + 0.5*t <= 3 and sin(x) < 2"),),
        edges=(edge_from_text("a", "a", "e", "3*x >= 1 + k*v", {}),),
        labels=("e",),
        initial_location="a",
        initial_state={"x": 0.0, "v": 1.0},
        parameters={"k": 0.25},
    )
    fns = CompiledAutomaton(m).locations["a"].functions
    assert fns.affine_mask == [True, True, False]
    rng = np.random.default_rng(3)
    for _ in range(50):
        t, y, dy = float(rng.uniform(0, 5)), rng.normal(size=2) * 3, rng.normal(size=2) * 10
        exact = fns.affine_slopes(dy)
        here, ahead = fns.atom_list(t, y), atoms_ahead(fns.loc, t, y, dy)
        h = probe_step(t)
        for i in (0, 1):
            fd = (ahead[i] - here[i]) / h
            size = 2 + 2 * float(np.abs(y).sum() + np.abs(dy).sum()) + t
            assert abs(fd - exact[i]) <= 64 * np.finfo(float).eps * size / h
        assert exact[0] == pytest.approx(3 * dy[0] - 0.25 * dy[1], rel=1e-12, abs=1e-12)  # the guard
        assert exact[1] == pytest.approx(-(dy[0] - 2 * dy[1]) - 0.5, rel=1e-12, abs=1e-12)  # 3 - (...) >= 0


def test_affine_rows_with_parameters_are_derived_once_and_evaluated_per_value() -> None:
    """Parameters are constants: ``k*x - 1/c`` is affine with ``C = [k, 0]``; a campaign's
    models that differ in the values only reuse the symbolic work; a coefficient undefined at
    the given values (``x/c`` at ``c = 0``) leaves that atom non-affine."""
    from hybrid_automata import affine_flow

    k, c = sympy.symbols("k c", real=True)
    exprs = (k * x - 1 / c, x / c + v, sympy.sin(k) * v + t, k * x * v)
    C, e, affine = affine_rows(exprs, ("x", "v"), {"k": 2.0, "c": 4.0})
    np.testing.assert_array_equal(affine, [True, True, True, False])
    np.testing.assert_allclose(C, [[2, 0], [0.25, 1], [0, np.sin(2.0)], [0, 0]])
    np.testing.assert_allclose(e, [0, 0, 1, 0])
    before = affine_flow._coefficients.cache_info().misses
    C, e, affine = affine_rows(exprs, ("x", "v"), {"k": -1.0, "c": 0.0})
    assert affine_flow._coefficients.cache_info().misses == before  # no new symbolic work
    np.testing.assert_array_equal(affine, [True, False, True, False])
    np.testing.assert_allclose(C[0], [-1, 0])
