"""SpaceEx model (+ cfg) -> a spec document (plain data, written as YAML).

Mapping (see ``docs/spaceex.md``):

* a base component -> a ``components:`` template (real ``any`` params: variables; ``const``
  params: parameters; ``label`` params: labels), one per base component used;
* the system's hierarchy of binds -> flat ``network:`` instances named by their path
  (``osc.osci`` -> ``osc_osci``); local variables and labels -> ``<path>_<name>``;
  a map to a number -> a per-instance constant; constants reaching the system unmapped take
  their value from the cfg's ``initially``;
* ``flow false`` -> ``urgent: true``; transitions are "may" transitions: the spec sets
  ``simulation.transitions: forced`` (fire when the invariant is about to be violated),
  ``asap="true"`` transitions get ``urgency: urgent``;
* ``x' == e`` and ``x := e`` resets; ``x' == x`` assigns nothing;
* names the expression language reserves (``t``, ``pi``, function names) are renamed
  ``<name>_clock`` for ``t``, ``<name>_var`` otherwise, and reported;
* cfg: ``initially`` -> ``initial`` (box, locations), ``time-horizon`` -> ``t_end``,
  ``rel-err``/``abs-err`` -> ``rtol``/``atol``, ``forbidden`` -> a ``verify`` property
  ``always: not (FORBIDDEN)`` where ``loc(i) == l`` reads an indicator ``i_in_l`` (1 in that
  location, 0 elsewhere) that the importer adds to the component as an algebraic variable.

The result is always a network spec (``components:``/``network:``); ``hybrid flatten`` turns it
into a plain one. A one-instance network has the component's own location names.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..expressions import FUNCTIONS, RESERVED
from .cfg import Cfg, parse_initially
from .syntax import UnsupportedError, parse_assignment, parse_flow, translate, translate_condition
from .xml_reader import SpaceExError, SxBase, SxModel, SxNetwork

__all__ = ["ImportResult", "import_model"]


@dataclass
class ImportResult:
    document: dict[str, Any]
    notes: list[str] = field(default_factory=list)


def _safe(name: str) -> str:
    """A SpaceEx name as a name of the expression language."""
    name = name.replace(".", "_")
    if name == "t":
        return "t_clock"
    if name in RESERVED or name in FUNCTIONS:
        return f"{name}_var"
    if name.startswith("_"):
        return "v" + name
    return name


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


@dataclass
class _Instance:
    path: str
    base: SxBase
    env: dict[str, tuple[str, str]]  # template param -> ("name", network name) | ("num", text)
    line: int


class _Importer:
    def __init__(self, model: SxModel, cfg: Cfg | None, system: str | None) -> None:
        self.model = model
        self.cfg = cfg
        self.notes: list[str] = []
        self.system = system or (cfg.values.get("system") if cfg else None) or self._last_network()
        if self.system not in model.components:
            raise SpaceExError(
                model.filename,
                None,
                f"system component {self.system!r} not found; components: {', '.join(model.components)}",
            )
        self.instances: list[_Instance] = []
        self.variables: list[str] = []
        self.constants: list[str] = []
        self.labels: list[str] = []
        self.leaf: dict[str, list[str]] = {}  # SpaceEx leaf name -> network names (locals)
        self.dotted: dict[str, str] = {}  # SpaceEx dotted path -> network name

    def cfg_error(self, key: str, message: str) -> SpaceExError:
        """An error about cfg entry ``key`` (``file:line: key: message``)."""
        if self.cfg is None:
            return SpaceExError(self.model.filename, None, message)
        return self.cfg.error(key, message)

    def _last_network(self) -> str:
        nets = [c for c in self.model.components.values() if isinstance(c, SxNetwork)]
        return (nets[-1] if nets else list(self.model.components.values())[-1]).id

    # -- hierarchy ------------------------------------------------------------------------
    def _declare(self, kind: str, name: str, dotted: str) -> None:
        target = {"real": self.variables, "const": self.constants, "label": self.labels}[kind]
        if name not in target:
            target.append(name)
        self.dotted[dotted] = name
        self.leaf.setdefault(dotted.rsplit(".", 1)[-1], []).append(name)

    def expand(self) -> None:
        comp = self.model.components[self.system]
        env: dict[str, tuple[str, str]] = {}
        for p in comp.params.values():
            name = _safe(p.name)
            if name != p.name.replace(".", "_"):
                self.notes.append(
                    f"renamed SpaceEx name {p.name!r} to {name!r} ({p.name!r} is reserved here: "
                    "t is the time)"
                )
            env[p.name] = ("name", name)
            self._declare(self._kind(p), name, p.name)
        if isinstance(comp, SxBase):
            self.instances.append(_Instance(_safe(comp.id), comp, env, comp.line))
        else:
            self._walk(comp, env, "", "")

    def _kind(self, p: Any) -> str:
        if p.type == "label":
            return "label"
        if p.type != "real":
            raise self.model.error(
                p.line, f"param {p.name!r} has type {p.type!r}; only real and label are supported"
            )
        if (p.dims[0], p.dims[1]) != ("1", "1"):
            raise self.model.error(
                p.line, f"param {p.name!r} has dimensions {p.dims}; only scalars are supported"
            )
        return "const" if p.dynamics == "const" else "real"

    def _walk(self, net: SxNetwork, env: dict[str, tuple[str, str]], prefix: str, dotted: str) -> None:
        for p in net.params.values():
            if p.name not in env:  # local to this network component
                name = _safe(f"{prefix}{p.name}")
                env[p.name] = ("name", name)
                self._declare(self._kind(p), name, f"{dotted}{p.name}")
        for b in net.binds:
            comp = self.model.components.get(b.component)
            if comp is None:
                raise self.model.error(b.line, f"bind {b.name!r}: unknown component {b.component!r}")
            inner: dict[str, tuple[str, str]] = {}
            for key, (value, line) in b.maps.items():
                if key not in comp.params:
                    raise self.model.error(line, f"bind {b.name!r}: {key!r} is not a param of {comp.id!r}")
                num = _number(value)
                if num is not None:
                    inner[key] = ("num", repr(num))
                elif value in env:
                    inner[key] = env[value]
                else:
                    raise self.model.error(
                        line,
                        f"bind {b.name!r}: map {key!r} -> {value!r}: only a number or a param of "
                        f"{net.id!r} is supported",
                    )
            path, dpath = f"{prefix}{b.name}_", f"{dotted}{b.name}."
            for p in comp.params.values():
                if p.name in inner:
                    continue
                if not p.local and p.name in env:
                    inner[p.name] = env[p.name]
                elif isinstance(comp, SxBase):
                    name = _safe(f"{path}{p.name}")
                    inner[p.name] = ("name", name)
                    self._declare(self._kind(p), name, f"{dpath}{p.name}")
            if isinstance(comp, SxNetwork):
                self._walk(comp, inner, path, dpath)
            else:
                self.instances.append(_Instance(_safe(f"{prefix}{b.name}"), comp, inner, b.line))

    # -- templates ------------------------------------------------------------------------
    def template(self, base: SxBase) -> dict[str, Any]:
        rename: Callable[[str], str] = _safe
        ids = {loc.id: loc.name for loc in base.locations}
        names = [loc.name for loc in base.locations]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise self.model.error(
                base.line, f"component {base.id!r}: duplicate location name {sorted(dup)[0]!r}"
            )
        kinds = {p.name: self._kind(p) for p in base.params.values()}
        known = {_safe(n) for n in base.params}
        locations: dict[str, Any] = {}
        for loc in base.locations:
            where = f"component {base.id!r} location {loc.name!r}"
            try:
                flow = parse_flow(loc.flow, rename) if loc.flow else {}
                invariant = translate_condition(loc.invariant, rename) if loc.invariant else "true"
            except UnsupportedError as exc:
                raise self.model.error(loc.line, f"{where}: unsupported: {exc}") from None
            self._check_names(flow.values() if flow else [], known, loc.line, where)
            self._check_names([invariant], known, loc.line, where)
            spec: dict[str, Any] = {"flow": flow or {}}
            if invariant != "true":
                spec["invariant"] = invariant
            if flow is None:
                spec["urgent"] = True
            locations[_safe(loc.name)] = spec
        edges = []
        for tr in base.transitions:
            src, dst = ids.get(tr.source, tr.source), ids.get(tr.target, tr.target)
            where = f"component {base.id!r} transition {src} -> {dst}"
            for end in (tr.source, tr.target):
                if end not in ids:
                    raise self.model.error(tr.line, f"{where}: unknown location id {end!r}")
            try:
                guard = translate_condition(tr.guard, rename) if tr.guard else "true"
                reset = parse_assignment(tr.assignment, rename) if tr.assignment else {}
            except UnsupportedError as exc:
                raise self.model.error(tr.line, f"{where}: unsupported: {exc}") from None
            self._check_names([guard, *reset.values()], known, tr.line, where)
            edge: dict[str, Any] = {"source": _safe(ids[tr.source]), "target": _safe(ids[tr.target])}
            if tr.label:
                if kinds.get(tr.label) != "label":
                    raise self.model.error(tr.line, f"{where}: label {tr.label!r} is not a label param")
                edge["label"] = _safe(tr.label)
            if guard != "true":
                edge["guard"] = guard
            if reset:
                edge["reset"] = reset
            if tr.priority is not None:
                edge["priority"] = tr.priority
            if tr.asap:
                edge["urgency"] = "urgent"
            edges.append(edge)
        return {
            "variables": [_safe(n) for n, k in kinds.items() if k == "real"],
            "labels": [_safe(n) for n, k in kinds.items() if k == "label"],
            "parameters": {_safe(n): None for n, k in kinds.items() if k == "const"},
            "locations": locations,
            "edges": edges,
        }

    def _check_names(self, texts: Any, known: set[str], line: int, where: str) -> None:
        for text in texts:
            for name in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", str(text)):
                if name in ("and", "or", "not", "true", "false") or name in FUNCTIONS:
                    continue
                if name not in known:
                    raise self.model.error(line, f"{where}: {name!r} is not a param of the component")


def import_model(model: SxModel, cfg: Cfg | None = None, system: str | None = None) -> ImportResult:
    """Translate ``model`` (and ``cfg``) into a spec document; see the module docstring."""
    imp = _Importer(model, cfg, system)
    imp.expand()
    ic = parse_initially_or_fail(cfg)
    # Values of constants that reach the system: from the cfg's initially.
    parameters: dict[str, float] = {}
    for name in imp.constants:
        bound = ic.bounds.get(_cfg_key(imp, name, ic)) if ic else None
        if bound is None or bound.low != bound.high:
            raise SpaceExError(
                model.filename,
                None,
                f"constant {name!r} of the system has no value: give '{name} == VALUE' in the "
                "cfg's initially",
            )
        parameters[name] = bound.low
    templates: dict[str, dict[str, Any]] = {}
    for inst in imp.instances:
        if inst.base.id not in templates:
            templates[_safe(inst.base.id)] = imp.template(inst.base)
    # Location indicators for loc(...) in the forbidden set.
    forbidden = cfg.values.get("forbidden") if cfg else None
    property_text, indicators = _forbidden(imp, forbidden) if forbidden else (None, {})
    instances: dict[str, Any] = {}
    for inst in imp.instances:
        bind: dict[str, str] = {}
        constants: dict[str, float] = {}
        for p, (kind, value) in inst.env.items():
            if kind == "num":
                if imp._kind(inst.base.params[p]) != "const":
                    raise model.error(
                        inst.line,
                        f"instance {inst.path!r}: variable {p!r} is mapped to the number "
                        f"{value}; only constants may be",
                    )
                constants[_safe(p)] = float(value)
            else:
                bind[_safe(p)] = value
        entry: dict[str, Any] = {"component": _safe(inst.base.id)}
        if bind:
            entry["bind"] = bind
        if constants:
            entry["constants"] = constants
        instances[inst.path] = entry
    for inst_path, locs in indicators.items():
        # a template per indicated instance, so that its indicator is its own
        inst = next(i for i in imp.instances if i.path == inst_path)
        tname = f"{_safe(inst.base.id)}_{inst_path}"
        tmpl = _deep_copy(templates[_safe(inst.base.id)])
        for lname, spec in tmpl["locations"].items():
            spec["algebraic"] = {f"in_{target}": (1 if lname == target else 0) for target in sorted(locs)}
        templates[tname] = tmpl
        instances[inst_path]["component"] = tname
    used = {e["component"] for e in instances.values()}
    templates = {k: v for k, v in templates.items() if k in used}
    doc: dict[str, Any] = {"name": _safe(imp.system)}
    if model_note := f"imported from SpaceEx {model.filename} (system {imp.system})":
        doc["description"] = model_note
    if parameters:
        doc["parameters"] = parameters
    doc["variables"] = list(imp.variables)
    doc["components"] = templates
    doc["network"] = instances
    doc["initial"] = _initial(imp, ic, instances, templates)
    doc["simulation"] = _simulation(cfg)
    if property_text is not None:
        doc["verify"] = {"properties": [{"name": "forbidden set is never reached", "always": property_text}]}
    return ImportResult(doc, imp.notes)


def _deep_copy(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _deep_copy(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_deep_copy(v) for v in obj]
    return obj


def parse_initially_or_fail(cfg: Cfg | None) -> Any:
    if cfg is None or "initially" not in cfg.values:
        return None
    try:
        return parse_initially(cfg.values["initially"])
    except UnsupportedError as exc:
        raise cfg.error("initially", f"unsupported: {exc}") from None


def _resolve(imp: _Importer, name: str) -> str | None:
    """A cfg name -> network name: exact, dotted path, or a unique local leaf name."""
    safe = _safe(name)
    if name in imp.dotted:
        return imp.dotted[name]
    if safe in imp.variables or safe in imp.constants:
        return safe
    candidates = sorted(set(imp.leaf.get(name, [])))
    return candidates[0] if len(candidates) == 1 else None


def _cfg_key(imp: _Importer, network_name: str, ic: Any) -> str | None:
    for key in ic.bounds:
        if _resolve(imp, key) == network_name:
            return str(key)
    return None


def _initial(imp: _Importer, ic: Any, instances: dict[str, Any], templates: dict[str, Any]) -> dict[str, Any]:
    state: dict[str, float] = {}
    box: dict[str, list[float]] = {}
    if ic is not None:
        for key, bound in ic.bounds.items():
            name = _resolve(imp, key)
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
            path = _safe(inst)
            if path not in instances:
                raise imp.cfg_error(
                    "initially",
                    f"loc({inst}): unknown instance; instances: "
                    f"{', '.join(instances)}",
                )
            locs[path] = _safe(loc)
        out["location"] = locs
    out["state"] = state
    if box:
        out["box"] = box
    return out


def _simulation(cfg: Cfg | None) -> dict[str, Any]:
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


def _forbidden(imp: _Importer, text: str) -> tuple[str, dict[str, set[str]]]:
    indicators: dict[str, set[str]] = {}
    paths = {i.path for i in imp.instances}

    def loc_atom(m: re.Match[str]) -> str:
        inst, loc = _safe(m.group(1)), _safe(m.group(2))
        if inst not in paths:
            raise imp.cfg_error("forbidden", f"loc({m.group(1)}): unknown instance")
        indicators.setdefault(inst, set()).add(loc)
        return f"{inst}_in_{loc} >= 0.5"

    replaced = _LOC_ATOM.sub(loc_atom, text)

    def rename(name: str) -> str:
        if re.fullmatch(r"[A-Za-z0-9_]+_in_[A-Za-z0-9_]+", name) and name.split("_in_")[0] in paths:
            return name
        resolved = _resolve(imp, name)
        if resolved is None:
            raise imp.cfg_error("forbidden", f"unknown or ambiguous name {name!r}")
        return resolved

    try:
        condition = translate(replaced, rename)
    except UnsupportedError as exc:
        raise imp.cfg_error("forbidden", f"unsupported: {exc}") from None
    return f"not ({condition})", indicators
