"""One run per drawn values: the values handed to the loader, the spec builder, the run cache."""

from __future__ import annotations

import math
import struct
from pathlib import Path

from examples import bouncing_ball
from hypothesis import given
from hypothesis import strategies as st

from hybrid_automata.simulate import SimulationOptions
from hybrid_automata.spec import load_spec
from hybrid_automata.spec.yaml_source import parse_scalar
from hybrid_automata.verify.runs import (
    AutomatonBuilder,
    SpecBuilder,
    clear_cache,
    format_value,
    override_value,
    run_example,
    simulations_made,
)

BALL = (
    "name: ball\nparameters: {g: 9.81, e: 0.8}\nvariables: [x, v]\n"
    "locations:\n  fall: {flow: {x: v, v: -g}, invariant: x >= 0}\n"
    "edges: [{source: fall, target: fall, guard: x <= 0 and v < 0, reset: {v: -e*v}}]\n"
    "initial: {location: fall, state: {x: 1.0, v: 0.0}}\nsimulation: {t_end: 2}\n"
)

@given(st.floats(allow_nan=True, allow_infinity=True) | st.integers() | st.booleans() | st.text(max_size=8))
def test_an_override_value_is_what_the_yaml_reading_of_its_text_gives(value: object) -> None:
    # SpecBuilder hands finite floats to the loader as they are: the same value, bit for
    # bit, as `hybrid simulate --set NAME=TEXT` reads from the text a reproduce command shows.
    given_value = override_value(value)
    read = parse_scalar(format_value(value))
    if isinstance(given_value, str):
        assert given_value == format_value(value)
    else:
        assert type(value) is float and math.isfinite(value)
        assert type(read) is float and struct.pack("<d", read) == struct.pack("<d", given_value)


def test_a_spec_built_with_float_values_equals_the_one_built_from_their_text(tmp_path: Path) -> None:
    spec = tmp_path / "ball.yaml"
    spec.write_text(BALL)
    values = {("parameters", "e"): 0.1 + 0.2, ("initial", "x"): -0.0, ("parameters", "g"): 1e-5}
    automaton, options = SpecBuilder(str(spec)).build(values)
    texts = {name: format_value(v) for (_group, name), v in values.items()}
    expected = load_spec(spec, overrides=texts)
    assert automaton == expected.automaton and options == expected.options
    assert math.copysign(1.0, automaton.initial_state["x"]) == -1.0


def test_a_run_is_simulated_once_per_builder_and_values_until_the_cache_is_cleared() -> None:
    builder = AutomatonBuilder(bouncing_ball(), SimulationOptions(t_end=1.0))
    values = {("parameters", "e"): 0.7, ("initial", "x"): 1.5}
    clear_cache()
    before = simulations_made()
    first = run_example(builder, values)
    assert run_example(builder, dict(values)) is first and simulations_made() == before + 1
    assert first.trajectory is not None and first.error is None
    other = run_example(builder, {**values, ("initial", "x"): 1.25})
    assert other is not first and simulations_made() == before + 2
    clear_cache()
    assert run_example(builder, values) is not first and simulations_made() == before + 3


def test_a_build_that_fails_is_a_run_with_its_error_and_no_simulation(tmp_path: Path) -> None:
    spec = tmp_path / "ball.yaml"
    spec.write_text(BALL)
    clear_cache()
    before = simulations_made()
    run = run_example(SpecBuilder(str(spec)), {("parameters", "nosuch"): 1.0})
    assert run.trajectory is None and run.error is not None and "nosuch" in run.error
    assert simulations_made() == before
