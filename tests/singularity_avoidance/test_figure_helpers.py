"""The shared figure helpers: the state colours, from one real run of the shipped spec."""

from __future__ import annotations

import pytest

from singularity_avoidance.analysis import RunAnalysis
from singularity_avoidance.figure_helpers import state_colors

from .figure_runs import three_states_run


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> RunAnalysis:
    """The three-state scenario, simulated once (symbolic cache kept out of the home)."""
    return three_states_run(tmp_path_factory)


def test_state_colours_are_distinct_and_cover_every_state(run: RunAnalysis) -> None:
    colors = state_colors(run)
    assert set(colors) == set(run.states)
    assert len({tuple(c) for c in colors.values()}) == len(colors)
