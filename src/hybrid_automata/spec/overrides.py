"""``--set NAME=VALUE``: overriding values of a spec document before it is validated.

``NAME`` is looked up in this order:

1. a parameter (``--set e=0.7`` sets ``parameters.e``);
2. a variable's initial value (``--set x=2`` sets ``initial.state.x``);
3. a dotted path into the document (``--set simulation.t_end=5``, ``--set edges[0].guard="x <= 1"``,
   ``--set robot.initial.q2=0.3``): list indices must exist; missing mapping keys are created
   (the schema, or the plug-in, then decides whether they are allowed, and reports them at the
   enclosing element with ``(value from --set NAME=VALUE)``).

``VALUE`` is read as a YAML scalar or flow collection: ``0.7`` is a number, ``RK23`` text,
``true`` a boolean, ``{x: 1, v: 0}`` a mapping. Unknown names raise
:class:`~hybrid_automata.errors.SpecError` listing the valid ones.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from ..errors import SpecError, known_list
from .yaml_source import Path, format_path, parse_scalar, plain

__all__ = ["apply_overrides", "parse_assignment", "parse_override_path"]

_PART = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def parse_assignment(item: str) -> tuple[str, str]:
    """``"NAME=VALUE"`` -> ``("NAME", "VALUE")``; raise ``ValueError`` without ``=``."""
    name, sep, value = item.partition("=")
    if not sep or not name.strip():
        raise ValueError(f"expected NAME=VALUE, got {item!r}")
    return name.strip(), value


def parse_override_path(name: str) -> Path:
    """``"edges[0].guard"`` or ``"edges.0.guard"`` -> ``("edges", 0, "guard")``."""
    parts: list[str | int] = []
    pos = 0
    for match in _PART.finditer(name):
        if match.start() != pos and name[pos:match.start()] != ".":
            raise ValueError(f"malformed path {name!r}")
        key, index = match.groups()
        if index is not None:
            parts.append(int(index))
        else:
            parts.append(int(key) if key.isdigit() else key)
        pos = match.end()
    if pos != len(name) or not parts:
        raise ValueError(f"malformed path {name!r}")
    return tuple(parts)


def _resolve(document: Mapping[str, Any], name: str) -> Path:
    params = document.get("parameters")
    if "." not in name and "[" not in name:
        if isinstance(params, Mapping) and name in params:
            return ("parameters", name)
        variables = document.get("variables")
        initial = document.get("initial")
        state = initial.get("state") if isinstance(initial, Mapping) else None
        if (isinstance(variables, list) and name in variables) or (
            isinstance(state, Mapping) and name in state
        ):
            return ("initial", "state", name)
        var_names = list(variables) if isinstance(variables, list) else list(state or {})
        raise KeyError(
            f"unknown name {name!r}; parameters: {known_list(params or {})}; "
            f"initial values: {known_list(map(str, var_names))}; "
            "or give a dotted path into the spec (e.g. simulation.t_end)"
        )
    path = parse_override_path(name)
    node: Any = document
    for depth, part in enumerate(path[:-1]):
        if isinstance(node, Mapping):
            if isinstance(part, int):
                part = str(part)
                path = (*path[:depth], part, *path[depth + 1:])
            if part not in node:
                return path  # created as mappings; the schema (or plug-in) checks the keys
            node = node[part]
        elif isinstance(node, list):
            if not isinstance(part, int) or not 0 <= part < len(node):
                raise KeyError(f"{format_path(path[:depth])} has {len(node)} entries; index {part!r} "
                               "does not exist")
            node = node[part]
        else:
            raise KeyError(f"{format_path(path[:depth])} is a value, not a mapping or list")
    last = path[-1]
    if isinstance(node, list) and not (isinstance(last, int) and 0 <= last < len(node)):
        raise KeyError(f"{format_path(path[:-1])} has {len(node)} entries; index {last!r} does not exist")
    if not isinstance(node, Mapping | list):
        raise KeyError(f"{format_path(path[:-1])} is a value, not a mapping or list")
    if isinstance(node, Mapping) and isinstance(last, int):
        path = (*path[:-1], str(last))
    return path


def apply_overrides(
    document: Mapping[str, Any], overrides: Mapping[str, Any], filename: str
) -> tuple[dict[str, Any], dict[Path, str]]:
    """A copy of ``document`` with ``overrides`` (``{NAME: VALUE}``) applied.

    Text values are read as YAML; other values are used as they are. Returns the new document
    and ``{path: "NAME=VALUE"}`` for every overridden path (for messages). Raises ``SpecError``
    listing every unknown name.
    """
    doc: Any = plain(dict(document))
    applied: dict[Path, str] = {}
    errors: list[str] = []
    for name, raw in overrides.items():
        shown = f"{name}={raw}"
        try:
            path = _resolve(doc, name)
        except (KeyError, ValueError) as exc:
            message = exc.args[0] if exc.args else str(exc)
            errors.append(f"{filename}: --set {shown}: {message}")
            continue
        value = parse_scalar(raw) if isinstance(raw, str) else raw
        node: Any = doc
        for part in path[:-1]:
            if isinstance(node, dict) and part not in node:
                node[part] = {}
            node = node[part]
        node[path[-1]] = value
        applied[path] = shown
    if errors:
        raise SpecError(errors)
    return doc, applied
