"""The missed-crossing scan and its skip rule (provably crossing-free steps are not sampled)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hybrid_automata.crossing_scan as crossing_scan
from hybrid_automata.dense_output import step_spans
from hybrid_automata.events import Robustness, SegmentEvent
from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.simulate import simulate
from hybrid_automata.stepping import integrate_flow

from .examples import bouncing_ball


def peaks(w: float, level: float, tilt: float = 0.0) -> HybridAutomaton:
    """A rotation ``x = sin(w t)``, ``v = cos(w t)`` that switches at ``x + tilt t = level``:
    with ``level`` near 1 the two crossings around each peak fit in one solver step (the
    sine trap, with affine atoms)."""
    low, high = f"x + {tilt!r}*t <= {level!r}", f"x + {tilt!r}*t >= {level!r}"
    return HybridAutomaton(
        name="peaks",
        variables=("x", "v"),
        locations=(
            location_from_text("low", {"x": f"{w!r}*v", "v": f"-{w!r}*x"}, low),
            location_from_text("high", {"x": f"{w!r}*v", "v": f"-{w!r}*x"}, high),
        ),
        edges=(edge_from_text("low", "high", None, high), edge_from_text("high", "low", None, low)),
        initial_location="low",
        initial_state={"x": 0.0, "v": 1.0},
    )


def peak_times(w: float, level: float, t_end: float) -> list[float]:
    """Zeros of ``sin(w t) - level`` in (0, t_end] (the run of :func:`peaks`, untilted)."""
    a = math.acos(level)
    out = []
    k = 0
    while True:
        pair = [(math.pi / 2 + 2 * math.pi * k - a) / w, (math.pi / 2 + 2 * math.pi * k + a) / w]
        out += [t for t in pair if 0 < t <= t_end]
        if pair[0] > t_end:
            return out
        k += 1


def _jump_times(automaton: HybridAutomaton, **options: Any) -> list[float]:
    return [jp.t for jp in simulate(automaton, **options).jumps]


def test_affine_sine_trap_misses_no_peak() -> None:
    # Each peak above 0.99999 lasts 3 ms, inside one solver step: only the scan sees it.
    tr = simulate(peaks(3.0, 0.99999), t_end=20.0, max_step=math.inf)
    np.testing.assert_allclose([jp.t for jp in tr.jumps], peak_times(3.0, 0.99999, 20.0), rtol=0, atol=1e-5)
    assert tr.stats["missed_crossings_recovered"] == 10


@pytest.mark.parametrize("threshold", [0, 10**9], ids=["vectorised", "scalar"])
@settings(max_examples=15, deadline=None)
@given(
    w=st.floats(0.5, 8.0),
    level=st.floats(0.9, 0.999999),
    tilt=st.floats(-0.02, 0.02),
    method=st.sampled_from(["RK23", "RK45", "DOP853"]),
)
def test_skip_rule_changes_no_jump(threshold: int, w: float, level: float, tilt: float, method: str) -> None:
    """Either form of the rule on every segment, however short (``SKIP_MIN_STEPS`` 0: the
    vectorised one; huge: the scalar one of ``step_bounds``), against the scan of every step."""
    opts = {"t_end": 12.0, "max_step": math.inf, "method": method, "rtol": 1e-8, "atol": 1e-10}
    shipped = crossing_scan.SKIP_MIN_STEPS
    crossing_scan.SKIP_MIN_STEPS = threshold
    try:
        with_rule = _jump_times(peaks(w, level, tilt), **opts)
    finally:
        crossing_scan.SKIP_MIN_STEPS = shipped
    real = crossing_scan.steps_to_scan
    crossing_scan.steps_to_scan = lambda events, sol: (None, events)  # type: ignore[assignment]
    try:
        without = _jump_times(peaks(w, level, tilt), **opts)
    finally:
        crossing_scan.steps_to_scan = real  # type: ignore[assignment]
    assert with_rule == without


def _claims(automaton: HybridAutomaton, monkeypatch: pytest.MonkeyPatch, **options: Any) -> list[Any]:
    """Every (solution, event, per-step sign) the skip rule relied on during a run."""
    seen: list[Any] = []
    real = crossing_scan.steps_to_scan
    monkeypatch.setattr(crossing_scan, "SKIP_MIN_STEPS", 0)  # the rule on every segment

    def spy(events: Any, sol: Any) -> Any:
        need, kept = real(events, sol)
        spans = step_spans(sol.sol)
        if need is not None and spans is not None:
            for ev in events:
                signs = ev.slots.affine.step_signs(spans)
                seen.append((sol, ev, spans, signs))
        return need, kept

    monkeypatch.setattr(crossing_scan, "steps_to_scan", spy)
    simulate(automaton, **options)
    return seen


@pytest.mark.parametrize(
    "automaton",
    [peaks(3.0, 0.999), peaks(1.0, 0.5, 0.01), bouncing_ball()],
    ids=["peaks", "tilted", "ball"],
)
@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853"])
def test_claimed_signs_hold_on_a_fine_grid(
    automaton: HybridAutomaton, method: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    claims = _claims(automaton, monkeypatch, t_end=6.0, max_step=math.inf, method=method)
    kept = moved = 0
    for sol, ev, spans, (signs, moving) in claims:
        slots = ev.slots
        loc = slots._loc
        for j in range(len(spans.t_old)):
            decided = np.flatnonzero(signs[:, j])
            movers = np.flatnonzero(moving[:, j])
            if not len(decided) and not len(movers):
                continue
            ts = np.linspace(spans.t_old[j], spans.t_new[j], 97)
            ys = np.asarray(sol.sol(ts), dtype=float)
            raw = slots.raw_grid(ts, ys)
            scales = loc.functions.evaluate_grid(loc.functions.scales_function, ts, ys)[slots._columns]
            band = slots._event_tol * (1.0 + scales)
            for i in decided:
                assert (np.sign(raw[i]) == signs[i, j]).all(), "a slot claimed to keep its sign changed it"
                assert (np.abs(raw[i]) > band[i]).all(), "a slot claimed off its band reached it"
                kept += 1
            for i in movers:
                slope = np.diff(raw[i]) / np.diff(ts)
                assert (np.sign(slope) == np.sign(slope[0])).all(), "a slot claimed monotone turned"
                assert (np.abs(slope) > band[i][:-1]).all(), "a slot claimed moving rested"
                moved += 1
    assert kept > 0 and moved > 0


def test_long_segments_scan_only_their_last_step(monkeypatch: pytest.MonkeyPatch) -> None:
    scanned: list[tuple[int, int]] = []
    real = crossing_scan.steps_to_scan

    def spy(events: Any, sol: Any) -> Any:
        need, kept = real(events, sol)
        scanned.append((len(sol.t) - 1, len(sol.t) - 1 if need is None else int(need.sum())))
        return need, kept

    monkeypatch.setattr(crossing_scan, "steps_to_scan", spy)
    tr = simulate(peaks(1.0, 0.5), t_end=30.0, max_step=0.05)
    assert len(tr.jumps) == len(peak_times(1.0, 0.5, 30.0))
    long = [(n, k) for n, k in scanned if n > crossing_scan.SKIP_MIN_STEPS]
    # The steps at the start (on the boundary just left) and near the root, nothing between.
    assert long and all(k <= 3 for _, k in long)


def test_non_affine_atoms_are_scanned_whole(monkeypatch: pytest.MonkeyPatch) -> None:
    from .examples import sin5x

    needs: list[Any] = []
    real = crossing_scan.steps_to_scan

    def spy(events: Any, sol: Any) -> Any:
        need, kept = real(events, sol)
        needs.append(need)
        return need, kept

    monkeypatch.setattr(crossing_scan, "steps_to_scan", spy)
    simulate(sin5x(), t_end=10.0, max_step=math.inf)
    assert needs and all(n is None for n in needs)


def test_offset_or_gated_events_make_every_step_scanned() -> None:
    run = integrate_flow(
        lambda t, y: np.array([y[1], -y[0]]), 0.0, np.array([1.0, 0.0]), 6.0,
        method="RK45", events=[], rtol=1e-8, atol=1e-10, max_step=0.5,
    )
    assert len(run.t) - 1 > crossing_scan.SKIP_MIN_STEPS
    for change in ({"offset": 0.5}, {"gate": 1.0}, {"decided_by": None}):
        ev = SegmentEvent("edge", 1.0, lambda t, y: 0.0, None, "e")
        ev.slots, ev.decided_by = object(), Robustness(("slot", 0))  # type: ignore[assignment]
        for name, value in change.items():
            setattr(ev, name, value)
        assert crossing_scan.steps_to_scan([ev], run) == (None, [ev])


def test_robustness_signs_are_three_valued() -> None:
    signs = np.array([[1.0, -1.0, 0.0, 1.0], [1.0, 1.0, 1.0, 0.0]])
    conj = Robustness(("min", [("slot", 0), ("slot", 1)]))
    disj = Robustness(("max", [("slot", 0), ("slot", 1)]))
    np.testing.assert_array_equal(conj.signs(signs), [1.0, -1.0, 0.0, 0.0])
    np.testing.assert_array_equal(disj.signs(signs), [1.0, 1.0, 1.0, 1.0])
    np.testing.assert_array_equal(Robustness(("band", 0, 1e-9)).signs(signs), [0.0] * 4)
    capped = Robustness(("min", [("slot", 0), ("const", -2.0)]))
    np.testing.assert_array_equal(capped.signs(signs), [-1.0] * 4)


@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853", "Radau"])
def test_samples_are_the_dense_output_also_on_a_step_cut_at_a_root(method: str) -> None:
    def stop(t: float, y: np.ndarray) -> float:
        return float(y[0] - 0.3)

    stop.direction = -1.0  # type: ignore[attr-defined]
    run = integrate_flow(
        lambda t, y: np.array([y[1], -y[0]]), 0.0, np.array([1.0, 0.0]), 6.0,
        method=method, events=[stop], rtol=1e-8, atol=1e-10, max_step=0.7,
    )
    assert run.status == 1 and run.sol is not None
    assert run.t[-1] < run.sol.interpolants[-1].t  # the last step is cut at the root
    grid, states = crossing_scan.sample_steps(run, 8)
    np.testing.assert_allclose(states, run.sol(grid), rtol=0, atol=1e-13)
    np.testing.assert_array_equal(states[:, -1], run.y[:, -1])  # the solver's own points
    assert grid[-1] == run.t[-1]


def test_events_ending_the_segment_together_are_not_root_found_again(monkeypatch: pytest.MonkeyPatch) -> None:
    """At a thermostat switch the guard and the invariant it shares cross at the same instant:
    both are the segment's roots, so neither is looked at in the last sample interval (one
    Brent search per segment for nothing, before); a crossing hidden before it still is."""
    from .examples import thermostat

    calls: list[float] = []
    real = crossing_scan._locate

    def spy(ev: SegmentEvent, sol: Any, lo: float, hi: float) -> float | None:
        calls.append(lo)
        return real(ev, sol, lo, hi)

    monkeypatch.setattr(crossing_scan, "_locate", spy)
    traj = simulate(thermostat(), t_end=60.0)
    assert len(traj.jumps) >= 4 and not calls
    assert traj.stats["missed_crossings_recovered"] == 0
    # the sine trap's peaks inside long steps are still found (and root-found)
    test_affine_sine_trap_misses_no_peak()
    assert calls


def _one_step_run() -> Any:
    """One RK45 step over [0, 1] of ``y' = 1``: a dense output to put event functions on."""
    run = integrate_flow(
        lambda t, y: np.ones(1), 0.0, np.zeros(1), 1.0, method="RK45", events=[],
        rtol=1e-8, atol=1e-10, first_step=1.0, max_step=math.inf,
    )
    assert len(run.t) == 2
    return run


@pytest.mark.parametrize("direction", [-1.0, 1.0])
def test_a_return_to_the_start_side_inside_the_first_sample_interval_is_found(direction: float) -> None:
    """An event that starts within its band on its firing side (-1e-12), is on the other side
    on (0, 1e-3) only and clearly fired from there on: its samples show no sign change (the
    first after the start is at 1/8); the crossing is located at 1e-3."""
    run = _one_step_run()

    def g(t: float, y: np.ndarray) -> float:
        return -direction * (-1e-12 + float(y[0]) * (1e-3 - float(y[0])) * 1e3)

    ev = SegmentEvent("invariant" if direction < 0 else "edge", direction, g, None, "bump", band0=1e-9)
    found = crossing_scan.first_hidden_crossing(run, [ev], 0.0, 1.0, 8)
    assert found is not None and found[1] is ev
    assert found[0] == pytest.approx(1e-3 - 1e-12, abs=1e-12)


def test_a_start_that_never_reaches_the_other_side_fires_once_clearly_left() -> None:
    """An invariant's event that starts within its band below zero and falls: the start is
    not a crossing, but once it is below its start value by the band it has left (the
    hysteresis of events.py): the crossing is where it is."""
    run = _one_step_run()

    def g(t: float, y: np.ndarray) -> float:
        return -1e-12 - float(y[0])

    ev = SegmentEvent("invariant", -1.0, g, None, "falls", band0=1e-9)
    found = crossing_scan.first_hidden_crossing(run, [ev], 0.0, 1.0, 8)
    assert found is not None
    assert found[0] == pytest.approx(1e-9, rel=1e-6)


def test_a_start_on_the_firing_side_that_moves_off_is_no_crossing() -> None:
    """Within its band on the firing side at the start and then on the other side: the usual
    start (nothing to find), however long the first sample interval."""
    run = _one_step_run()

    def g(t: float, y: np.ndarray) -> float:
        return -1e-12 + float(y[0])

    ev = SegmentEvent("invariant", -1.0, g, None, "rises", band0=1e-9)
    assert crossing_scan.first_hidden_crossing(run, [ev], 0.0, 1.0, 8) is None
    # a start outside its band is not the start's concern: an event below -band at t0
    # that stays below has no crossing to find either
    far = SegmentEvent("invariant", -1.0, lambda t, y: -1.0 - float(y[0]), None, "below", band0=1e-9)
    assert crossing_scan.first_hidden_crossing(run, [far], 0.0, 1.0, 8) is None
