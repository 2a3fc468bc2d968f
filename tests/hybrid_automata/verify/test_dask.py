"""Campaigns on Dask: a 2-worker LocalCluster gives the report of ``--jobs 1``; failing units
are retried, then reported."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import distributed  # noqa: F401  # in the test extra: CI runs these tests
import pytest

from conftest import FALSE_PROPERTY, TRUE_PROPERTIES, write_ball
from hybrid_automata.errors import InvalidOptionError
from hybrid_automata.verify import load_plan, report_json, run_campaign
from hybrid_automata.verify.dask_backend import parse_dask_address, run_units_on_dask


def test_local_cluster_report_is_byte_identical_to_jobs_1(tmp_path: Path) -> None:
    plan = load_plan(str(write_ball(tmp_path, TRUE_PROPERTIES + FALSE_PROPERTY)))
    serial = run_campaign(plan, examples=6, seed=5, batch_size=2)
    on_dask = run_campaign(plan, examples=6, seed=5, batch_size=2, dask="local:2")
    assert report_json(on_dask) == report_json(serial)
    assert not serial.holds and not on_dask.failures


def flaky(unit: tuple[str, int]) -> int:
    """Fails the first time for batch 1 (a marker file counts attempts); always for batch 2."""
    marker, batch = Path(unit[0]), unit[1]
    if batch == 2:
        raise RuntimeError("unit 2 is broken")
    if batch == 1 and not marker.exists():
        marker.write_text("tried")
        raise OSError("worker lost its disk")
    return 10 * batch


def test_failures_are_retried_then_reported(tmp_path: Path) -> None:
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests/
    marker = str(tmp_path / "attempt")
    units: list[Any] = [(marker, 0), (marker, 1), (marker, 2)]
    results, failures = run_units_on_dask(units, "local:2", fn=flaky, retries=1)
    assert results == [0, 10, None]
    assert [(f.batch, "unit 2 is broken" in f.error) for f in failures] == [(2, True)]
    assert Path(marker).read_text() == "tried"  # batch 1 failed once and was retried


def test_a_failed_unit_makes_the_campaign_fail_and_is_in_the_report(tmp_path: Path) -> None:
    from hybrid_automata.verify import report_dict, report_text
    from hybrid_automata.verify.campaign import CampaignResult
    from hybrid_automata.verify.dask_backend import UnitFailure

    plan = load_plan(str(write_ball(tmp_path, TRUE_PROPERTIES)))
    ok = run_campaign(plan, examples=2, seed=0, batch_size=1)
    broken = CampaignResult(ok.spec_path, ok.seed, ok.examples, ok.verdicts,
                            failures=(UnitFailure(1, "KilledWorker: worker died 3 times"),))
    assert ok.holds and not broken.holds
    assert report_dict(broken)["failed_units"] == [{"batch": 1, "error": "KilledWorker: worker died 3 times"}]
    assert "failed_units" not in report_dict(ok)
    assert "FAILED  unit (batch 1)" in report_text(broken)


@pytest.mark.parametrize("bad", ["", "  ", "local:0", "local:x", "local:2:3"])
def test_bad_addresses_are_input_errors(bad: str) -> None:
    with pytest.raises(InvalidOptionError, match="--dask"):
        parse_dask_address(bad)


def test_addresses() -> None:
    assert parse_dask_address("local") == ("local", 2)
    assert parse_dask_address("local:3") == ("local", 3)
    assert parse_dask_address("tcp://10.0.0.1:8786") == ("tcp://10.0.0.1:8786", None)
    assert parse_dask_address("localhost:8786") == ("localhost:8786", None)
