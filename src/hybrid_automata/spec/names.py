"""Checks of the names a spec declares (parameters, variables, inputs, signals, labels,
locations, algebraic variables): valid identifiers in Unicode normal form, not reserved, and
no duplicates, clashes or NFKC look-alikes; each problem reported at its path."""

from __future__ import annotations

import unicodedata

from ..errors import known_list
from ..expressions import RESERVED
from .diagnostics import ErrorCollector
from .yaml_source import Path

__all__ = ["declare_names", "name_problem"]


def name_problem(name: str) -> str | None:
    """Why ``name`` cannot be declared (not an identifier, not NFKC-normal, reserved), or ``None``."""
    if not name.isidentifier() or name.startswith("_"):
        return (
            f"{name!r} is not a valid name (letters, digits and '_', not starting with a digit or '_')"
        )
    normal = unicodedata.normalize("NFKC", name)
    if normal != name:
        # Python reads identifiers in NFKC form: 'ｘ' in an expression *is* 'x'.
        return (f"{name!r} is not in Unicode normal form: expressions read it as {normal!r} "
                f"(NFKC); write {normal!r}")
    if name in RESERVED:
        return f"{name!r} is reserved (reserved names: {known_list(RESERVED)})"
    return None


def declare_names(
    errors: ErrorCollector, kind: str, names: list[str], path: Path, owner: dict[str, str], by_index: bool
) -> None:
    """Declare ``names`` of ``kind`` (e.g. ``"variable"``) found at ``path``; ``owner`` maps the
    names declared so far to their kind and is extended. ``by_index``: the names are list items
    (reported at ``path[i]``), else mapping keys (reported at the key)."""
    seen: set[str] = set()
    for i, name in enumerate(names):
        p: Path = (*path, i) if by_index else (*path, name)
        problem = name_problem(name)
        normal = unicodedata.normalize("NFKC", name)
        twin = next((n for n in [*seen, *owner]
                     if n != name and unicodedata.normalize("NFKC", n) == normal), None)
        if twin is not None:
            what = kind if twin in seen else owner[twin]
            errors.add(p, f"{kind} {name!r} looks like the {what} {twin!r}: expressions read both "
                          f"as {normal!r} (Unicode NFKC); rename one", key=not by_index)
        elif problem is not None:
            errors.add(p, f"{kind} {problem}", key=not by_index)
        elif name in seen:
            errors.add(p, f"duplicate {kind} {name!r}", key=not by_index)
        elif name in owner:
            errors.add(p, f"{kind} {name!r} is already a {owner[name]}", key=not by_index)
        seen.add(name)
        owner.setdefault(name, kind)
