"""One draw for all properties of a batch: the verdicts of searching them one at a time."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybrid_automata.verify import load_plan, search_property
from hybrid_automata.verify.joint_search import search_properties
from hybrid_automata.verify.search import clear_cache

REPO = Path(__file__).resolve().parents[3]


def _verdict(r):  # type: ignore[no-untyped-def]
    cx = r.counterexample.to_dict() if r.counterexample is not None else None
    return r.name, r.holds, r.examples, cx


@pytest.mark.parametrize("seed", [0, 5])
def test_one_draw_gives_each_property_its_own_verdict(mixed_spec: Path, seed: int) -> None:
    """Same holds, same examples to the first failure, same shrunk counterexample (values,
    time, location, value, message) as each property's own search; the progress ticks too."""
    plan = load_plan(str(mixed_spec))
    ticks = {"own": 0, "joint": 0}
    clear_cache()
    own = [
        search_property(p, plan.builder, plan.varied, examples=8, seed=seed, constants=plan.section.constants,
                        progress=lambda: ticks.__setitem__("own", ticks["own"] + 1))
        for p in plan.properties
    ]
    clear_cache()
    joint = search_properties(plan.properties, plan.builder, plan.varied, examples=8, seed=seed,
                              constants=plan.section.constants,
                              progress=lambda: ticks.__setitem__("joint", ticks["joint"] + 1))
    assert [_verdict(r) for r in joint] == [_verdict(r) for r in own]
    assert any(not r.holds for r in joint) and any(r.holds for r in joint)
    assert ticks["joint"] == ticks["own"]


def test_the_ball_campaign_keeps_its_counterexamples() -> None:
    """The shipped ball spec: three properties hold, the impact speed is refuted at the same
    example and shrunk to the same drop height as when searched alone."""
    plan = load_plan(str(REPO / "specs" / "bouncing_ball.yaml"))
    clear_cache()
    joint = search_properties(plan.properties, plan.builder, plan.varied, examples=12, seed=1,
                              constants=plan.section.constants)
    clear_cache()
    own = [
        search_property(p, plan.builder, plan.varied, examples=12, seed=1, constants=plan.section.constants)
        for p in plan.properties
    ]
    assert [_verdict(r) for r in joint] == [_verdict(r) for r in own]


def test_a_single_property_is_searched_alone(mixed_spec: Path) -> None:
    plan = load_plan(str(mixed_spec))
    (one,) = search_properties(plan.properties[:1], plan.builder, plan.varied, examples=4, seed=0)
    assert _verdict(one) == _verdict(search_property(plan.properties[0], plan.builder, plan.varied,
                                                     examples=4, seed=0))
