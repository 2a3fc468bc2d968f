"""Affine structure found symbolically: flows (a matrix product) and atoms (the scan's skip rule)."""

from __future__ import annotations

import numpy as np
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
