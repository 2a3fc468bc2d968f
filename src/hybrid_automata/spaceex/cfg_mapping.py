"""The SpaceEx cfg -> the spec's ``initial``, ``simulation`` and ``verify`` sections."""

from __future__ import annotations

import math
import re
from typing import Any

from .cfg import Cfg, parse_initially
from .hierarchy import Importer, safe_name
from .syntax import UnsupportedError, translate

__all__ = [
    "cfg_key",
    "forbidden_property",
    "initial_section",
    "parse_initially_or_fail",
    "simulation_section",
]


def parse_initially_or_fail(cfg: Cfg | None) -> Any:
    if cfg is None or "initially" not in cfg.values:
        return None
    try:
        return parse_initially(cfg.values["initially"])
    except UnsupportedError as exc:
        raise cfg.error("initially", f"unsupported: {exc}") from None


def instance_path(imp: Importer, name: str) -> str | None:
    """The instance a cfg's ``loc(NAME)`` names; ``loc()`` names the only instance with more
    than one location (or the only instance)."""
    if name.strip():
        path = safe_name(name)
        return path if any(i.path == path for i in imp.instances) else None
    several = [i.path for i in imp.instances if len(i.base.locations) > 1] or [i.path for i in imp.instances]
    return several[0] if len(several) == 1 else None


def resolve(imp: Importer, name: str) -> str | None:
    """A cfg name -> network name: exact, dotted path, or a unique local leaf name."""
    safe = safe_name(name)
    if name in imp.dotted:
        return imp.dotted[name]
    if safe in imp.variables or safe in imp.constants:
        return safe
    candidates = sorted(set(imp.leaf.get(name, [])))
    return candidates[0] if len(candidates) == 1 else None


def cfg_key(imp: Importer, network_name: str, ic: Any) -> str | None:
    for key in ic.bounds:
        if resolve(imp, key) == network_name:
            return str(key)
    return None


def initial_section(
    imp: Importer, ic: Any, instances: dict[str, Any], templates: dict[str, Any]
) -> dict[str, Any]:
    state: dict[str, float] = {}
    box: dict[str, list[float]] = {}
    if ic is not None:
        for key, bound in ic.bounds.items():
            name = resolve(imp, key)
            if name is None:
                raise imp.cfg_error("initially", f"unknown or ambiguous variable {key!r}")
            if name in imp.constants:
                continue
            if not (math.isfinite(bound.low) and math.isfinite(bound.high)):
                raise imp.cfg_error("initially", f"{key!r} needs finite lower and upper bounds")
            if bound.low > bound.high:
                raise imp.cfg_error("initially", f"the bounds of {key!r} are empty")
            if bound.low == bound.high:
                state[name] = bound.low
            else:
                box[name] = [bound.low, bound.high]
    for v in imp.variables:
        if v not in state and v not in box:
            imp.notes.append(f"the cfg does not bound {v!r}: it starts at 0")
            state[v] = 0.0
    out: dict[str, Any] = {}
    if ic is not None and ic.locations:
        locs: dict[str, str] = {}
        for inst, loc in ic.locations.items():
            path = instance_path(imp, inst) or safe_name(inst)
            if path not in instances:
                raise imp.cfg_error(
                    "initially",
                    f"loc({inst}): unknown instance; instances: {', '.join(instances)}",
                )
            locs[path] = safe_name(loc)
        out["location"] = locs
    out["state"] = state
    if box:
        out["box"] = box
    return out


def simulation_section(cfg: Cfg | None) -> dict[str, Any]:
    sim: dict[str, Any] = {"transitions": "forced"}
    if cfg is None:
        return sim
    horizon = cfg.number("time-horizon")
    if horizon is not None:
        sim["t_end"] = horizon
    for key, name in (("rel-err", "rtol"), ("abs-err", "atol")):
        value = cfg.number(key)
        if value is not None and value > 0:
            sim[name] = max(value, 1e-13) if name == "rtol" else value
    return sim


_LOC_ATOM = re.compile(r"loc\(\s*([A-Za-z0-9_.]*)\s*\)\s*==\s*([A-Za-z0-9_.]+)")


def forbidden_property(imp: Importer, text: str) -> tuple[str, dict[str, set[str]]]:
    indicators: dict[str, set[str]] = {}
    paths = {i.path for i in imp.instances}

    def loc_atom(m: re.Match[str]) -> str:
        found, loc = instance_path(imp, m.group(1)), safe_name(m.group(2))
        if found is None or found not in paths:
            raise imp.cfg_error("forbidden", f"loc({m.group(1)}): unknown or ambiguous instance")
        inst = found
        indicators.setdefault(inst, set()).add(loc)
        return f"{inst}_in_{loc} >= 0.5"

    replaced = _LOC_ATOM.sub(loc_atom, text)

    def rename(name: str) -> str:
        if re.fullmatch(r"[A-Za-z0-9_]+_in_[A-Za-z0-9_]+", name) and name.split("_in_")[0] in paths:
            return name
        resolved = resolve(imp, name)
        if resolved is None:
            raise imp.cfg_error("forbidden", f"unknown or ambiguous name {name!r}")
        return resolved

    try:
        condition = translate(replaced, rename)
    except UnsupportedError as exc:
        raise imp.cfg_error("forbidden", f"unsupported: {exc}") from None
    return f"not ({condition})", indicators
