"""The direct stepping loop against solve_ivp, and the interpolant tangents."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate

from hybrid_automata.stepping import SOLVERS, current_tangent, integrate_flow, interpolant_tangent


def _oscillator(t: float, y: np.ndarray) -> np.ndarray:
    return np.array([y[1], -y[0] - 0.1 * y[1]])


def _event(direction: float):  # type: ignore[no-untyped-def]
    def g(t: float, y: np.ndarray) -> float:
        return float(y[0] - 0.3)

    g.direction = direction  # type: ignore[attr-defined]
    g.terminal = True  # type: ignore[attr-defined]
    return g


@pytest.mark.parametrize("method", sorted(SOLVERS))
@pytest.mark.parametrize("direction", [1.0, -1.0, 0.0])
def test_event_time_and_points_equal_solve_ivp(method: str, direction: float) -> None:
    y0 = np.array([1.0, 0.0])
    ev = _event(direction)
    kw = {"rtol": 1e-9, "atol": 1e-11, "max_step": 0.3}
    ref = scipy.integrate.solve_ivp(
        _oscillator, (0.0, 20.0), y0, method=method, events=ev, dense_output=True, **kw
    )
    got = integrate_flow(_oscillator, 0.0, y0, 20.0, method=method, events=[ev], **kw)
    assert ref.status == got.status == 1
    assert got.t[-1] == ref.t_events[0][0]
    np.testing.assert_array_equal(got.t, ref.t)
    np.testing.assert_array_equal(got.y, ref.y)
    assert got.fired == [0]
    mid = 0.5 * (got.t[1] + got.t[2])
    np.testing.assert_array_equal(got.sol(mid), ref.sol(mid))


def _flow(fun, t_end: float, method: str, events=(), max_step: float = np.inf, y0=(1.0, 0.0)):  # type: ignore[no-untyped-def]
    return integrate_flow(
        fun,
        0.0,
        np.array(y0),
        t_end,
        method=method,
        events=list(events),
        rtol=1e-8,
        atol=1e-10,
        max_step=max_step,
    )


def test_reaches_t_bound_without_events() -> None:
    got = _flow(_oscillator, 2.0, "RK45")
    assert got.status == 0 and got.t[-1] == 2.0 and got.fired == []


@pytest.mark.parametrize("method", sorted(SOLVERS))
def test_interpolant_tangent_is_the_flow_along_the_solution(method: str) -> None:
    y0 = np.array([1.0, 0.0])
    got = integrate_flow(
        _oscillator, 0.0, y0, 3.0, method=method, events=[], rtol=1e-10, atol=1e-12, max_step=0.2
    )
    for interp in got.sol.interpolants[1:]:
        for x in (0.0, 0.37, 1.0):
            t = interp.t_min + x * (interp.t_max - interp.t_min)
            dy = interpolant_tangent(interp, t)
            np.testing.assert_allclose(dy, _oscillator(t, interp(t)), rtol=0, atol=1e-5)


def test_current_tangent_exists_only_inside_a_step() -> None:
    seen: list[np.ndarray | None] = []

    def g(t: float, y: np.ndarray) -> float:
        seen.append(current_tangent(t))
        return float(y[0] + 2.0)  # never crosses

    g.direction = 0.0  # type: ignore[attr-defined]
    _flow(_oscillator, 1.0, "DOP853", events=[g], max_step=0.5)
    assert seen[0] is None  # the start: no step yet
    assert all(s is not None for s in seen[1:]) and len(seen) > 1
    assert current_tangent(0.5) is None  # after the segment


def test_a_solver_that_makes_no_progress_fails_instead_of_looping() -> None:
    def blowup(t: float, y: np.ndarray) -> np.ndarray:
        return np.array([0.0, 1e300])

    got = _flow(blowup, 0.05, "LSODA", max_step=5e-4, y0=(8.0, 3.0))
    assert got.status == -1
    assert "no progress" in got.message


def test_each_thread_sees_only_its_own_step() -> None:
    """Thread a stops inside its first step until thread b is inside its own: a shared
    context would then hand a the tangent of b's solution (or none)."""
    import threading

    a_inside, b_inside = threading.Event(), threading.Event()
    checks: dict[str, list[bool]] = {"a": [], "b": []}

    def event(name: str):  # type: ignore[no-untyped-def]
        def g(t: float, y: np.ndarray) -> float:
            if current_tangent(t) is not None and not checks[name]:
                if name == "a":
                    a_inside.set()
                    b_inside.wait(5.0)
                else:
                    a_inside.wait(5.0)
                    b_inside.set()
                dy = current_tangent(t)
                checks[name].append(dy is not None and bool(np.allclose(dy, _oscillator(t, y), atol=1e-4)))
            return float(y[0] + 20.0)

        g.direction = 0.0  # type: ignore[attr-defined]
        return g

    def run(name: str, amplitude: float) -> None:
        _flow(_oscillator, 3.0, "RK45", events=[event(name)], max_step=0.05, y0=(amplitude, 0.0))

    threads = [threading.Thread(target=run, args=("a", 1.0)), threading.Thread(target=run, args=("b", -7.0))]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert checks == {"a": [True], "b": [True]}


@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853"])
def test_the_point_evaluator_gives_the_interpolants_bits(method: str) -> None:
    from hybrid_automata.stepping import point_evaluator

    got = _flow(_oscillator, 5.0, method, max_step=0.7)
    for interp in got.sol.interpolants:
        at = point_evaluator(interp)
        for t in np.linspace(interp.t_min, interp.t_max, 17):
            assert at(float(t)).tolist() == interp(float(t)).tolist()


def test_an_event_that_turns_nan_inside_its_bracket_is_an_error_as_with_brentq() -> None:
    def g(t: float, y: np.ndarray) -> float:
        return float(y[0] - 0.3) if abs(y[0] - 0.3) > 1e-6 else float("nan")  # nan at the root

    g.direction = 0.0  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="NaN"):
        _flow(_oscillator, 20.0, "RK45", events=[g], max_step=5.0)


def _counted(fn, direction: float, calls: list[float]):  # type: ignore[no-untyped-def]
    def g(t: float, y: np.ndarray) -> float:
        calls.append(t)
        return float(fn(y))

    g.direction = direction  # type: ignore[attr-defined]
    return g


@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853"])
def test_an_events_mirror_image_shares_its_root_without_a_search(method: str) -> None:
    """A guard ``x >= 0.3`` and the invariant ``x <= 0.3`` of the same surface: the second is
    the first's exact negative wherever the first's search looked, so it fires at the same
    root (Brent's iteration on ``-f`` is its iteration on ``f``), evaluated there only."""
    guard_calls: list[float] = []
    inv_calls: list[float] = []
    guard = _counted(lambda y: y[0] - 0.5, 1.0, guard_calls)
    invariant = _counted(lambda y: 0.5 - y[0], -1.0, inv_calls)

    def rotation(t: float, y: np.ndarray) -> np.ndarray:
        return np.array([y[1], -y[0]])

    kw = {"method": method, "rtol": 1e-9, "atol": 1e-11, "max_step": 0.4}
    run = integrate_flow(rotation, 0.0, np.array([0.0, 1.0]), 2.0, events=[guard, invariant], **kw)
    alone = integrate_flow(rotation, 0.0, np.array([0.0, 1.0]), 2.0,
                           events=[_counted(lambda y: 0.5 - y[0], -1.0, [])], **kw)
    assert run.status == 1 and run.fired == [0, 1]
    assert run.t[-1] == alone.t[-1]  # the invariant's own search finds the same root
    assert abs(np.sin(run.t[-1]) - 0.5) < 1e-8
    searched = len(guard_calls) - len(run.t)  # the guard's evaluations inside the last step
    assert searched >= 5 and len(inv_calls) - len(run.t) == searched  # watched, not searched


def test_an_event_that_is_not_a_mirror_image_is_searched() -> None:
    """Events crossing close together but not exact negatives get their own search and the
    earlier root wins."""
    calls: list[float] = []
    late = _counted(lambda y: y[0] - 0.3, 1.0, [])
    early = _counted(lambda y: 0.3 - 1e-7 - y[0], -1.0, calls)
    run = integrate_flow(lambda t, y: np.array([1.0]), 0.0, np.zeros(1), 1.0, method="RK45",
                         events=[late, early], rtol=1e-9, atol=1e-11, max_step=0.25)
    assert run.status == 1 and run.fired == [1]
    assert run.t[-1] == pytest.approx(0.3 - 1e-7, abs=1e-14)
