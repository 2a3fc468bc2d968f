"""Campaigns: work units independent of --jobs, spawn-safe, same verdicts in parallel."""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import pytest

from conftest import X_CRITICAL
from hybrid_automata.verify import load_plan, make_units, report_dict, report_text, run_campaign, run_unit


def test_units_depend_on_examples_and_batches_only(mixed_spec: Path) -> None:
    plan = load_plan(str(mixed_spec))
    units = make_units(plan, 10, 7)
    assert [u.examples for u in units] == [3, 3, 3, 1]
    assert [u.seed for u in units] == [7, 1_000_010, 2_000_013, 3_000_016]
    assert [u.examples for u in make_units(plan, 10, 7, batch_size=10)] == [10]
    assert pickle.loads(pickle.dumps(units[0])) == units[0]


def test_run_unit_searches_every_property(mixed_spec: Path) -> None:
    plan = load_plan(str(mixed_spec))
    (unit,) = make_units(plan, 6, 0, batch_size=6)
    results = run_unit(unit)
    assert [r.name for r in results] == [p.name for p in plan.properties]
    assert [r.holds for r in results] == [True, True, True, False]


def test_jobs_2_gives_the_verdicts_of_jobs_1(mixed_spec: Path) -> None:
    plan = load_plan(str(mixed_spec))
    serial = run_campaign(plan, examples=12, seed=4, jobs=1)
    parallel = run_campaign(plan, examples=12, seed=4, jobs=2)
    assert [v.holds for v in serial.verdicts] == [True, True, True, False]
    # not only the verdicts: the whole report (examples, counterexamples, shrinks) is identical
    assert report_dict(parallel) == report_dict(serial)
    cx = serial.verdicts[-1].to_dict()["counterexample"]
    assert X_CRITICAL < cx["initial"]["x"] <= 3.0


def test_workers_are_forked_only_from_a_single_threaded_process() -> None:
    import sys
    import threading

    from hybrid_automata.verify.local_run import worker_context

    if sys.platform.startswith("linux") and threading.active_count() == 1:
        assert worker_context().get_start_method() == "fork"
    stop = threading.Event()
    helper = threading.Thread(target=stop.wait)
    helper.start()
    try:
        assert worker_context().get_start_method() == "spawn"
    finally:
        stop.set()
        helper.join()


def test_a_campaign_leaves_the_heap_unfrozen_and_a_callers_freeze_alone(mixed_spec: Path) -> None:
    import gc

    plan = load_plan(str(mixed_spec))
    assert gc.get_freeze_count() == 0
    run_campaign(plan, examples=2, seed=0, batch_size=1)
    assert gc.get_freeze_count() == 0  # frozen while it ran, not after
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        run_campaign(plan, examples=2, seed=0, batch_size=1)
        # the caller's freeze is kept (less the frozen objects freed meanwhile by refcount)
        assert gc.get_freeze_count() > frozen // 2
    finally:
        gc.unfreeze()


def test_a_campaign_counts_the_simulations_it_ran(mixed_spec: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import hybrid_automata.verify.runs as runs_module

    calls = [0]
    real = runs_module.simulate

    def counting(*args: Any, **kwargs: Any) -> Any:
        calls[0] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(runs_module, "simulate", counting)
    runs_module.clear_cache()
    plan = load_plan(str(mixed_spec))
    serial = run_campaign(plan, examples=12, seed=4, jobs=1)
    assert serial.simulations == calls[0] >= 12  # every example drawn, and any new run of the shrink
    assert serial.wall_time_s > 0
    text = report_text(serial)
    assert text.splitlines()[-1].startswith(f"{serial.simulations} simulations in ")
    assert "simulations" not in report_dict(serial) and "wall_time_s" not in report_dict(serial)
    runs_module.clear_cache()  # (forked workers start with this process's cache)
    parallel = run_campaign(plan, examples=12, seed=4, jobs=2)  # counted in the workers
    assert parallel.simulations >= serial.simulations
