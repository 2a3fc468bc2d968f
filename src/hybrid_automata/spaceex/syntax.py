"""SpaceEx expression syntax -> the project's expression language.

SpaceEx writes ``&`` (or ``&&``) for conjunction, ``|`` for disjunction (cfg files), ``^`` for
powers, ``x'`` for derivatives, ``:=`` for assignments and ``true``/``false``. Names may
contain dots (``osc.y``, a local variable of an instance): :func:`translate` maps each name
through a renaming function. Constructs the language cannot express raise
:class:`UnsupportedError` naming them: differential inclusions (``x' <= 1``),
non-deterministic resets (``x' >= 0``, intervals), and ``loc()`` outside cfg conditions.
"""

from __future__ import annotations

import re
from collections.abc import Callable

__all__ = [
    "UnsupportedError",
    "parse_assignment",
    "parse_flow",
    "split_conjuncts",
    "translate",
    "translate_condition",
]

_TOKEN = re.compile(
    r"\s*(?:(?P<num>\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_.]*)"
    r"|(?P<op>:=|==|<=|>=|&&|\|\||!=|[-+*/^()<>&|,'!=\[\]]))"
)


class UnsupportedError(ValueError):
    """A SpaceEx construct the expression language cannot express."""


def tokens(text: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    pos = 0
    text = text.strip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            if text[pos:].strip() == "":
                break
            raise UnsupportedError(f"cannot read {text[pos : pos + 20]!r} in {text!r}")
        kind = m.lastgroup or ""
        out.append((kind, m.group(kind)))
        pos = m.end()
    return out


def split_conjuncts(text: str) -> list[str]:
    """Top-level ``&``/``&&`` conjuncts of ``text`` (outside parentheses)."""
    parts: list[str] = []
    depth = 0
    current: list[str] = []
    i = 0
    while i < len(text):
        ch = text[i]
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "&" and depth == 0:
            parts.append("".join(current))
            current = []
            i += 2 if text[i : i + 2] == "&&" else 1
            continue
        current.append(ch)
        i += 1
    parts.append("".join(current))
    return [p.strip() for p in parts if p.strip()]


def translate(text: str, rename: Callable[[str], str]) -> str:
    """``text`` in the expression language (``and``/``or``/``**``), names renamed."""
    out: list[str] = []
    for kind, tok in tokens(text):
        if kind == "name":
            low = tok.lower()
            if low in ("true", "false"):
                out.append(low)
            elif tok == "loc":
                raise UnsupportedError("loc(...) is only supported in cfg conditions")
            else:
                out.append(rename(tok))
        elif tok in ("&", "&&"):
            out.append(" and ")
        elif tok in ("|", "||"):
            out.append(" or ")
        elif tok == "!":
            out.append(" not ")
        elif tok == "^":
            out.append("**")
        elif tok == "'":
            raise UnsupportedError(f"a derivative (') outside a flow or reset in {text!r}")
        elif tok in ("[", "]"):
            raise UnsupportedError(f"intervals ([a, b]) in {text!r}")
        elif tok == ":=":
            raise UnsupportedError(f"an assignment (:=) in {text!r}")
        else:
            out.append(f" {tok} " if tok in ("==", "<=", ">=", "<", ">", "!=") else tok)
    return re.sub(r"\s+", " ", "".join(out)).strip()


def translate_condition(text: str, rename: Callable[[str], str]) -> str:
    """A SpaceEx condition as text of the expression language: ``true`` when empty, ``false``
    when a conjunct is ``false``; ``true`` conjuncts are dropped."""
    parts = [translate(c, rename) for c in split_conjuncts(text)]
    if "false" in parts:
        return "false"
    parts = [p for p in parts if p != "true"]
    if not parts:
        return "true"
    return parts[0] if len(parts) == 1 else " and ".join(f"({p})" if " or " in p else p for p in parts)


_DERIV = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_.]*)\s*'\s*(==|<=|>=|<|>|=)\s*(.*)$", re.S)


def parse_flow(text: str, rename: Callable[[str], str]) -> dict[str, str] | None:
    """``{variable: derivative}`` from a SpaceEx flow (``None`` for ``false``: urgent)."""
    conj = split_conjuncts(text)
    if any(c.lower() == "false" for c in conj):
        return None
    flow: dict[str, str] = {}
    for c in conj:
        if c.lower() == "true":
            continue
        m = _DERIV.match(c)
        if m is None:
            raise UnsupportedError(f"flow constraint {c!r} is not of the form x' == expression")
        var, op, rhs = m.groups()
        if op != "==":
            raise UnsupportedError(
                f"flow constraint {c!r} is a differential inclusion (x' {op} ...), not an equation"
            )
        if "'" in rhs:
            raise UnsupportedError(f"flow constraint {c!r} relates two derivatives")
        name = rename(var)
        if name in flow:
            raise UnsupportedError(f"the flow of {var!r} is given twice")
        flow[name] = translate(rhs, rename)
    return flow


_ASSIGN = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_.]*)\s*('\s*==|:=|'\s*:=)\s*(.*)$", re.S)


def parse_assignment(text: str, rename: Callable[[str], str]) -> dict[str, str]:
    """``{variable: new value}`` from ``x := e`` or ``x' == e`` conjuncts (``x' == x``: kept)."""
    reset: dict[str, str] = {}
    for c in split_conjuncts(text):
        if c.lower() == "true":
            continue
        m = _ASSIGN.match(c)
        if m is None:
            raise UnsupportedError(
                f"assignment {c!r} is not of the form x := expression or x' == expression "
                "(non-deterministic resets are not supported)"
            )
        var, _, rhs = m.groups()
        if "'" in rhs or "[" in rhs:
            raise UnsupportedError(f"assignment {c!r} is non-deterministic")
        name = rename(var)
        if name in reset:
            raise UnsupportedError(f"{var!r} is assigned twice")
        value = translate(rhs, rename)
        if value != name:  # x' == x keeps x: no assignment needed
            reset[name] = value
    return reset
