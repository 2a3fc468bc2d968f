"""Real-valued Python code of sympy expressions, and generated functions with given globals."""

from __future__ import annotations

import math

import pytest
import sympy

from hybrid_automata.real_code import lambdify_math, with_globals

x, k = sympy.symbols("x k", real=True)


def test_integer_powers_and_square_roots_are_pythons_and_maths() -> None:
    powers = lambdify_math([x], [x**3, x**-2])
    roots = lambdify_math([x], [sympy.sqrt(x), 1 / sympy.sqrt(x)])
    assert powers(4.0) == [64.0, 0.0625] and roots(4.0) == [2.0, 0.5]
    assert powers(-2.0) == [-8.0, 0.25]
    with pytest.raises(ValueError):
        roots(-4.0)  # math.sqrt of a negative number: no complex result


def test_a_non_integer_power_of_a_negative_base_raises_instead_of_turning_complex() -> None:
    f = lambdify_math([x], x ** sympy.Float(1.5))
    assert f(4.0) == pytest.approx(8.0)
    with pytest.raises(ValueError):
        f(-4.0)
    assert isinstance((-4.0) ** 1.5, complex)  # what Python's own ** would give


def test_with_globals_gives_a_copy_that_reads_the_numbers() -> None:
    f = lambdify_math([x], x * sympy.Symbol("k_value"))
    g = with_globals(f, {"k_value": 3.0})
    assert g(2.0) == 6.0 and g is not f
    assert not isinstance(f(2.0), float)  # the original is unchanged: k_value is not a number there
    assert with_globals(f, {}) is f
    assert math.isnan(with_globals(f, {"k_value": math.nan})(1.0))
