"""Guided falsification: the optimizer drives the runs by robustness; hypothesis shrinks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import FALSE_PROPERTY, TRUE_PROPERTIES, X_CRITICAL, write_ball
from hybrid_automata.errors import InvalidOptionError
from hybrid_automata.verify import load_plan, make_units, report_dict, run_campaign, search_property
from hybrid_automata.verify.falsify import _coordinates, _decode
from hybrid_automata.verify.search import clear_cache
from hybrid_automata.verify.section import Choices, Range, Varied

NARROW = """\
    - {name: narrow, stl: "always (v >= -7.6)"}
"""


def test_guided_finds_and_shrinks_like_the_random_search(tmp_path: Path) -> None:
    plan = load_plan(str(write_ball(tmp_path, TRUE_PROPERTIES + FALSE_PROPERTY)))
    prop = plan.properties[-1]
    clear_cache()
    guided = search_property(prop, plan.builder, plan.varied, examples=20, seed=0,
                             constants=plan.section.constants, search="guided")
    assert not guided.holds and guided.counterexample is not None
    assert 1 <= guided.examples <= 20 and guided.shrinks > 0
    x = guided.counterexample.initial["x"]
    assert X_CRITICAL < x <= 3.0
    random = search_property(prop, plan.builder, plan.varied, examples=20, seed=0,
                             constants=plan.section.constants)
    assert random.counterexample is not None
    assert guided.counterexample.overrides == random.counterexample.overrides  # both shrink to e=0.5, x=2


def test_guided_climbs_to_a_small_failing_corner(tmp_path: Path) -> None:
    # v >= -7.6 fails only for drop heights x0 > 7.6**2 / (2 g) = 2.944 m, 2 % of [0.5, 3]
    plan = load_plan(str(write_ball(tmp_path, NARROW)))
    prop = plan.properties[0]
    found = []
    for seed in range(3):
        clear_cache()
        res = search_property(prop, plan.builder, plan.varied, examples=40, seed=seed,
                              constants=plan.section.constants, search="guided")
        found.append(not res.holds)
        if res.counterexample is not None:
            assert res.counterexample.initial["x"] > 7.6**2 / (2 * 9.81)
    assert all(found)


def test_guided_holds_when_nothing_fails_and_counts_its_runs(tmp_path: Path) -> None:
    plan = load_plan(str(write_ball(tmp_path, TRUE_PROPERTIES)))
    res = search_property(plan.properties[0], plan.builder, plan.varied, examples=7, seed=1,
                          constants=plan.section.constants, search="guided")
    assert res.holds and res.examples == 7 and res.counterexample is None


def test_guided_campaign_is_reproducible_and_independent_of_jobs(tmp_path: Path) -> None:
    plan = load_plan(str(write_ball(tmp_path, TRUE_PROPERTIES + FALSE_PROPERTY)))
    one = run_campaign(plan, examples=8, seed=2, search="guided", batch_size=4)
    two = run_campaign(plan, examples=8, seed=2, search="guided", batch_size=4, jobs=2)
    assert report_dict(one) == report_dict(two)
    assert [v.holds for v in one.verdicts] == [True, True, True, False]
    with pytest.raises(InvalidOptionError, match="--search"):
        make_units(plan, 4, 0, search="annealing")


def test_box_coordinates_and_decoding() -> None:
    varied = [Varied("parameters", "a", Range(0.0, 2.0)), Varied("parameters", "b", Range(1.0, 1.0)),
              Varied("plugin", "c", Choices(("x", "y", "z")))]
    coords = _coordinates(varied)
    assert coords == [(0, 0.0, 2.0), (2, 0.0, 3.0)]  # the fixed range is not a coordinate
    values = _decode(varied, coords, np.array([1.5, 0.999]))
    assert values == {("parameters", "a"): 2.0, ("parameters", "b"): 1.0, ("plugin", "c"): "z"}
    values = _decode(varied, coords, np.array([0.25, 0.5]))
    assert values == {("parameters", "a"): 0.5, ("parameters", "b"): 1.0, ("plugin", "c"): "y"}


def test_guided_find_is_shrunk_with_one_point_domains() -> None:
    from examples import bouncing_ball

    from hybrid_automata.simulate import SimulationOptions
    from hybrid_automata.verify import AutomatonBuilder, PropertySpec, build_property

    prop = build_property(PropertySpec.model_validate({"name": "s", "always": "v >= -6"}))
    varied = [Varied("parameters", "e", Range(0.8, 0.8)), Varied("parameters", "g", Choices((9.81,))),
              Varied("initial", "x", Range(0.5, 3.0)), Varied("parameters", "k", Choices((1, 2, 3)))]
    builder = AutomatonBuilder(bouncing_ball().with_changes(parameters={"g": 9.81, "e": 0.8, "k": 1.0}),
                               SimulationOptions(t_end=2.0))
    res = search_property(prop, builder, varied, examples=20, seed=0, search="guided")
    assert not res.holds and res.counterexample is not None
    assert res.shrinks > 0  # hypothesis replayed the optimiser's find and shrank it
    assert res.counterexample.overrides == {"e": 0.8, "g": 9.81, "x": 2.0, "k": 1}
