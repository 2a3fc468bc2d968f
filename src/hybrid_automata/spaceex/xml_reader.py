"""Reading SpaceEx model files (``.xml``) safely into plain records with line numbers.

The XML is parsed with :mod:`defusedxml` (entity expansion, external entities and DTDs are
refused: model files are untrusted input). Every problem raises :class:`SpaceExError` whose
message reads ``file:line: message``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

from defusedxml import DefusedXmlException
from defusedxml.ElementTree import DefusedXMLParser

from ..errors import SpecError

__all__ = [
    "Bind",
    "SpaceExError",
    "SxBase",
    "SxLocation",
    "SxModel",
    "SxNetwork",
    "SxParam",
    "SxTransition",
    "read_model",
]

#: Largest model file accepted (bytes).
MAX_BYTES = 20_000_000


class SpaceExError(SpecError):
    """A SpaceEx file cannot be read or uses a construct that is not supported."""

    def __init__(self, filename: str, line: int | None, message: str) -> None:
        super().__init__([f"{filename}:{line}: {message}" if line else f"{filename}: {message}"])


@dataclass(frozen=True)
class SxParam:
    name: str
    type: str  # "real" | "label" | ...
    local: bool
    dynamics: str  # "any" | "const" | "explicit"
    line: int
    dims: tuple[str, str] = ("1", "1")


@dataclass(frozen=True)
class SxLocation:
    id: str
    name: str
    invariant: str
    flow: str
    line: int


@dataclass(frozen=True)
class SxTransition:
    source: str
    target: str
    label: str | None
    guard: str
    assignment: str
    asap: bool
    line: int
    priority: int | None = None


@dataclass(frozen=True)
class SxBase:
    id: str
    params: dict[str, SxParam]
    locations: list[SxLocation]
    transitions: list[SxTransition]
    line: int


@dataclass(frozen=True)
class Bind:
    component: str
    name: str
    maps: dict[str, tuple[str, int]]
    line: int


@dataclass(frozen=True)
class SxNetwork:
    id: str
    params: dict[str, SxParam]
    binds: list[Bind]
    line: int


@dataclass
class SxModel:
    filename: str
    components: dict[str, SxBase | SxNetwork] = field(default_factory=dict)

    def error(self, line: int | None, message: str) -> SpaceExError:
        return SpaceExError(self.filename, line, message)


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


class _LineBuilder(ET.TreeBuilder):
    def __init__(self) -> None:
        super().__init__()
        self.lines: dict[int, int] = {}
        self.parser: DefusedXMLParser | None = None

    def start(self, tag: str, attrs: dict[str, str]) -> ET.Element:
        el = super().start(tag, attrs)
        assert self.parser is not None
        self.lines[id(el)] = int(self.parser.parser.CurrentLineNumber)
        return el


def _parse(data: bytes, filename: str) -> tuple[ET.Element, dict[int, int]]:
    builder = _LineBuilder()
    parser = DefusedXMLParser(target=builder, forbid_dtd=True)
    builder.parser = parser
    try:
        parser.feed(data)
        root = parser.close()
    except ET.ParseError as exc:
        line = getattr(exc, "position", (None,))[0]
        raise SpaceExError(filename, line, f"malformed XML: {exc}") from None
    except DefusedXmlException as exc:
        raise SpaceExError(filename, None, f"refused unsafe XML ({type(exc).__name__}): {exc}") from None
    return root, builder.lines


def _text(el: ET.Element | None) -> str:
    return (el.text or "").strip() if el is not None else ""


def read_model(filename: str) -> SxModel:
    """Read the SpaceEx model file ``filename``."""
    try:
        with open(filename, "rb") as fh:
            data = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise SpaceExError(filename, None, f"cannot read model: {exc.strerror or exc}") from None
    if len(data) > MAX_BYTES:
        raise SpaceExError(filename, None, f"model file larger than {MAX_BYTES} bytes")
    return parse_model(data, filename)


def parse_model(data: bytes, filename: str = "<model>") -> SxModel:
    """Parse SpaceEx XML ``data`` (see :func:`read_model`)."""
    root, lines = _parse(data, filename)
    model = SxModel(filename)

    def line(el: ET.Element) -> int:
        return lines.get(id(el), 0)

    if _local(root.tag) != "sspaceex":
        raise model.error(line(root), f"root element is <{_local(root.tag)}>, expected <sspaceex>")
    for comp in root:
        if _local(comp.tag) != "component":
            continue
        cid = comp.get("id")
        if not cid:
            raise model.error(line(comp), "component without an id")
        if cid in model.components:
            raise model.error(line(comp), f"duplicate component id {cid!r}")
        params: dict[str, SxParam] = {}
        for p in comp:
            if _local(p.tag) != "param":
                continue
            name = p.get("name", "")
            if not name:
                raise model.error(line(p), "param without a name")
            params[name] = SxParam(
                name,
                p.get("type", "real"),
                p.get("local", "false") == "true",
                p.get("dynamics", "any"),
                line(p),
                (p.get("d1", "1"), p.get("d2", "1")),
            )
        binds = [b for b in comp if _local(b.tag) == "bind"]
        if binds:
            model.components[cid] = SxNetwork(cid, params, [_bind(model, b, line) for b in binds], line(comp))
            continue
        locations = []
        for loc in comp:
            if _local(loc.tag) != "location":
                continue
            kids = {_local(k.tag): k for k in loc}
            locations.append(
                SxLocation(
                    loc.get("id", ""),
                    loc.get("name", "") or f"loc{loc.get('id', '')}",
                    _text(kids.get("invariant")),
                    _text(kids.get("flow")),
                    line(loc),
                )
            )
        transitions = []
        for tr in comp:
            if _local(tr.tag) != "transition":
                continue
            kids = {_local(k.tag): k for k in tr}
            label = _text(kids.get("label")) or None
            prio = tr.get("priority")
            transitions.append(
                SxTransition(
                    tr.get("source", ""),
                    tr.get("target", ""),
                    label,
                    _text(kids.get("guard")),
                    _text(kids.get("assignment")),
                    tr.get("asap", "false") == "true",
                    line(tr),
                    int(prio) if prio is not None and prio.lstrip("-").isdigit() else None,
                )
            )
        model.components[cid] = SxBase(cid, params, locations, transitions, line(comp))
    if not model.components:
        raise model.error(line(root), "no <component> in the model")
    return model


def _bind(model: SxModel, b: ET.Element, line: object) -> Bind:
    assert callable(line)
    maps: dict[str, tuple[str, int]] = {}
    for m in b:
        if _local(m.tag) == "map":
            key = m.get("key", "")
            if not key:
                raise model.error(line(m), "map without a key")
            maps[key] = (_text(m), line(m))
    name = b.get("as", "")
    comp = b.get("component", "")
    if not name or not comp:
        raise model.error(line(b), "bind needs 'component' and 'as'")
    return Bind(comp, name, maps, line(b))
