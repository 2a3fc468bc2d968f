"""Compiled vector functions: expressions that differ only in their numbers share generated code."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid_automata import code_cache
from hybrid_automata.code_cache import compile_vector
from hybrid_automata.codegen import Output, VectorFunction
from hybrid_automata.errors import EvaluationError

x, v, z = sympy.symbols("x v z", real=True)


def _outputs(k: float, c: float) -> list[Output]:
    """A reset-like and a flow-like output with two parameters substituted as numbers, an
    integer power, a half power and a float exponent (exponents stay numbers)."""
    return [
        Output("reset of v", "-k*v", sympy.Float(-k) * v),
        Output("flow of x", "c - k*x**2 + sqrt(x) + x**1.5 + z", sympy.Float(c) - sympy.Float(k) * x**2
               + sympy.sqrt(x) + x ** sympy.Float(1.5) + z),
    ]


def _close(a: list[float], b: list[float]) -> bool:
    """Equal up to the rounding of another order of the same operations."""
    return all(math.isclose(p, q, rel_tol=1e-14, abs_tol=1e-14) for p, q in zip(a, b, strict=True))


def test_numbers_share_the_generated_code_and_give_the_written_in_values() -> None:
    definitions = [("z", sympy.Float(0.25) * v)]
    first = compile_vector(_outputs(0.8, 3.0), ("x", "v"), definitions)
    misses = code_cache._compile_cached.cache_info().misses
    second = compile_vector(_outputs(0.61, -2.5), ("x", "v"), definitions)
    assert code_cache._compile_cached.cache_info().misses == misses  # no new code generated
    assert compile_vector(_outputs(0.61, -2.5), ("x", "v"), definitions) is second  # exact hit
    for fn, (k, c) in ((first, (0.8, 3.0)), (second, (0.61, -2.5))):
        written = VectorFunction(_outputs(k, c), ("x", "v"), definitions)  # numbers in the code
        for point in ([2.0, -1.5], [0.3, 4.0], [1e3, 1e-3]):
            assert _close(fn.point(0.5, point, []), written.point(0.5, point, []))
        Y = np.array([[0.1, 2.0, 9.0], [1.0, -2.0, 0.5]])
        grid = fn.grid_values(np.zeros(3), Y)
        np.testing.assert_allclose(grid, written.grid_values(np.zeros(3), Y), rtol=1e-14)
        assert fn.externals == written.externals == () and fn.constant is written.constant is False


def test_a_function_does_not_depend_on_what_was_compiled_before() -> None:
    """Runs are reproducible: a model's compiled values are a function of the model alone,
    whether or not expressions of the same shape were compiled earlier in the process."""
    definitions = [("z", sympy.Float(0.25) * v)]
    compile_vector(_outputs(0.8, 3.0), ("x", "v"), definitions)
    after = compile_vector(_outputs(0.37, 1.25), ("x", "v"), definitions)
    code_cache._compile_cached.cache_clear()
    code_cache._EXACT.clear()
    fresh = compile_vector(_outputs(0.37, 1.25), ("x", "v"), definitions)
    assert fresh is not after
    for point in ([2.0, -1.5], [0.3, 4.0], [1e3, 1e-3]):
        assert fresh.point(0.5, point, []) == after.point(0.5, point, [])


@settings(max_examples=25, deadline=None)
@given(k=st.floats(-10, 10, allow_nan=False), c=st.floats(-1e3, 1e3, allow_nan=False),
       px=st.floats(1e-3, 50), pv=st.floats(-50, 50))
def test_bound_numbers_equal_written_in_numbers(k: float, c: float, px: float, pv: float) -> None:
    fn = compile_vector(_outputs(k, c), ("x", "v"), [("z", sympy.Float(0.25) * v)])
    written = VectorFunction(_outputs(k, c), ("x", "v"), [("z", sympy.Float(0.25) * v)])
    got, want = fn.point(1.0, [px, pv], []), written.point(1.0, [px, pv], [])
    scale = 1.0 + abs(k) * px**2 + abs(c) + px**1.5 + abs(pv)  # the size of the terms summed
    assert all(abs(p - q) <= 1e-14 * scale for p, q in zip(got, want, strict=True))


def test_errors_of_a_bound_function_name_its_own_numbers_and_point() -> None:
    outputs = [Output("flow of x", "1/(x - a)", 1 / (x - sympy.Float(0.5)))]
    compile_vector([Output("flow of x", "1/(x - a)", 1 / (x - sympy.Float(0.75)))], ("x",))
    fn = compile_vector(outputs, ("x",))
    assert fn.point(0.0, [1.5], []) == [1.0]
    with pytest.raises(EvaluationError, match=r"flow of x: expression '1/\(x - a\)' cannot be evaluated "
                                              r"at t=0, x=0\.5: division by zero"):
        fn.point(0.0, [0.5], [])
    # a real-domain error of a float exponent, as with the number written in
    negative = [Output("flow of x", "x**1.5", x ** sympy.Float(1.5))]
    with pytest.raises(EvaluationError, match=r"undefined value|complex result"):
        compile_vector(negative, ("x",)).point(0.0, [-1.0], [])


def test_constant_outputs_stay_constant_and_undefined_numbers_are_refused() -> None:
    fn = compile_vector([Output("reset of x", "2.5", sympy.Float(2.5))], ("x",))
    assert fn.constant and fn.point(0.0, fn.select(np.array([7.0])), []) == [2.5]
    other = compile_vector([Output("reset of x", "3.5", sympy.Float(3.5))], ("x",))
    assert other.constant and other.point(0.0, [], []) == [3.5]
    with pytest.raises(EvaluationError, match="undefined with the model's parameter values"):
        compile_vector([Output("flow of x", "x/(k - 1)", x * sympy.zoo)], ("x",))
    assert fn.point(0.0, [], []) == [2.5]  # bound to its own number, not the last one compiled


_F = sympy.Float


@pytest.mark.parametrize(
    "expr",
    [
        sympy.Max(x, _F(0.5)),
        sympy.Min(x, _F(1.5), v),
        sympy.diff(sympy.Max(x, _F(0.5)) * _F(2.5), x),  # Heaviside, as in band scales
        sympy.diff(sympy.Abs(x * _F(2.2) - v), x),  # sign
        sympy.Piecewise((_F(1.5), x > _F(0.25)), (_F(-0.5), True)),  # a class without evaluate=
        sympy.atan2(_F(0.3) * v, x) + sympy.log(x + _F(3.3)) + sympy.exp(_F(0.5) * x),
        (x + _F(1.25)) ** _F(2.0) + sympy.sqrt(x + _F(4.0)) + _F(2.5) * x**3,
    ],
    ids=str,
)
def test_every_kind_of_tree_compiles_with_its_numbers_as_placeholders(expr: sympy.Expr) -> None:
    fn = compile_vector([Output("o", str(expr), expr)], ("x", "v"))
    written = VectorFunction([Output("o", str(expr), expr)], ("x", "v"))
    for point in ([0.6, 0.2], [0.1, -0.3], [2.0, 1.0]):
        y = np.array(point)
        assert _close(fn.point(0.0, fn.select(y), []), written.point(0.0, written.select(y), []))
    Y = np.array([[0.6, 0.1, 2.0], [0.2, -0.3, 1.0]])
    grid = fn.grid_values(np.zeros(3), Y)
    np.testing.assert_allclose(grid, written.grid_values(np.zeros(3), Y), rtol=1e-14)
