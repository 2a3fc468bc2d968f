"""Property-based fuzzing of ``hybrid validate`` / ``hybrid simulate`` (issue 15).

200 random specs per CI run (valid and broken, derandomized by the ``ci`` profile); every
one must give exit code 0/1/2, no traceback, a typed termination for runs and no output file
for invalid input (:func:`spec_fuzz.check_cli`). Long campaigns:
``python benchmarks/fuzz_specs.py --examples 10000``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings

from .spec_fuzz import broken_spec_text, check_cli, spec_text, valid_spec_text

FUZZ = settings(max_examples=100, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@FUZZ
@given(valid_spec_text)
def test_valid_specs_run_to_a_typed_termination(text: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        check_cli(text, Path(tmp))


@FUZZ
@given(broken_spec_text())
def test_broken_specs_are_rejected_cleanly(text: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        check_cli(text, Path(tmp))


def test_the_check_accepts_a_good_run_and_catches_a_bad_one(tmp_path: Path) -> None:
    """``check_cli`` itself tells a run (0, 0) from invalid input (2, 2)."""
    doc = {
        "name": "fuzz", "variables": ["x"], "locations": {"q0": {"flow": {"x": "1"}}},
        "initial": {"location": "q0", "state": {"x": 0.0}}, "simulation": {"t_end": 0.1},
    }
    assert check_cli(spec_text(doc), tmp_path) == (0, 0)
    assert check_cli("name: [unclosed\n", tmp_path) == (2, 2)
