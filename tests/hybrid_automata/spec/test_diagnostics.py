"""Error reporting: a value from --set is located in the spec and attributed to the override."""

from __future__ import annotations

from pathlib import Path

from spec_loading import BALL, errors


def test_bad_override_value_is_located_and_attributed(tmp_path: Path) -> None:
    assert errors(tmp_path, BALL, overrides={"e": "abc"}) == [
        "2:26: parameters.e: expected a number, got 'abc' (value from --set e=abc)"]
