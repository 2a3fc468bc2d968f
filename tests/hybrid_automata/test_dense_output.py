"""Vectorised evaluation of dense output against SciPy's own."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes, arrays

from hybrid_automata.dense_output import (
    PiecewiseDense,
    dense_bytes,
    rk_stack,
    solution_values,
    step_spans,
    successive_powers,
)
from hybrid_automata.stepping import integrate_flow


def _oscillator(t: float, y: np.ndarray) -> np.ndarray:
    return np.array([y[1], -y[0]])


@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853", "Radau"])
def test_solution_values_equal_the_solutions_own(method: str) -> None:
    run = integrate_flow(
        _oscillator,
        0.0,
        np.array([1.0, 0.0]),
        5.0,
        method=method,
        events=[],
        rtol=1e-9,
        atol=1e-11,
        max_step=0.5,
    )
    ts = np.concatenate([np.linspace(0.0, 5.0, 301), run.t])  # step ends included
    np.testing.assert_allclose(solution_values(run.sol, ts), run.sol(ts), rtol=0, atol=1e-14)
    if method == "DOP853":  # SciPy's own operations, in its order
        np.testing.assert_array_equal(solution_values(run.sol, ts), run.sol(ts))
    assert (rk_stack(run.sol) is not None) == (method in ("RK23", "RK45", "DOP853"))


def test_piecewise_dense_picks_each_piece() -> None:
    first = integrate_flow(
        _oscillator,
        0.0,
        np.array([1.0, 0.0]),
        1.0,
        method="RK45",
        events=[],
        rtol=1e-9,
        atol=1e-11,
        max_step=0.3,
    )
    second = integrate_flow(
        _oscillator, 1.0, first.y[:, -1], 2.0, method="RK45", events=[], rtol=1e-9, atol=1e-11, max_step=0.3
    )
    dense = PiecewiseDense(0.0, first.sol)
    dense.append(1.0, second.sol)
    ts = np.linspace(0.0, 2.0, 41)
    np.testing.assert_allclose(dense(ts)[0], np.cos(ts), atol=1e-8)
    assert dense(0.5).shape == (2,)


@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853"])
def test_step_spans_bound_how_far_each_step_moves(method: str) -> None:
    run = integrate_flow(
        lambda t, y: np.array([3.0 * y[1], -3.0 * y[0] - 0.1 * y[1], 1.0]),
        0.0,
        np.array([1.0, 0.0, -2.0]),
        6.0,
        method=method,
        events=[],
        rtol=1e-6,
        atol=1e-9,
        max_step=np.inf,
    )
    spans = step_spans(run.sol)
    assert spans is not None and len(spans.t_old) == len(run.t) - 1
    np.testing.assert_array_equal(spans.t_old, run.t[:-1])
    np.testing.assert_array_equal(spans.y_old, run.y[:, :-1].T)
    c = np.array([0.7, -1.3, 0.2])
    worst = 0.0
    for j in range(len(spans.t_old)):
        ts = np.linspace(spans.t_old[j], spans.t_new[j], 101)
        moved = np.abs(run.sol(ts) - spans.y_old[j][:, None]).max(axis=1)
        bound = np.abs(spans.coeffs[j]).sum(axis=1)
        assert (moved <= bound * (1 + 1e-12) + 1e-15).all()
        linear = np.abs(c @ (run.sol(ts) - spans.y_old[j][:, None])).max()
        assert linear <= np.abs(c @ spans.coeffs[j]).sum() * (1 + 1e-12) + 1e-15
        worst = max(worst, float((moved / bound).max()))
    assert worst > 0.5  # the bound is not loose by orders of magnitude


def test_step_spans_of_other_methods_are_none() -> None:
    run = integrate_flow(
        _oscillator, 0.0, np.array([1.0, 0.0]), 2.0, method="Radau", events=[], rtol=1e-6, atol=1e-9,
        max_step=1.0,
    )
    assert step_spans(run.sol) is None


@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853", "Radau"])
def test_many_segments_are_evaluated_together_as_one_by_one(method: str) -> None:
    """Consecutive segments (one of them in two pieces, another a single step) at points
    strictly inside each, piece and step boundaries included: the same values as each
    segment's own dense output (DOP853: bit for bit SciPy's); ``None`` for other methods."""
    from hybrid_automata.dense_output import many_segments_values

    def run(t0: float, y0: np.ndarray, t1: float, max_step: float = 0.4) -> object:
        return integrate_flow(_oscillator, t0, y0, t1, method=method, events=[], rtol=1e-9, atol=1e-11,
                              max_step=max_step)

    a = run(0.0, np.array([1.0, 0.0]), 1.3)
    b1 = run(1.3, np.array([0.2, 0.5]), 2.0)  # a new segment after a "jump"
    b2 = run(2.0, b1.y[:, -1], 2.9)  # its second piece
    c = run(2.9, np.array([-1.0, 0.3]), 3.0, max_step=1.0)  # one step
    piecewise = PiecewiseDense(1.3, b1.sol)
    piecewise.append(2.0, b2.sol)
    denses = [a.sol, piecewise, c.sol]
    rng = np.random.default_rng(1)
    points = [
        np.sort(np.concatenate([rng.uniform(0.0, 1.3, 40), a.t[1:-1]])),
        np.sort(np.concatenate([rng.uniform(1.3, 2.9, 40), b1.t[1:], b2.t[1:-1]])),
        np.array([2.95, 2.999]),
    ]
    found = many_segments_values(denses, points)
    if method == "Radau":
        assert found is None
        return
    assert found is not None and len(found) == 3
    for dense, ts, values in zip(denses, points, found, strict=True):
        own = solution_values(dense, ts) if hasattr(dense, "ts") else dense(ts)
        np.testing.assert_array_equal(values, own.T)
        if method == "DOP853":
            scipy_own = np.array([dense(float(t)) for t in ts])  # SciPy's interpolant, point by point
            np.testing.assert_array_equal(values, scipy_own)


@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853", "Radau", "LSODA"])
def test_dense_bytes_counts_every_array_of_every_interpolant(method: str) -> None:
    sol = scipy.integrate.solve_ivp(lambda t, y: [y[1], -y[0]], (0.0, 3.0), [1.0, 0.0], method=method,
                                    dense_output=True)
    arrays = [v for i in sol.sol.interpolants for v in vars(i).values() if isinstance(v, np.ndarray)]
    expected = sum(a.nbytes for a in arrays)
    assert dense_bytes(sol.sol) == expected > 0
    assert dense_bytes(None) == 0


@pytest.mark.parametrize("method", ["RK45", "DOP853", "Radau", "BDF"])
@pytest.mark.parametrize("backwards", [False, True])
def test_a_solver_runs_solution_is_scipys(method: str, backwards: bool) -> None:
    """``ode_solution`` (set without the constructor's checks) has the constructor's
    attributes and values, forwards and backwards, for SciPy's segment sides."""
    import hybrid_automata.dense_output as dense_output

    t_end = -3.0 if backwards else 3.0
    run = integrate_flow(
        lambda t, y: np.array([y[1], -y[0]]), 0.0, np.array([1.0, 0.0]), t_end,
        method=method, events=[], rtol=1e-8, atol=1e-10, max_step=0.5,
    )
    assert run.sol is not None and dense_output._FAST_SOLUTION
    alt = method in ("BDF", "LSODA")
    want = scipy.integrate.OdeSolution(run.t, run.sol.interpolants, alt_segment=alt)
    got = vars(run.sol)
    assert got.keys() == vars(want).keys()
    for name, value in vars(want).items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(got[name], value)
        else:
            assert got[name] == value and type(got[name]) is type(value)
    grid = np.linspace(0.0, t_end, 41)
    np.testing.assert_array_equal(run.sol(grid), want(grid))


def test_another_scipys_solution_is_constructed(monkeypatch: pytest.MonkeyPatch) -> None:
    """When the attributes set by hand would differ from the constructor's, every solution is
    constructed (checked once per process)."""
    import hybrid_automata.dense_output as dense_output

    monkeypatch.setattr(dense_output, "_FAST_SOLUTION", None)
    monkeypatch.setattr(dense_output, "_solution", lambda ts, pieces, alt: object())
    ts = np.array([0.0, 1.0])
    sol = dense_output.ode_solution(ts, [object()])
    assert dense_output._FAST_SOLUTION is False and isinstance(sol, scipy.integrate.OdeSolution)


@given(
    arrays(np.float64, array_shapes(min_dims=1, max_dims=2, min_side=0, max_side=9),
           elements=st.floats(-1e3, 1e3)),
    st.integers(0, 8),
    st.data(),
)
def test_successive_powers_are_numpys_cumulative_products_bit_for_bit(
    x: np.ndarray, count: int, data: st.DataObject
) -> None:
    axis = data.draw(st.integers(0, x.ndim))
    expected = np.cumprod(np.repeat(np.expand_dims(x, axis), count, axis=axis), axis=axis)
    found = successive_powers(x, count, axis)
    assert found.shape == expected.shape and found.tobytes() == expected.tobytes()
