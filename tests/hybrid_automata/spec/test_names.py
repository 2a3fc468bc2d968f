"""The names a spec declares: duplicate, reserved, invalid and clashing names, each with its
file:line:column and message."""

from __future__ import annotations

from pathlib import Path

from spec_loading import BALL, errors


def test_names_duplicate_reserved_invalid_and_clashing(tmp_path: Path) -> None:
    text = BALL.replace("variables: [x, v]", "variables: [x, v, x, pi, 2a, e]").replace(
        "state: {x: 1.0, v: 0.0}", "state: {x: 1.0, v: 0.0, pi: 0, 2a: 0, e: 0}")
    out = errors(tmp_path, text)
    assert out[:4] == [
        "3:19: variables[2]: duplicate variable 'x'",
        "3:22: variables[3]: variable 'pi' is reserved (reserved names: abs, acos, asin, atan, atan2, cos, "
        "cosh, exp, log, max, min, pi, sign, sin, sinh, sqrt, t, tan, tanh)",
        "3:26: variables[4]: variable '2a' is not a valid name (letters, digits and '_', not starting with "
        "a digit or '_')",
        "3:30: variables[5]: variable 'e' is already a parameter",
    ]
