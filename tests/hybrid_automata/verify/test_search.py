"""The hypothesis search: refutation, shrinking to the boundary, true properties, seeds."""

from __future__ import annotations

import math

import pytest
from examples import bouncing_ball

from conftest import X_CRITICAL, G
from hybrid_automata.simulate import SimulationOptions
from hybrid_automata.verify import (
    AutomatonBuilder,
    PropertySpec,
    Range,
    Varied,
    build_property,
    reproduce_command,
    search_property,
)

OPTIONS = SimulationOptions(t_end=2.0, rtol=1e-9, atol=1e-11)
VARIED = (Varied("parameters", "e", Range(0.5, 0.95)), Varied("initial", "x", Range(0.5, 3.0)))


def prop(**kw: object):  # type: ignore[no-untyped-def]
    return build_property(PropertySpec.model_validate({"name": "p", **kw}))


@pytest.fixture(scope="module")
def builder() -> AutomatonBuilder:
    return AutomatonBuilder(bouncing_ball(), OPTIONS)


def test_false_property_is_refuted_and_shrunk_to_the_boundary(builder: AutomatonBuilder) -> None:
    # v >= -6 fails exactly for drop heights x0 > 36/(2g) = 1.835 m (first impact speed
    # sqrt(2 g x0)); e plays no role, so it shrinks to its lower bound.
    res = search_property(prop(always="v >= -6"), builder, VARIED, examples=25, seed=3)
    assert not res.holds and res.counterexample is not None
    cx = res.counterexample
    x0 = cx.initial["x"]
    assert X_CRITICAL < x0 <= 2.0  # the simplest float beyond the boundary, not a random draw
    assert cx.parameters == {"e": 0.5}
    # the violation: v crosses -6 at t = 6/g in 'fall', before the first impact
    assert cx.violation.location == "fall" and cx.violation.j == 0
    assert cx.violation.t == pytest.approx(6 / G, abs=1e-8)
    assert math.sqrt(2 * x0 / G) > 6 / G
    assert res.shrinks > 0 and 1 <= res.examples <= 25


def test_true_property_passes_every_example(builder: AutomatonBuilder) -> None:
    res = search_property(prop(always="0.5*v**2 + g*x <= E0 + 1e-6"), builder, VARIED, examples=20, seed=1,
                          constants={"E0": "0.5*v**2 + g*x"})
    assert res.holds and res.counterexample is None
    assert res.examples == 20


def test_same_seed_same_result_other_seed_same_verdict(builder: AutomatonBuilder) -> None:
    runs = [search_property(prop(always="v >= -6"), builder, VARIED, examples=15, seed=s) for s in (5, 5, 6)]
    assert runs[0] == runs[1]
    assert not runs[2].holds


def test_choices_are_sampled() -> None:
    varied = (Varied("parameters", "e", Range(0.5, 0.95)),)
    from hybrid_automata.verify import Choices

    varied_h = (Varied("initial", "x", Choices((0.5, 1.0, 2.5))),)
    b = AutomatonBuilder(bouncing_ball(), OPTIONS)
    res = search_property(prop(always="v >= -6"), b, varied + varied_h, examples=10, seed=0)
    assert not res.holds and res.counterexample is not None
    assert res.counterexample.initial == {"x": 2.5}  # the only choice above the boundary


def test_blocked_runs_and_failed_builds_are_counterexamples() -> None:
    b = AutomatonBuilder(bouncing_ball(), OPTIONS)
    # a ball starting below the floor violates its invariant: the bounce is not taken (its
    # target invariant fails at the reset state) and the run is blocked at t = 0
    res = search_property(prop(termination=["t_end"]), b, (Varied("initial", "x", Range(-1.0, -0.5)),),
                          examples=3, seed=0)
    assert not res.holds and res.counterexample is not None
    assert res.counterexample.violation.t == 0.0 and "'blocked'" in res.counterexample.violation.message
    # an automaton built in Python has no document paths to vary: the run cannot be built
    res = search_property(prop(max_jumps=100), b, (Varied("plugin", "robot.q2", Range(0.0, 1.0)),),
                          examples=3, seed=0)
    assert not res.holds and res.counterexample is not None
    assert "run failed" in res.counterexample.violation.message and res.examples == 1


def test_reproduce_command_quotes_values() -> None:
    cmd = reproduce_command("specs/my spec.yaml", {"e": 0.5, "x": 2.0000000000000004, "mode": "a b"})
    assert cmd == ("hybrid simulate 'specs/my spec.yaml' --set e=0.5 --set x=2.0000000000000004 "
                   "--set 'mode=a b'")
