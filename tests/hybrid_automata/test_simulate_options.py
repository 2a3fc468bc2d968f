"""Simulation options: validation, overrides, progress, step sizes and record modes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybrid_automata.errors import InvalidOptionError
from hybrid_automata.simulate import SimulationOptions, simulate

from .examples import bouncing_ball, water_tanks
from .small_automata import L, one_var


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"t_end": -1.0}, "t_end must be finite and >= t0=0"),
        ({"t_end": math.inf}, "t_end must be finite"),
        (
            {"method": "Heun"},
            "unknown method 'Heun'; known methods: RK45, RK23, DOP853, Radau, BDF, LSODA, Euler",
        ),
        ({"rtol": 0.0}, "rtol must be a positive number, got 0.0"),
        ({"max_step": -1.0}, "max_step must be positive, got -1.0"),
        ({"zeno_jumps": 0}, "zeno_jumps must be a positive integer, got 0"),
        ({"max_jumps": 2.5}, "max_jumps must be a positive integer, got 2.5"),
    ],
)
def test_invalid_options(kw: dict[str, object], match: str) -> None:
    with pytest.raises(InvalidOptionError) as info:
        SimulationOptions(**kw)  # type: ignore[arg-type]
    assert match in str(info.value)


def test_overrides_and_options_dict() -> None:
    opt = SimulationOptions(t_end=2.0)
    tr = simulate(one_var("d", (L("a", {"x": "-x"}),), (), x0=1.0), opt, rtol=1e-9, max_step=math.inf)
    assert tr.options["t_end"] == 2.0 and tr.options["rtol"] == 1e-9 and tr.options["max_step"] == "inf"


def test_progress_callback() -> None:
    seen: list[float] = []
    simulate(water_tanks(), t_end=4.0, progress=seen.append)
    assert seen and seen == sorted(seen) and seen[-1] == 4.0


def test_location_max_step_is_honoured() -> None:
    m = one_var("ms", (L("a", {"x": "1"}, max_step=0.01),), ())
    tr = simulate(m, t_end=1.0)
    assert np.max(np.diff(tr.segments[0].ts)) <= 0.01 + 1e-15


def test_default_max_step_is_a_hundredth_of_the_span() -> None:
    m = one_var("ms", (L("a", {"x": "1"}),), ())
    tr = simulate(m, t_end=3.0, t0=1.0)
    assert np.max(np.diff(tr.segments[0].ts)) <= 0.02 + 1e-15
    assert len(tr.segments[0].ts) >= 101


def test_settings_that_cannot_finish_are_rejected() -> None:
    with pytest.raises(InvalidOptionError, match="implies 1e\\+300 steps"):
        SimulationOptions(t_end=1e300, max_step=1.0)
    with pytest.raises(InvalidOptionError, match="euler_dt"):
        SimulationOptions(t_end=1e12, method="Euler", euler_dt=1e-3)
    with pytest.raises(InvalidOptionError, match="record"):
        SimulationOptions(record="all")


@pytest.mark.parametrize("record", ["dense", "samples", "jumps"])
def test_record_modes_keep_what_is_asked(record: str) -> None:
    tr = simulate(bouncing_ball(), t_end=3.0, rtol=1e-10, atol=1e-12, record=record)
    dense = simulate(bouncing_ball(), t_end=3.0, rtol=1e-10, atol=1e-12)
    assert [jp.t for jp in tr.jumps] == pytest.approx([jp.t for jp in dense.jumps], abs=1e-9)
    if record == "dense":
        assert all(seg.dense is not None for seg in tr.segments if len(seg.ts) > 1)
    else:
        assert all(seg.dense is None for seg in tr.segments)
    if record == "jumps":
        assert all(len(seg.ts) <= 2 for seg in tr.segments)
