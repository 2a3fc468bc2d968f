"""Checking each property kind on one simulated run, against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from examples import bouncing_ball, thermostat

from conftest import G
from hybrid_automata.model import Signal
from hybrid_automata.runtime import CompiledAutomaton
from hybrid_automata.simulate import simulate
from hybrid_automata.verify import PropertySpec, build_property, evaluate_constants

OPTS = {"t_end": 3.0, "rtol": 1e-10, "atol": 1e-12}


def check(automaton, prop: dict, constants: dict | None = None):  # type: ignore[no-untyped-def]
    traj = simulate(automaton, **OPTS)
    ca = CompiledAutomaton(automaton)
    consts = evaluate_constants(constants or {}, automaton, ca)
    return build_property(PropertySpec.model_validate(prop)).check(traj, ca, consts), traj


def test_always_true_energy_uses_initial_constant() -> None:
    res, _ = check(bouncing_ball(h0=2.0, e=0.7), {"name": "E", "always": "0.5*v**2 + g*x <= E0 + 1e-6"},
                   {"E0": "0.5*v**2 + g*x"})
    assert res.holds and res.violation is None


def test_always_false_is_localised_by_bisection() -> None:
    # v = -g t until the first impact at sqrt(2 h0/g) = 0.639 s; v = -6 at t = 6/g = 0.6116 s
    res, _ = check(bouncing_ball(h0=2.0), {"name": "s", "always": "v >= -6"})
    assert not res.holds
    v = res.violation
    assert v is not None and v.location == "fall" and v.j == 0
    assert v.t == pytest.approx(6 / G, abs=1e-9)
    assert -1e-6 < v.value < 0  # robustness just below zero at the first violation
    assert v.state["v"] == pytest.approx(-6.0, abs=1e-6)


def test_always_checks_both_sides_of_each_jump() -> None:
    # x <= 0 only at the impact instants: integrator points may miss nothing, jumps must catch it
    res, _ = check(bouncing_ball(h0=1.0), {"name": "up", "always": "x > 1e-9", "resolution": {"points": 2}})
    t1 = math.sqrt(2 / G)
    assert not res.holds and res.violation is not None
    assert res.violation.t == pytest.approx(t1, rel=1e-6)


def test_invariants_hold_and_fail() -> None:
    ok, _ = check(thermostat(), {"name": "inv", "invariants": True})
    assert ok.holds
    # fixed-step Euler checks the guard once per step: x overshoots below 0 before the bounce
    m = bouncing_ball(h0=1.0)
    traj = simulate(m, t_end=1.0, method="Euler", euler_dt=0.01)
    res = build_property(PropertySpec.model_validate({"name": "inv", "invariants": True})).check(
        traj, CompiledAutomaton(m), {})
    assert not res.holds and res.violation is not None
    assert res.violation.location == "fall" and res.violation.state["x"] < -1e-6
    assert res.violation.t == pytest.approx(math.sqrt(2 / G), abs=0.011)


def test_continuous_reports_the_jump_size() -> None:
    e, h0 = 0.8, 1.0
    res, traj = check(bouncing_ball(h0=h0, e=e), {"name": "c", "continuous": ["x", "v"]})
    assert not res.holds and res.violation is not None
    v1 = math.sqrt(2 * G * h0)
    assert res.violation.value == pytest.approx((1 + e) * v1, rel=1e-6)  # v: -v1 -> e v1
    assert res.violation.t == pytest.approx(traj.jumps[0].t) and res.violation.j == 1
    ok, _ = check(bouncing_ball(), {"name": "c", "continuous": ["x", "0.5*v**2 + g*x - 0.5*v**2"]})
    assert ok.holds


def test_eventually_max_jumps_termination() -> None:
    m = bouncing_ball(h0=1.0, e=0.8)
    assert check(m, {"name": "e", "eventually": "v > 3"})[0].holds
    res, traj = check(m, {"name": "e", "eventually": "x >= 1.5"})
    assert not res.holds and res.violation is not None
    assert res.violation.value == pytest.approx(-0.5, abs=1e-6)  # closest: x = 1 at t = 0
    res, traj = check(m, {"name": "n", "max_jumps": 3})
    assert not res.holds and res.violation is not None and res.violation.j == 4
    assert res.violation.t == pytest.approx(traj.jumps[3].t)
    assert check(m, {"name": "n", "max_jumps": 10_000})[0].holds
    assert check(m, {"name": "t", "termination": ["t_end"]})[0].holds  # Zeno time 4.06 s > t_end 3
    res, _ = check(m, {"name": "t", "termination": ["zeno", "blocked"]})
    assert not res.holds and res.violation is not None and "'t_end'" in res.violation.message
    assert res.violation.t == 3.0


def test_signals_are_usable_in_properties() -> None:
    energy = Signal("energy", lambda t, y, loc: 0.5 * y[1] ** 2 + 9.81 * y[0], "mechanical energy", "J/kg")
    m = bouncing_ball(h0=1.5, e=0.6).with_changes(signals=(energy,))
    assert check(m, {"name": "E", "always": "energy <= 9.81*1.5 + 1e-6"})[0].holds
    res, _ = check(m, {"name": "c", "continuous": ["energy"], "tolerance": 1e-3})
    assert not res.holds and res.violation is not None
    assert res.violation.value == pytest.approx(-(1 - 0.6**2) * 9.81 * 1.5, rel=1e-6)


def test_unresolvable_name_is_a_violation_not_a_crash() -> None:
    m = bouncing_ball()
    traj = simulate(m, **OPTS)
    prop = build_property(PropertySpec.model_validate({"name": "z", "always": "zz >= 0"}))
    res = prop.check(traj, CompiledAutomaton(m), {})
    assert not res.holds and res.violation is not None and "cannot be evaluated" in res.violation.message
    assert np.isnan(res.violation.value)
