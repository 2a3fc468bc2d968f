"""SpaceEx configuration files (``.cfg``): ``key = value`` lines, ``#`` comments.

Used keys: ``system`` (the component to analyse), ``initially`` (initial set: a conjunction
of bounds ``a <= x <= b``, ``x == v``, ``x >= a`` ... and ``loc(instance) == location``),
``forbidden`` (a condition, may use ``loc(...)`` and ``|``), ``time-horizon`` (-> ``t_end``),
``rel-err`` / ``abs-err`` (-> ``rtol`` / ``atol``). Reachability settings (``scenario``,
``directions``, ``sampling-time``, ``iter-max``, ``flowpipe-tolerance``, ...) have no meaning
for a simulation and are kept only as a note.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from ..errors import HybridAutomatonError
from ..expressions import parse_expression
from .syntax import UnsupportedError, split_conjuncts, tokens
from .xml_reader import SpaceExError

__all__ = ["Bound", "Cfg", "InitialConditions", "parse_initially", "read_cfg"]

#: cfg keys that only steer SpaceEx's reachability algorithms.
REACHABILITY_KEYS = frozenset(
    {
        "scenario",
        "directions",
        "set-aggregation",
        "sampling-time",
        "iter-max",
        "output-variables",
        "output-format",
        "flowpipe-tolerance",
        "flowpipe-tolerance-rel",
        "clustering",
        "verbosity",
        "output-error",
        "output-file",
    }
)


@dataclass
class Cfg:
    filename: str
    values: dict[str, str] = field(default_factory=dict)
    lines: dict[str, int] = field(default_factory=dict)

    def error(self, key: str, message: str) -> SpaceExError:
        return SpaceExError(self.filename, self.lines.get(key), f"{key}: {message}")

    def number(self, key: str) -> float | None:
        if key not in self.values:
            return None
        try:
            value = float(self.values[key])
        except ValueError:
            raise self.error(key, f"expected a number, got {self.values[key]!r}") from None
        if not math.isfinite(value):
            raise self.error(key, f"expected a finite number, got {self.values[key]!r}")
        return value


def read_cfg(filename: str) -> Cfg:
    try:
        with open(filename, encoding="utf-8", errors="replace") as fh:
            text = fh.read(1_000_000)
    except OSError as exc:
        raise SpaceExError(filename, None, f"cannot read cfg: {exc.strerror or exc}") from None
    return parse_cfg(text, filename)


def parse_cfg(text: str, filename: str = "<cfg>") -> Cfg:
    cfg = Cfg(filename)
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if "=" not in line:
            raise SpaceExError(filename, n, f"expected 'key = value', got {raw.strip()!r}")
        key, value = (s.strip() for s in line.split("=", 1))
        if len(value) >= 2 and value[0] == value[-1] and value[0] in "\"'":
            value = value[1:-1]
        cfg.values[key] = value
        cfg.lines[key] = n
    return cfg


@dataclass
class Bound:
    low: float = -math.inf
    high: float = math.inf


@dataclass
class InitialConditions:
    """The ``initially`` set: bounds per (SpaceEx) name and ``loc(instance) == location``."""

    bounds: dict[str, Bound] = field(default_factory=dict)
    locations: dict[str, str] = field(default_factory=dict)


_LOC = re.compile(r"^\s*loc\(\s*([A-Za-z0-9_.]*)\s*\)\s*==\s*([A-Za-z0-9_.]+)\s*$")


def _value(text: str) -> float:
    """A constant (number or expression of numbers), through the safe expression language."""
    try:
        expr = parse_expression(text.replace("^", "**"), known=[])
        value = float(expr.sym.evalf())
    except (HybridAutomatonError, TypeError, ValueError):
        raise UnsupportedError(f"{text!r} is not a number") from None
    return value


def parse_initially(text: str) -> InitialConditions:
    """Parse a conjunction of bounds and location constraints (no disjunctions)."""
    out = InitialConditions()
    if "|" in text:
        raise UnsupportedError("disjunctions (|) in 'initially' are not supported: give one box")
    for conj in split_conjuncts(text):
        m = _LOC.match(conj)
        if m is not None:
            out.locations[m.group(1)] = m.group(2)
            continue
        parts = re.split(r"(<=|>=|==|<|>)", conj)
        if len(parts) not in (3, 5):
            raise UnsupportedError(f"initial constraint {conj!r} is not a bound on one variable")
        terms = [p.strip() for p in parts[0::2]]
        ops = parts[1::2]
        names = [
            i
            for i, term in enumerate(terms)
            if tokens(term) and tokens(term)[0][0] == "name" and len(tokens(term)) == 1
        ]
        if len(names) != 1:
            raise UnsupportedError(f"initial constraint {conj!r} must bound exactly one variable by numbers")
        i = names[0]
        var = terms[i]
        bound = out.bounds.setdefault(var, Bound())
        for k, op in enumerate(ops):
            left, right = terms[k], terms[k + 1]
            if op == "==":
                v = _value(right if k + 1 != i else left)
                bound.low, bound.high = max(bound.low, v), min(bound.high, v)
                continue
            upper = (op in ("<=", "<")) == (k == i)  # var <= c  or  c >= var
            v = _value(right if k == i else left)
            if upper:
                bound.high = min(bound.high, v)
            else:
                bound.low = max(bound.low, v)
    return out
