"""The scan's scalar skip rule for short segments (:mod:`hybrid_automata.step_bounds`): every
claim it makes holds on a fine grid (that it changes no jump on sine traps is tested with
the vectorised rule in ``test_crossing_scan.py``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import hybrid_automata.crossing_scan as crossing_scan
from hybrid_automata import affine_steps, step_bounds
from hybrid_automata.model import HybridAutomaton, edge_from_text, location_from_text
from hybrid_automata.simulate import simulate

from .examples import bouncing_ball, thermostat, water_tanks
from .test_crossing_scan import peaks


def ramp_in_time() -> HybridAutomaton:
    """Atoms that read ``t`` and a constant: ``x - 0.3 t >= 0.2`` on a decaying ``x``."""
    return HybridAutomaton(
        name="ramp",
        variables=("x",),
        locations=(
            location_from_text("a", {"x": "-0.5*x + 1"}, "x - 0.3*t <= 1.5"),
            location_from_text("b", {"x": "-x"}, "x + 0.1*t >= 0.2"),
        ),
        edges=(
            edge_from_text("a", "b", None, "x - 0.3*t >= 1.5"),
            edge_from_text("b", "a", None, "x + 0.1*t <= 0.2", {"x": "x + 2"}),
        ),
        initial_location="a",
        initial_state={"x": 0.0},
    )


SYSTEMS = {
    "ball": (bouncing_ball(), {"t_end": 5.0}),
    "thermostat": (thermostat(), {"t_end": 30.0}),
    "tanks": (water_tanks(), {"t_end": 2.0}),
    "peaks": (peaks(3.0, 0.999), {"t_end": 6.0, "max_step": math.inf}),
    "tilted": (peaks(1.0, 0.5, 0.01), {"t_end": 12.0, "max_step": math.inf}),
    "ramp": (ramp_in_time(), {"t_end": 12.0}),
}


def _decisions(automaton: HybridAutomaton, monkeypatch: pytest.MonkeyPatch, **options: Any) -> list[Any]:
    """Every segment the rule decided, with what is needed to check it there (the spy runs
    inside the scan, where the slot values follow the finished segment)."""
    seen: list[Any] = []
    real = step_bounds.short_segment_steps

    def spy(events: Any, sol: Any) -> bool:
        decided = real(events, sol)
        if decided:
            seen.append(_fine_grid_claims(events, sol))
        return decided

    monkeypatch.setattr(crossing_scan, "short_segment_steps", spy)
    monkeypatch.setattr(crossing_scan, "SKIP_MIN_STEPS", 10**9)  # the scalar rule on every segment
    simulate(automaton, **options)
    return seen


def _fine_grid_claims(events: Any, sol: Any) -> list[tuple[str, int]]:
    """``(what, sign changes)`` of each event on each step of a decided segment, sampled
    densely with the per-point event functions: at most one on a step before the last, none
    on the last up to one time resolution before the stop; a guard with a target term is
    negative there."""
    out: list[tuple[str, int]] = []
    ts = sol.t
    t_stop = float(ts[-1])
    for j in range(len(ts) - 1):
        last = j == len(ts) - 2
        hi = t_stop - 1e-12 * max(1.0, abs(t_stop)) if last else float(ts[j + 1])
        if hi <= ts[j]:
            continue
        grid = np.linspace(float(ts[j]), hi, 121)
        for ev in events:
            slots = ev.slots
            if ev.negative_only:
                g = np.array([ev.decided_by.compiled(slots.at(float(t), np.asarray(sol.sol(t), dtype=float)))
                              for t in grid])
                out.append(("guard", int((g >= 0).sum())))
                continue
            g = np.array([ev(float(t), np.asarray(sol.sol(t), dtype=float)) for t in grid])
            changes = int(np.count_nonzero(np.diff(np.signbit(g)) != 0))
            out.append(("last" if last else "step", changes))
    return out


@pytest.mark.parametrize("name", sorted(SYSTEMS))
@pytest.mark.parametrize("method", ["RK23", "RK45"])
def test_every_claim_holds_on_a_fine_grid(name: str, method: str, monkeypatch: pytest.MonkeyPatch) -> None:
    automaton, options = SYSTEMS[name]
    seen = _decisions(automaton, monkeypatch, method=method, **options)
    assert seen, "the rule decided no segment"
    for claims in seen:
        for what, count in claims:
            if what == "guard":
                assert count == 0, "a guard claimed negative reached zero"
            elif what == "last":
                assert count == 0, "an event claimed to keep its sign on the last step changed it"
            else:
                assert count <= 1, "an event claimed to change sign at most once changed it twice"


def test_the_ball_and_the_thermostat_are_decided_whole(monkeypatch: pytest.MonkeyPatch) -> None:
    """The segments the rule is for: every one of them needs no scan (the benchmarks'
    figures rest on this)."""
    for automaton, t_end in ((bouncing_ball(), 10.0), (thermostat(), 30.0)):
        results: list[bool] = []
        real = step_bounds.short_segment_steps

        def spy(events: Any, sol: Any, real: Any = real, results: list[bool] = results) -> bool:
            results.append(real(events, sol))
            return results[-1]

        monkeypatch.setattr(crossing_scan, "short_segment_steps", spy)
        tr = simulate(automaton, t_end=t_end, rtol=1e-10, atol=1e-12)
        assert tr.jumps and results and all(results)


def test_a_hidden_pair_of_crossings_is_not_decided(monkeypatch: pytest.MonkeyPatch) -> None:
    """The sine trap with affine atoms: each peak above the level fits inside one step."""
    undecided = []
    real = step_bounds.short_segment_steps

    def spy(events: Any, sol: Any) -> bool:
        decided = real(events, sol)
        undecided.append(not decided)
        return decided

    monkeypatch.setattr(crossing_scan, "short_segment_steps", spy)
    monkeypatch.setattr(crossing_scan, "SKIP_MIN_STEPS", 10**9)
    tr = simulate(peaks(3.0, 0.99999), t_end=20.0, max_step=math.inf)
    assert tr.stats["missed_crossings_recovered"] == 10
    assert any(undecided)


def test_tree_spans() -> None:
    up, down = affine_steps.SlotSpan(-1.0, 1.0, 1), affine_steps.SlotSpan(-1.0, 1.0, -1)
    high = affine_steps.SlotSpan(2.0, 3.0, 0)
    low = affine_steps.SlotSpan(-3.0, -2.0, 0)
    spans = [up, down, high, low]
    span = step_bounds.tree_span
    assert span(("min", [("slot", 0), ("slot", 2)]), spans) == (-1.0, 1.0, 1)  # the lower one rules
    assert span(("max", [("slot", 1), ("slot", 3)]), spans) == (-1.0, 1.0, -1)
    assert span(("min", [("slot", 0), ("slot", 1)]), spans).direction == 0  # opposite ways
    assert span(("max", [("slot", 0), ("slot", 0)]), spans).direction == 1  # one way
    assert span(("min", [("slot", 0), ("const", 5.0)]), spans).direction == 1
    assert span(("band", 0, 1e-9), spans) == affine_steps.UNKNOWN
    assert span(("min", [("slot", 3), ("band", 0, 1e-9)]), spans).hi == -2.0  # negative whatever the band


def test_a_crossing_before_the_stop_and_back_after_it_is_scanned(monkeypatch: pytest.MonkeyPatch) -> None:
    """The segment's last step, cut at the stop of ``t >= T``, holds the start of a peak of
    ``x`` above 0.99999 whose end lies past the stop: the solver's end-point test, over the
    whole step, saw neither crossing; the earlier edge must still be taken."""
    rotation = {"x": "3.0*v", "v": "-3.0*x"}
    automaton = HybridAutomaton(
        name="peak_then_clock",
        variables=("x", "v"),
        locations=(
            location_from_text("low", rotation),
            location_from_text("peak", rotation),
            location_from_text("clock", rotation),
        ),
        edges=(
            edge_from_text("low", "peak", None, "x >= 0.99999"),
            edge_from_text("low", "clock", None, "t >= 0.5236"),  # inside the peak
        ),
        initial_location="low",
        initial_state={"x": 0.0, "v": 1.0},
    )
    monkeypatch.setattr(crossing_scan, "SKIP_MIN_STEPS", 10**9)  # the scalar rule on every segment
    tr = simulate(automaton, t_end=1.0, max_step=math.inf)
    first = (math.pi / 2 - math.acos(0.99999)) / 3.0
    assert tr.jumps[0].target == "peak"
    assert tr.jumps[0].t == pytest.approx(first, abs=1e-6)
