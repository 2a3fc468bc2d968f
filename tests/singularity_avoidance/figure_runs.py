"""The run the figure tests draw: the three-state scenario, simulated once per test process
and shared by every figure test module (a full run costs seconds)."""

from __future__ import annotations

import pytest

from singularity_avoidance.analysis import RunAnalysis
from singularity_avoidance.reproduce import SCENARIOS, run_scenario

__all__ = ["three_states_run"]

_RUNS: dict[str, RunAnalysis] = {}


def three_states_run(tmp_path_factory: pytest.TempPathFactory) -> RunAnalysis:
    """The three-state scenario, simulated on the first call (symbolic cache kept out of the
    home, in a temporary directory of ``tmp_path_factory``) and memoised."""
    name = SCENARIOS[0].name
    if name not in _RUNS:
        with pytest.MonkeyPatch.context() as mp:
            mp.setenv("SINGULARITY_AVOIDANCE_CACHE_DIR", str(tmp_path_factory.mktemp("fig_cache")))
            _RUNS[name] = run_scenario(SCENARIOS[0])
    return _RUNS[name]
