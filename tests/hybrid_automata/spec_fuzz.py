"""Hypothesis strategies for random spec files, valid and broken, and the check that the
``hybrid`` command survives them (used by ``test_fuzz_specs.py`` and by
``benchmarks/fuzz_specs.py`` for long campaigns).

A *valid* spec has 1-3 variables, 0-3 parameters, 1-3 locations with random flows and
invariants, 0-4 edges with random guards and resets, and a short ``t_end``; expressions are
drawn from the whole expression language (so divisions by zero, overflows and complex values
happen at run time). A *broken* spec is a valid one with one mutation: a key deleted, a
value of the wrong type, random expression text, a bad reference, or corrupted YAML text
(random characters inserted, truncation, deep nesting, aliases, control characters).

:func:`check_cli` runs ``hybrid validate`` and ``hybrid simulate`` in-process through
:func:`hybrid_automata.cli.main` and asserts the contract: exit code 0, 1 or 2; no traceback;
a run that starts ends with a typed termination cause in its JSON; and invalid input leaves
no output file.
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path
from typing import Any

import yaml
from hypothesis import strategies as st

from hybrid_automata import cli
from hybrid_automata.expressions import FUNCTIONS
from hybrid_automata.trajectory import CAUSES

__all__ = ["CliOutcome", "broken_spec_text", "check_cli", "spec_documents", "spec_text", "valid_spec_text"]

VARIABLES = ["x", "v", "y"]
PARAMETERS = ["a", "b", "k"]
LOCATIONS = ["q0", "q1", "q2"]

_NUMBERS = st.one_of(
    st.sampled_from([0, 1, 2, 0.5, -1, 1e-12, 1e12, 1e300]),
    st.floats(-100, 100, allow_nan=False, allow_infinity=False).map(lambda f: round(f, 3)),
)


def expressions(names: list[str], max_leaves: int = 8) -> st.SearchStrategy[str]:
    """Arithmetic expressions over ``names``, ``t``, ``pi`` and numbers (any function)."""
    leaves = st.one_of(st.sampled_from([*names, "t", "pi"]), _NUMBERS.map(repr))

    def extend(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        binary = st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "**"]), inner).map(
            lambda p: f"({p[0]} {p[1]} {p[2]})"
        )
        unary = inner.map(lambda e: f"-{e}")
        calls = st.sampled_from(sorted(FUNCTIONS)).flatmap(
            lambda f: st.lists(inner, min_size=FUNCTIONS[f][1][0], max_size=FUNCTIONS[f][1][0]).map(
                lambda args, f=f: f"{f}({', '.join(args)})"
            )
        )
        return st.one_of(binary, unary, calls)

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def conditions(names: list[str]) -> st.SearchStrategy[str | bool]:
    """Conditions: comparisons of expressions, combined with and/or/not, or true/false."""
    compare = st.tuples(expressions(names, 4), st.sampled_from(["<", "<=", ">", ">=", "==", "!="]),
                        expressions(names, 4)).map(lambda p: f"{p[0]} {p[1]} {p[2]}")
    combined = st.recursive(
        compare,
        lambda inner: st.one_of(
            st.tuples(inner, st.sampled_from(["and", "or"]), inner).map(
                lambda p: f"({p[0]}) {p[1]} ({p[2]})"
            ),
            inner.map(lambda c: f"not ({c})"),
        ),
        max_leaves=3,
    )
    return st.one_of(st.booleans(), combined)


@st.composite
def spec_documents(draw: st.DrawFn) -> dict[str, Any]:
    """A structurally valid spec as plain data (its expressions may fail at run time)."""
    variables = draw(st.lists(st.sampled_from(VARIABLES), min_size=1, max_size=3, unique=True))
    params = draw(st.dictionaries(st.sampled_from(PARAMETERS), _NUMBERS, max_size=3))
    names = [*variables, *params]
    locations = draw(st.lists(st.sampled_from(LOCATIONS), min_size=1, max_size=3, unique=True))
    doc: dict[str, Any] = {"name": "fuzz"}
    if params:
        doc["parameters"] = {k: float(v) for k, v in params.items()}
    doc["variables"] = variables
    doc["locations"] = {
        loc: {
            "flow": {v: draw(expressions(names, 6)) for v in variables},
            **({"invariant": draw(conditions(names))} if draw(st.booleans()) else {}),
        }
        for loc in locations
    }
    edges = []
    for _ in range(draw(st.integers(0, 4))):
        edge: dict[str, Any] = {
            "source": draw(st.sampled_from(locations)),
            "target": draw(st.sampled_from(locations)),
            "guard": draw(conditions(names)),
        }
        resets = draw(st.lists(st.sampled_from(variables), max_size=len(variables), unique=True))
        if resets:
            edge["reset"] = {v: draw(expressions(names, 4)) for v in resets}
        edges.append(edge)
    if edges:
        doc["edges"] = edges
    doc["initial"] = {
        "location": draw(st.sampled_from(locations)),
        "state": {v: float(draw(st.floats(-10, 10, allow_nan=False))) for v in variables},
    }
    doc["simulation"] = {
        "t_end": draw(st.sampled_from([0.0, 0.05, 0.3])),
        "method": draw(st.sampled_from(["RK45", "RK23", "Euler", "LSODA"])),
        "max_jumps": draw(st.sampled_from([1, 20, 200])),
        "euler_dt": 0.01,
    }
    return doc


def spec_text(doc: Any) -> str:
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)


valid_spec_text = spec_documents().map(spec_text)

_JUNK = st.sampled_from(
    [None, [], {}, "", 0, -1, 1.5, True, "x", "q9", [1, 2], {"a": 1}, "1/0", "x +", "__import__('os')",
     "ｘ", "a" * 300, float("inf"), "log(-1)", "9" * 400, "-" * 300 + "x"]
)


def _paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, (*prefix, i))
    return out


def _replace(data: Any, path: tuple[Any, ...], value: Any, delete: bool = False) -> Any:
    if not path:
        return value
    head, rest = path[0], path[1:]
    copy = dict(data) if isinstance(data, dict) else list(data)
    if delete and not rest:
        del copy[head]
        return copy
    copy[head] = _replace(copy[head], rest, value, delete)
    return copy


@st.composite
def broken_spec_text(draw: st.DrawFn) -> str:
    """A valid spec with one structural, type, expression or YAML-syntax mutation."""
    doc = draw(spec_documents())
    kind = draw(st.sampled_from(["delete", "retype", "expression", "yaml"]))
    paths = _paths(doc)[1:]
    path = draw(st.sampled_from(paths))
    if kind == "delete":
        return spec_text(_replace(doc, path, None, delete=True))
    if kind == "retype":
        return spec_text(_replace(doc, path, draw(_JUNK)))
    if kind == "expression":
        junk = draw(st.text(alphabet="xvabt0123456789.+-*/()<>=!, eilnopgrqs_", max_size=40))
        return spec_text(_replace(doc, path, junk))
    text = spec_text(doc)
    corruption = draw(st.sampled_from(["insert", "truncate", "nest", "alias", "control"]))
    at = draw(st.integers(0, max(len(text) - 1, 0)))
    if corruption == "insert":
        junk = draw(st.text(alphabet=":-[]{}&*!|>'\"#%@`\t\n ,?", min_size=1, max_size=5))
        return text[:at] + junk + text[at:]
    if corruption == "truncate":
        return text[:at]
    if corruption == "nest":
        depth = draw(st.sampled_from([50, 150, 2000]))
        return text + "extra: " + "[" * depth + "]" * depth + "\n"
    if corruption == "alias":
        return "anchors: &r [*r]\n" + text if draw(st.booleans()) else text + "bomb: &b [*b]\n"
    return text[:at] + draw(st.sampled_from(["\x00", "\x01", "\x1b", "\ufffe"])) + text[at:]


class CliOutcome:
    """Exit code and captured streams of one in-process ``hybrid`` run."""

    def __init__(self, code: int, out: str, err: str) -> None:
        self.code, self.out, self.err = code, out, err


def run_cli(argv: list[str]) -> CliOutcome:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return CliOutcome(code, out.getvalue(), err.getvalue())


def check_cli(text: str, directory: Path) -> tuple[int, int]:
    """Validate and simulate ``text`` (written to ``directory``); assert the contract of the
    ``hybrid`` command. Returns the two exit codes ``(validate, simulate)``."""
    spec = directory / "spec.yaml"
    spec.write_text(text, encoding="utf-8", errors="surrogatepass")
    outputs = [directory / "run.json", directory / "run.csv"]
    for p in outputs:
        p.unlink(missing_ok=True)
    checked = run_cli(["validate", str(spec)])
    assert checked.code in (0, 2), checked.err
    assert "Traceback" not in checked.err
    run = run_cli(["simulate", str(spec), "--json", str(outputs[0]), "--csv", str(outputs[1])])
    assert run.code in (0, 1, 2), run.err
    assert "Traceback" not in run.err
    if run.code == 2:
        assert not any(p.exists() for p in outputs), "invalid input left an output file"
        assert run.err.strip(), "exit 2 without a message"
    else:
        assert checked.code == 0, f"validate rejected what simulate ran:\n{checked.err}"
        record = json.loads(outputs[0].read_text())
        assert record["termination"]["cause"] in CAUSES
        assert outputs[1].read_text().startswith("t,j,location")
    assert sorted(p.name for p in directory.iterdir() if p.name.startswith(".")) == [], "temporary file left"
    return checked.code, run.code
