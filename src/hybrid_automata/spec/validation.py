"""Schema validation of a spec's generic sections with the pydantic models of :mod:`.schema`:
each pydantic error becomes a spec message at its path, and invalid edges, locations or the
``simulation`` section are dropped so that the rest is still checked (every error at once)."""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from .diagnostics import ErrorCollector
from .schema import SpecDocument, allowed_keys
from .yaml_source import Path

__all__ = ["validate_document", "validation_messages"]


def _got(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def validation_messages(
    exc: ValidationError, prefix: Path = (), extra_top_level: tuple[str, ...] = ()
) -> list[tuple[Path, str, bool]]:
    """``(path, message, at_key)`` for every error of ``exc`` (paths below ``prefix``)."""
    out: list[tuple[Path, str, bool]] = []
    for err in exc.errors():
        loc: Path = (*prefix, *err["loc"])
        kind = err["type"]
        value = err.get("input")
        ctx = err.get("ctx") or {}
        if kind == "extra_forbidden":
            allowed = allowed_keys(loc[:-1])
            if not loc[:-1]:
                allowed = sorted({*allowed, *extra_top_level})
            out.append((loc, f"unknown key {loc[-1]!r}; allowed keys: {', '.join(allowed)}", True))
            continue
        if kind == "missing":
            out.append((loc[:-1], f"missing required key {loc[-1]!r}", False))
            continue
        if kind == "literal_error":
            message = f"expected one of {ctx.get('expected', '')}, got {_got(value)}"
        elif kind in ("float_type", "float_parsing", "finite_number"):
            message = f"expected a number, got {_got(value)}"
        elif kind in ("int_type", "int_parsing", "int_from_float"):
            message = f"expected an integer, got {_got(value)}"
        elif kind in ("string_type",):
            message = f"expected text, got {_got(value)}"
        elif kind in ("dict_type", "model_type", "model_attributes_type"):
            message = f"expected a mapping (key: value), got {_got(value)}"
        elif kind in ("list_type",):
            message = f"expected a list, got {_got(value)}"
        elif kind == "greater_than":
            message = f"must be greater than {ctx.get('gt')}, got {_got(value)}"
        elif kind == "greater_than_equal":
            message = f"must be at least {ctx.get('ge')}, got {_got(value)}"
        elif kind == "string_too_short":
            message = "must not be empty"
        else:
            message = str(err["msg"])
        out.append((loc, message, False))
    return out


def validate_document(
    generic: dict[str, Any], sections: tuple[str, ...], errors: ErrorCollector
) -> tuple[SpecDocument, set[str]]:
    """Validate the generic sections. When only some edges, some locations or the
    ``simulation`` section are invalid, drop them and validate the rest, so that the
    remaining elements are checked too (every error reported at once). Returns the document
    and the names of the dropped locations (still known to references)."""
    try:
        return SpecDocument.model_validate(generic), set()
    except ValidationError as exc:
        failures = validation_messages(exc, extra_top_level=sections)
        for p, message, at_key in failures:
            errors.add(p, message, key=at_key)
        first = exc
    pruned = dict(generic)
    bad_edges: set[int] = set()
    broken: set[str] = set()
    for err in first.errors():
        loc = err["loc"]
        if len(loc) >= 2 and loc[0] == "edges" and isinstance(loc[1], int):
            bad_edges.add(loc[1])
        elif len(loc) >= 2 and loc[0] == "locations" and isinstance(loc[1], str):
            broken.add(loc[1])
        elif loc and loc[0] == "simulation":
            pruned.pop("simulation", None)
        elif len(loc) == 1 and err["type"] == "extra_forbidden":
            pruned.pop(str(loc[0]), None)  # an unknown top-level key: reported, the rest checked
        else:
            errors.raise_if_any()
    if isinstance(pruned.get("edges"), list):
        pruned["edges"] = [e for i, e in enumerate(pruned["edges"]) if i not in bad_edges]
    if isinstance(pruned.get("locations"), dict):
        pruned["locations"] = {k: v for k, v in pruned["locations"].items() if k not in broken}
    try:
        doc = SpecDocument.model_validate(pruned)
    except ValidationError:
        errors.raise_if_any()
        raise  # pragma: no cover
    # Edge indices shift when some are dropped: build reports nothing for edges then.
    if bad_edges:
        doc = doc.model_copy(update={"edges": []})
    return doc, broken
