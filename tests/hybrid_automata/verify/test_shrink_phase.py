"""A campaign's shrink phase: each refuted property shrunk once, from its lowest failing batch,
to the counterexample the unit itself would have shrunk to."""

from __future__ import annotations

import pickle
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from conftest import FALSE_PROPERTY, TRUE_PROPERTIES, write_ball
from hybrid_automata.verify import load_plan, make_units, report_dict, run_campaign, run_unit, shrink_phase
from hybrid_automata.verify.search import clear_cache
from hybrid_automata.verify.worker_pool import Job, drain

#: A second property refuted in most batches (drop heights above 1 m bounce faster than 4.4 m/s).
SECOND_FALSE = """\
    - {name: impact speed below 4.4, always: "v >= -4.4"}
"""


@pytest.fixture
def two_false_spec(tmp_path: Path) -> Path:
    return write_ball(tmp_path, TRUE_PROPERTIES + FALSE_PROPERTY + SECOND_FALSE)


def test_each_refuted_property_is_shrunk_once_from_its_lowest_failing_batch(
    two_false_spec: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    plan = load_plan(str(two_false_spec))
    units = make_units(plan, 16, 5, batch_size=4)
    in_unit = [run_unit(u) for u in units]  # every unit shrinking its own failures
    failing = {i: [u.batch for u, r in zip(units, in_unit, strict=True) if not r[i].holds] for i in (3, 4)}
    assert all(len(batches) >= 2 for batches in failing.values())  # shrinking per unit repeats
    shrunk: list[tuple[int, int]] = []
    real = shrink_phase.run_shrink

    def recording(task: shrink_phase.ShrinkUnit) -> object:
        shrunk.append((task.prop, task.unit.batch))
        return real(task)

    monkeypatch.setattr("hybrid_automata.verify.campaign.run_shrink", recording)
    clear_cache()
    result = run_campaign(plan, examples=16, seed=5, batch_size=4)
    assert shrunk == [(3, failing[3][0]), (4, failing[4][0])]
    for i in (3, 4):
        verdict = result.verdicts[i]
        own = in_unit[failing[i][0]][i]
        assert verdict.result is not None and verdict.result.counterexample == own.counterexample
        assert verdict.shrinks == own.shrinks > 0
        assert verdict.examples == sum(r[i].examples for r in in_unit)


def test_the_shrink_phase_runs_on_the_workers_with_the_same_report(two_false_spec: Path) -> None:
    plan = load_plan(str(two_false_spec))
    clear_cache()
    serial = run_campaign(plan, examples=12, seed=2, batch_size=3)
    parallel = run_campaign(plan, examples=12, seed=2, batch_size=3, jobs=2)
    assert report_dict(parallel) == report_dict(serial)
    assert [v.holds for v in serial.verdicts] == [True, True, True, False, False]


def test_a_failed_shrink_keeps_the_example_as_drawn(two_false_spec: Path) -> None:
    plan = load_plan(str(two_false_spec))
    units = make_units(plan, 8, 1, batch_size=4, shrink=False)
    drawn = [run_unit(u) for u in units]
    tasks = shrink_phase.shrink_units(units, drawn)
    assert [t.prop for t in tasks] == [3, 4]
    assert pickle.loads(pickle.dumps(tasks[0])) == tasks[0]  # plain data, for spawn and Dask
    kept = shrink_phase.with_shrunk(units, drawn, tasks, [None, shrink_phase.run_shrink(tasks[1])])
    k3, k4 = (next(k for k, r in enumerate(drawn) if not r[i].holds) for i in (3, 4))
    assert kept[k3][3] == drawn[k3][3] and drawn[k3][3].shrinks == 0  # as drawn
    assert kept[k4][4] != drawn[k4][4] and kept[k4][4].shrinks > 0  # shrunk


def test_a_task_failing_twice_is_reported_not_lost_and_follow_ups_go_first() -> None:
    calls: dict[int, int] = {}
    order: list[int] = []

    def flaky(batch: int) -> int:
        calls[batch] = calls.get(batch, 0) + 1
        if batch == 1 or (batch == 2 and calls[2] == 1):
            raise RuntimeError(f"boom {batch}")
        return 10 * batch

    seen: dict[int, tuple[object, str | None]] = {}

    def done(job: Job, result: object, error: str | None) -> list[Job]:
        seen[job.task] = (result, error)
        order.append(job.task)
        return [Job(flaky, 100)] if job.task == 0 else []  # a follow-up of the first task

    with ThreadPoolExecutor(max_workers=1) as pool:
        drain(pool, 1, [Job(flaky, b) for b in (0, 1, 2, 3)], done)
    assert order == [0, 100, 1, 2, 3]  # the follow-up ahead of the tasks still waiting
    assert seen[2] == (20, None)  # failed once, then passed when run again
    result, error = seen[1]
    assert result is None and error is not None and "boom 1" in error and "first attempt" in error


def test_the_scheduler_decides_a_shrink_once_every_lower_batch_is_done(two_false_spec: Path) -> None:
    plan = load_plan(str(two_false_spec))
    units = make_units(plan, 16, 5, batch_size=4, shrink=False)
    drawn = [run_unit(u) for u in units]
    scheduler = shrink_phase.ShrinkScheduler(units)
    decided: list[tuple[int, int]] = []
    for k in (3, 2, 1, 0):  # the units finish in reverse order
        decided += [(t.prop, t.unit.batch) for t in scheduler.unit_done(units[k], drawn[k])]
        if k:
            assert not decided  # batch 0 is not done: nothing is decided yet
    assert sorted(decided) == [(t.prop, t.unit.batch) for t in shrink_phase.shrink_units(units, drawn)]
