"""Shared by the spec-loading tests: two example specs and helpers that load a spec text
from a temporary file and return its error lines without the file name."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any

import pytest

from hybrid_automata.errors import SpecError
from hybrid_automata.spec import LoadedSpec, load_spec

__all__ = ["BALL", "THREE", "errors", "load"]

BALL = """\
name: bouncing-ball
parameters: {g: 9.81, e: 0.8}
variables: [x, v]
labels: [bounce]
locations:
  fall:
    flow: {x: v, v: -g}
    invariant: x >= 0
edges:
  - {source: fall, target: fall, label: bounce, guard: "x <= 0 and v < 0", reset: {v: -e*v}}
initial: {location: fall, state: {x: 1.0, v: 0.0}}
simulation: {t_end: 10, rtol: 1.0e-10, atol: 1.0e-12}
"""

THREE = """\
name: three
variables: [x]
labels: [a]
locations:
  q0: {flow: {x: 1}, invariant: x <= 10}
  q1: {flow: {x: 1}}
  q3: {flow: {x: 1}}
edges:
  - {source: q0, target: q1, guard: x >= 1}
  - {source: q1, target: q3, guard: x >= 2}
  - {source: q3, target: q9, guard: x >= 3}
initial: {location: q0, state: {x: 0}}
"""


def load(tmp_path: Path, text: str, name: str = "x.yaml", **kw: Any) -> LoadedSpec:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return load_spec(path, **kw)


def errors(tmp_path: Path, text: str, **kw: Any) -> list[str]:
    with pytest.raises(SpecError) as info:
        load(tmp_path, text, **kw)
    prefix = f"{tmp_path / 'x.yaml'}:"
    assert all(line.startswith(prefix) for line in info.value.errors), info.value.errors
    return [line[len(prefix):] for line in info.value.errors]
