"""Fixtures of the verification tests: a fast bouncing-ball spec with a verify section."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/hybrid_automata/examples.py

G = 9.81
#: Drop heights above this give a first impact speed sqrt(2 g x0) above 6 m/s.
X_CRITICAL = 36.0 / (2.0 * G)

BALL = """\
name: bouncing-ball
parameters: {{g: 9.81, e: 0.8}}
variables: [x, v]
labels: [bounce]
locations:
  fall:
    flow: {{x: v, v: -g}}
    invariant: x >= 0
edges:
  - {{source: fall, target: fall, label: bounce, guard: "x <= 0 and v < 0", reset: {{v: -e*v}}}}
initial: {{location: fall, state: {{x: 1.0, v: 0.0}}}}
simulation: {{t_end: 2, rtol: 1.0e-9, atol: 1.0e-11}}
verify:
  examples: {examples}
  seed: 3
  vary:
    parameters: {{e: [0.5, 0.95]}}
    initial: {{x: [0.5, 3.0]}}
  constants: {{E0: "0.5*v**2 + g*x"}}
  properties:
{properties}
"""

TRUE_PROPERTIES = """\
    - {name: energy never grows, always: "0.5*v**2 + g*x <= E0 + 1e-6"}
    - {name: invariants, invariants: true}
    - {name: ends well, termination: [zeno, t_end]}
"""
FALSE_PROPERTY = """\
    - {name: impact speed below 6, always: "v >= -6"}
"""


def write_ball(tmp_path: Path, properties: str, examples: int = 10, name: str = "ball.yaml") -> Path:
    path = tmp_path / name
    path.write_text(BALL.format(examples=examples, properties=properties.rstrip("\n")))
    return path


@pytest.fixture
def true_spec(tmp_path: Path) -> Path:
    return write_ball(tmp_path, TRUE_PROPERTIES)


@pytest.fixture
def mixed_spec(tmp_path: Path) -> Path:
    return write_ball(tmp_path, TRUE_PROPERTIES + FALSE_PROPERTY)


__all__ = ["FALSE_PROPERTY", "TRUE_PROPERTIES", "X_CRITICAL", "G", "math", "write_ball"]
