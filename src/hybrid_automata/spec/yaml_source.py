"""YAML loading that remembers where every node came from.

:func:`load_yaml` turns YAML text into plain Python data (dicts, lists, str, int, float,
bool, None) and a :class:`SourceMap` giving the 1-based ``(line, column)`` of every node,
addressed by its *path*: a tuple of mapping keys and list indices, e.g.
``("edges", 2, "target")``. Positions of mapping keys are kept too, so that an unknown key can
be reported where the key is written.

Two YAML 1.1 surprises of PyYAML's resolver are switched off, following YAML 1.2:

* only ``true``/``false`` (any case) are booleans; ``on``, ``off``, ``yes``, ``no`` stay
  strings (so a thermostat can have locations ``on`` and ``off``);
* ``1e-10`` is a float (PyYAML 1.1 needs ``1.0e-10``).

Duplicate keys in one mapping are an error (plain YAML keeps the last one silently).
Collections nested deeper than :data:`~.limits.MAX_YAML_DEPTH`, documents larger than
:data:`~.limits.MAX_YAML_NODES` nodes once aliases are expanded (alias bombs) and recursive
aliases are rejected while composing, with the position of the offending node.
Malformed YAML raises :class:`~hybrid_automata.errors.SpecError` with
``file:line:column: malformed YAML: ...``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import yaml

from ..errors import SpecError
from .limits import MAX_YAML_DEPTH, MAX_YAML_NODES

__all__ = ["Path", "SourceMap", "YamlLoader", "format_path", "load_yaml", "parse_scalar"]

Path = tuple[str | int, ...]


class YamlLoader(yaml.SafeLoader):
    """A safe loader with YAML 1.2 booleans and floats and the limits of :mod:`.limits`
    (see the module docstring)."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0
        self._sizes: dict[int, int] = {}

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        """Compose one node, counting nodes (aliases by the size they repeat) and depth."""
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            node = self.anchors.get(event.anchor)
            if node is not None:
                if node.end_mark is None:  # the anchored collection is still being composed
                    raise yaml.composer.ComposerError(
                        None, None, f"recursive alias *{event.anchor} (it repeats a node inside itself)",
                        event.start_mark)
                self._count(self._size(node), event.start_mark)
            return super().compose_node(parent, index)
        event = self.peek_event()
        self._count(1, event.start_mark)
        if isinstance(event, yaml.CollectionStartEvent):
            self._depth += 1
            if self._depth > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f"collections nested deeper than {MAX_YAML_DEPTH} levels", event.start_mark)  # type: ignore[arg-type]
            try:
                return super().compose_node(parent, index)
            finally:
                self._depth -= 1
        return super().compose_node(parent, index)

    def _count(self, n: int, mark: yaml.Mark) -> None:
        self._nodes += n
        if self._nodes > MAX_YAML_NODES:
            raise yaml.composer.ComposerError(
                None, None,
                f"document larger than {MAX_YAML_NODES} nodes once aliases are expanded (alias bomb?)", mark)

    def _size(self, node: yaml.Node) -> int:
        """Number of nodes ``node`` stands for, aliases inside it expanded (memoised)."""
        known = self._sizes.get(id(node))
        if known is not None:
            return known
        if isinstance(node, yaml.MappingNode):
            size = 1 + sum(self._size(k) + self._size(v) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            size = 1 + sum(self._size(item) for item in node.value)
        else:
            size = 1
        self._sizes[id(node)] = size
        return size


YamlLoader.yaml_implicit_resolvers = {
    key: [(tag, regexp) for tag, regexp in resolvers if tag not in ("tag:yaml.org,2002:bool",
                                                                    "tag:yaml.org,2002:float")]
    for key, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)
YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
            |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
            |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
            |[-+]?\.(?:inf|Inf|INF)
            |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def format_path(path: Path) -> str:
    """``("edges", 2, "target")`` -> ``edges[2].target``; the empty path -> ``(top level)``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out or "(top level)"


@dataclass
class SourceMap:
    """Where each node of a YAML document is written (1-based lines and columns)."""

    filename: str
    values: dict[Path, tuple[int, int]] = field(default_factory=dict)
    keys: dict[Path, tuple[int, int]] = field(default_factory=dict)

    def locate(self, path: Path, *, key: bool = False) -> tuple[int, int]:
        """Position of the node at ``path`` (of its key when ``key``), else of the nearest
        enclosing node that exists; ``(1, 1)`` for the document itself."""
        path = tuple(path)
        if key and path in self.keys:
            return self.keys[path]
        while path:
            if path in self.values:
                return self.values[path]
            path = path[:-1]
        return self.values.get((), (1, 1))

    def error(self, path: Path, message: str, *, key: bool = False) -> str:
        """``file:line:column: path: message``."""
        line, col = self.locate(path, key=key)
        return f"{self.filename}:{line}:{col}: {format_path(tuple(path))}: {message}"


_COLLECTION_TAGS = ("tag:yaml.org,2002:map", "tag:yaml.org,2002:seq")


def _mark(node: yaml.Node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


class _Builder:
    def __init__(self, loader: YamlLoader, smap: SourceMap) -> None:
        self.loader = loader
        self.smap = smap
        self.errors: list[str] = []

    def build(self, node: yaml.Node, path: Path) -> Any:
        self.smap.values[path] = _mark(node)
        if isinstance(node, yaml.CollectionNode) and node.tag not in _COLLECTION_TAGS:
            line, col = _mark(node)
            where = f"{self.smap.filename}:{line}:{col}"
            raise SpecError([f"{where}: malformed YAML: unsupported tag {node.tag!r}"])
        if isinstance(node, yaml.MappingNode):
            self.loader.flatten_mapping(node)  # merge keys (<<)
            out: dict[Any, Any] = {}
            for key_node, value_node in node.value:
                key = self.loader.construct_object(key_node, deep=True)
                if not isinstance(key, str | int | float | bool) and key is not None:
                    line, col = _mark(key_node)
                    self.errors.append(
                        f"{self.smap.filename}:{line}:{col}: {format_path(path)}: "
                        f"mapping keys must be plain names, got {key!r}"
                    )
                    continue
                name = key if isinstance(key, str) else str(key)
                child = (*path, name)
                if name in out:
                    line, col = _mark(key_node)
                    self.errors.append(
                        f"{self.smap.filename}:{line}:{col}: {format_path(child)}: duplicate key {name!r} "
                        f"(first at line {self.smap.keys[child][0]})"
                    )
                    continue
                self.smap.keys[child] = _mark(key_node)
                out[name] = self.build(value_node, child)
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
        return self.loader.construct_object(node, deep=True)


def _malformed(filename: str, exc: yaml.YAMLError, text: str = "") -> SpecError:
    if isinstance(exc, yaml.reader.ReaderError):
        pos = max(0, min(int(exc.position), len(text)))
        line = text.count("\n", 0, pos) + 1
        col = pos - (text.rfind("\n", 0, pos) + 1) + 1
        char = exc.character if isinstance(exc.character, int) else ord(str(exc.character)[:1] or "?")
        return SpecError([f"{filename}:{line}:{col}: malformed YAML: unacceptable character "
                          f"U+{char:04X} ({exc.reason})"])
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        if exc.context and exc.problem:
            problem = f"{problem} ({exc.context})"
        if mark is not None:
            return SpecError([f"{filename}:{mark.line + 1}:{mark.column + 1}: malformed YAML: {problem}"])
        return SpecError([f"{filename}:1:1: malformed YAML: {problem}"])
    return SpecError([f"{filename}:1:1: malformed YAML: {exc}"])


def load_yaml(text: str, filename: str = "<string>") -> tuple[Any, SourceMap]:
    """Parse one YAML document: ``(plain data, source map)``; raise ``SpecError``."""
    smap = SourceMap(filename)
    try:
        loader = YamlLoader(text)
    except yaml.YAMLError as exc:  # the reader rejects control characters at once
        raise _malformed(filename, exc, text) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None, smap
        builder = _Builder(loader, smap)
        data = builder.build(node, ())
    except yaml.YAMLError as exc:
        raise _malformed(filename, exc, text) from None
    finally:
        loader.dispose()
    if builder.errors:
        raise SpecError(builder.errors)
    return data, smap


def parse_scalar(text: str) -> Any:
    """A ``--set`` value read as YAML (``0.7`` -> float, ``RK23`` -> str, ``{a: 1}`` -> dict)."""
    try:
        return yaml.load(text, Loader=YamlLoader)
    except yaml.YAMLError:
        return text


def plain(data: Any) -> Any:
    """A deep copy of plain YAML data (dicts and lists copied, scalars shared)."""
    if isinstance(data, Mapping):
        return {k: plain(v) for k, v in data.items()}
    if isinstance(data, list):
        return [plain(v) for v in data]
    return data


__all__ += ["plain"]
