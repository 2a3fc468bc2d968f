"""Signal Temporal Logic formulas: syntax tree and parser.

Grammar (lowest precedence first; keywords are whole words)::

    formula  := disj ( ("implies" | "->") formula )?          # right-associative
    disj     := conj ( ("or" | "|" | "||") conj )*
    conj     := until ( ("and" | "&" | "&&") until )*
    until    := unary ( "until" interval? unary )?
    unary    := ("not" | "!") unary
              | ("always" | "eventually") interval? unary
              | primary
    primary  := "true" | "false" | "in" "(" NAME ("," NAME)* ")"
              | COMPARISON                                   # x >= 0, max(abs(a), b) <= 3
              | "(" formula ")"
    interval := "[" NUMBER ("," | ":") (NUMBER | "inf") "]"  # seconds, relative to now

A comparison is any text of the spec's expression language with a comparison operator at
its top level (``(x + 1) >= 0``, ``abs(v) < 6``); it stops at the next ``and``, ``or``,
``implies``, ``->``, ``until`` or unmatched ``)``. An operator without an interval is
unbounded (``[0, inf)``). ``in(q1, q2)`` holds while one of the named locations is active.

:func:`parse_stl` raises :class:`StlSyntaxError` carrying the 0-based ``offset`` of the
problem in the formula text, so the spec loader can point at ``file:line:column``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from dataclasses import dataclass

from ..errors import ExpressionError
from ..expressions import Condition, parse_condition

__all__ = [
    "Always",
    "Const",
    "Eventually",
    "Formula",
    "InLocation",
    "Not",
    "Predicate",
    "StlAnd",
    "StlOr",
    "StlSyntaxError",
    "Until",
    "formula_text",
    "parse_stl",
]


class StlSyntaxError(ExpressionError):
    """An STL formula does not parse; ``offset`` is the 0-based position in the formula."""

    def __init__(self, message: str, offset: int) -> None:
        super().__init__(message)
        self.offset = offset


@dataclass(frozen=True)
class Predicate:
    """A comparison of the expression language (a condition in negation normal form)."""

    condition: Condition
    text: str


@dataclass(frozen=True)
class InLocation:
    """True while one of ``locations`` is active (robustness +inf inside, -inf outside)."""

    locations: tuple[str, ...]


@dataclass(frozen=True)
class Const:
    value: bool


@dataclass(frozen=True)
class Not:
    child: Formula


@dataclass(frozen=True)
class StlAnd:
    children: tuple[Formula, ...]


@dataclass(frozen=True)
class StlOr:
    children: tuple[Formula, ...]


@dataclass(frozen=True)
class Always:
    """``always[lo, hi] child``: child holds at every instant of ``[t + lo, t + hi]``."""

    child: Formula
    lo: float = 0.0
    hi: float = math.inf


@dataclass(frozen=True)
class Eventually:
    """``eventually[lo, hi] child``: child holds at some instant of ``[t + lo, t + hi]``."""

    child: Formula
    lo: float = 0.0
    hi: float = math.inf


@dataclass(frozen=True)
class Until:
    """``left until[lo, hi] right``: right holds at some ``t'`` in ``[t + lo, t + hi]`` and
    left holds on ``[t, t']`` (both ends included)."""

    left: Formula
    right: Formula
    lo: float = 0.0
    hi: float = math.inf


Formula = Predicate | InLocation | Const | Not | StlAnd | StlOr | Always | Eventually | Until


def _interval_text(lo: float, hi: float) -> str:
    if lo == 0.0 and math.isinf(hi):
        return ""
    return f"[{lo:g}, {'inf' if math.isinf(hi) else format(hi, 'g')}]"


def formula_text(f: Formula) -> str:
    """A readable rendering that :func:`parse_stl` reads back."""
    if isinstance(f, Predicate):
        return f"({f.text})"
    if isinstance(f, InLocation):
        return f"in({', '.join(f.locations)})"
    if isinstance(f, Const):
        return "true" if f.value else "false"
    if isinstance(f, Not):
        return f"not {formula_text(f.child)}"
    if isinstance(f, StlAnd | StlOr):
        op = " and " if isinstance(f, StlAnd) else " or "
        return "(" + op.join(formula_text(c) for c in f.children) + ")"
    if isinstance(f, Always | Eventually):
        word = "always" if isinstance(f, Always) else "eventually"
        return f"{word}{_interval_text(f.lo, f.hi)} {formula_text(f.child)}"
    return f"({formula_text(f.left)} until{_interval_text(f.lo, f.hi)} {formula_text(f.right)})"


# -- tokens -------------------------------------------------------------------------------

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>->|&&|\|\||<=|>=|==|!=|\*\*|[-+*/%^<>()\[\],:&|!=]))"
)
_COMPARISONS = frozenset({"<=", ">=", "==", "!=", "<", ">"})
_STOP = frozenset({"and", "or", "implies", "until", "->", "&", "&&", "|", "||"})
_UNARY_WORDS = frozenset({"always", "eventually", "not"})


@dataclass(frozen=True)
class _Tok:
    kind: str  # num, name, op, end
    text: str
    pos: int
    end: int


def _tokenize(text: str) -> list[_Tok]:
    toks: list[_Tok] = []
    pos = 0
    while True:
        while pos < len(text) and text[pos].isspace():
            pos += 1
        if pos >= len(text):
            break
        m = _TOKEN.match(text, pos)
        if m is None or m.lastgroup is None:
            raise StlSyntaxError(f"unexpected character {text[pos]!r}", pos)
        start = m.start(m.lastgroup)
        toks.append(_Tok(m.lastgroup, m.group(m.lastgroup), start, m.end()))
        pos = m.end()
    toks.append(_Tok("end", "", len(text), len(text)))
    return toks


class _Parser:
    def __init__(self, text: str, known: Iterable[str] | None, locations: Iterable[str] | None,
                 where: str) -> None:
        self.text = text
        self.toks = _tokenize(text)
        self.i = 0
        self.known = None if known is None else set(known)
        self.locations = None if locations is None else list(locations)
        self.where = where

    # -- helpers --------------------------------------------------------------------------
    @property
    def tok(self) -> _Tok:
        return self.toks[self.i]

    def error(self, message: str, tok: _Tok | None = None) -> StlSyntaxError:
        t = tok or self.tok
        found = "end of formula" if t.kind == "end" else repr(t.text)
        return StlSyntaxError(f"{message} (found {found} at column {t.pos + 1} of the formula)", t.pos)

    def accept(self, *texts: str) -> _Tok | None:
        if self.tok.kind in ("op", "name") and self.tok.text in texts:
            tok = self.tok
            self.i += 1
            return tok
        return None

    def expect(self, text: str, what: str) -> _Tok:
        tok = self.accept(text)
        if tok is None:
            raise self.error(f"expected {what}")
        return tok

    # -- grammar --------------------------------------------------------------------------
    def parse(self) -> Formula:
        if self.tok.kind == "end":
            raise self.error("empty formula")
        f = self.formula()
        if self.tok.kind != "end":
            raise self.error("expected and, or, implies, until or the end of the formula")
        return f

    def formula(self) -> Formula:
        left = self.disj()
        if self.accept("implies", "->"):
            right = self.formula()
            return StlOr((Not(left), right))
        return left

    def disj(self) -> Formula:
        parts = [self.conj()]
        while self.accept("or", "|", "||"):
            parts.append(self.conj())
        return parts[0] if len(parts) == 1 else StlOr(tuple(parts))

    def conj(self) -> Formula:
        parts = [self.until()]
        while self.accept("and", "&", "&&"):
            parts.append(self.until())
        return parts[0] if len(parts) == 1 else StlAnd(tuple(parts))

    def until(self) -> Formula:
        left = self.unary()
        if self.accept("until"):
            lo, hi = self.interval()
            right = self.unary()
            return Until(left, right, lo, hi)
        return left

    def unary(self) -> Formula:
        if self.accept("not", "!"):
            return Not(self.unary())
        tok = self.accept("always", "eventually")
        if tok is not None:
            lo, hi = self.interval()
            child = self.unary()
            return Always(child, lo, hi) if tok.text == "always" else Eventually(child, lo, hi)
        return self.primary()

    def interval(self) -> tuple[float, float]:
        start = self.accept("[")
        if start is None:
            return 0.0, math.inf
        lo = self.number(allow_inf=False)
        if not self.accept(",", ":"):
            raise self.error("expected ',' between the interval's bounds")
        hi = self.number(allow_inf=True)
        self.expect("]", "']' closing the interval")
        if hi < lo:
            raise StlSyntaxError(f"empty interval [{lo:g}, {hi:g}]: the upper bound is below the lower "
                                 f"(at column {start.pos + 1} of the formula)", start.pos)
        return lo, hi

    def number(self, *, allow_inf: bool) -> float:
        sign = -1.0 if self.accept("-") else 1.0
        tok = self.tok
        if tok.kind == "num":
            self.i += 1
            value = sign * float(tok.text)
        elif allow_inf and tok.kind == "name" and tok.text == "inf" and sign > 0:
            self.i += 1
            return math.inf
        else:
            raise self.error("expected a number (seconds)" + (" or inf" if allow_inf else ""))
        if value < 0:
            raise StlSyntaxError(f"interval bounds must be >= 0, got {value:g} "
                                 f"(at column {tok.pos + 1} of the formula)", tok.pos)
        return value

    def primary(self) -> Formula:
        tok = self.tok
        if tok.kind == "name" and tok.text in ("true", "false") and self._ends_operand(self.i + 1):
            self.i += 1
            return Const(tok.text == "true")
        if tok.kind == "name" and tok.text == "in" and self.toks[self.i + 1].text == "(":
            return self.in_location()
        end, comparison = self._chunk()
        if comparison:
            return self.predicate(end)
        if self.accept("("):
            inner = self.formula()
            self.expect(")", "')'")
            return inner
        if tok.kind == "end" or (tok.kind == "op" and tok.text in (")", "]")) or tok.text in _STOP:
            raise self.error("expected a comparison, in(...), true, false, not, always, eventually or '('")
        raise self.error(f"expected a comparison such as 'x >= 0' here, not the bare expression "
                         f"{self.text[tok.pos:self.toks[end - 1].end]!r}")

    def _ends_operand(self, k: int) -> bool:
        t = self.toks[k]
        return t.kind == "end" or t.text in _STOP or t.text == ")"

    def _chunk(self) -> tuple[int, bool]:
        """Token index just past the comparison starting here, and whether it is one."""
        depth = 0
        k = self.i
        comparison = False
        while True:
            t = self.toks[k]
            if t.kind == "end":
                break
            if t.kind == "op" and t.text in "([":
                depth += 1
            elif t.kind == "op" and t.text in ")]":
                if depth == 0:
                    break
                depth -= 1
            elif depth == 0 and t.text in _STOP:
                break
            elif depth == 0 and t.kind == "op" and t.text in _COMPARISONS:
                comparison = True
            elif depth == 0 and t.kind == "name" and t.text in _UNARY_WORDS and k > self.i:
                break
            k += 1
        return k, comparison

    def predicate(self, end: int) -> Formula:
        first, last = self.toks[self.i], self.toks[end - 1]
        chunk = self.text[first.pos:last.end]
        for t in self.toks[self.i:end]:
            if t.kind == "op" and t.text in ("!", "&", "|", "->", ":"):
                raise self.error(f"{t.text!r} is not allowed inside the comparison {chunk!r}", t)
        try:
            cond = parse_condition(chunk, self.known, "")
        except ExpressionError as exc:
            raise StlSyntaxError(f"in the comparison {chunk!r} (column {first.pos + 1} of the formula): "
                                 f"{exc}", first.pos) from None
        self.i = end
        return Predicate(cond, chunk)

    def in_location(self) -> Formula:
        self.i += 2  # in (
        names: list[str] = []
        while True:
            tok = self.tok
            if tok.kind != "name":
                raise self.error("expected a location name in in(...)")
            if self.locations is not None and tok.text not in self.locations:
                raise StlSyntaxError(
                    f"unknown location {tok.text!r} in in(...) (column {tok.pos + 1} of the formula); "
                    f"known locations: {', '.join(self.locations)}", tok.pos)
            names.append(tok.text)
            self.i += 1
            if self.accept(")"):
                return InLocation(tuple(names))
            self.expect(",", "',' or ')' in in(...)")


def parse_stl(
    text: str,
    known: Iterable[str] | None = None,
    locations: Iterable[str] | None = None,
    where: str = "",
) -> Formula:
    """Parse an STL formula. ``known`` (names the comparisons may use) and ``locations``
    (names ``in(...)`` may use) are checked when given. Raises :class:`StlSyntaxError`."""
    if not isinstance(text, str):
        raise StlSyntaxError(f"an STL formula must be a string, got {text!r}", 0)
    return _Parser(text, known, locations, where).parse()
