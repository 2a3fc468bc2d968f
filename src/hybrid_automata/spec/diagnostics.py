"""Error reporting of spec loading: every problem becomes a ``file:line:column: path: message``
line (attributed to ``--set`` when the value came from an override), and all of them are
raised at once, in the order of the file, as one :class:`~hybrid_automata.errors.SpecError`."""

from __future__ import annotations

from collections.abc import Mapping

from ..errors import SpecError
from .yaml_source import Path, SourceMap, format_path

__all__ = ["ErrorCollector", "describe_path"]


class ErrorCollector:
    """Collects ``file:line:column: path: message`` lines."""

    def __init__(self, source: SourceMap, overridden: Mapping[Path, str]) -> None:
        self.source = source
        self.overridden = overridden
        self.lines: list[str] = []
        self.positions: list[tuple[int, int]] = []

    def format(self, path: Path, message: str, *, key: bool = False) -> str:
        for opath, shown in self.overridden.items():
            if path[: len(opath)] == opath:
                shown = shown if len(shown) <= 80 else shown[:77] + "..."
                message = f"{message} (value from --set {shown})"
                break
        return self.source.error(path, message, key=key)

    def add(self, path: Path, message: str, *, key: bool = False) -> None:
        self.lines.append(self.format(path, message, key=key))
        self.positions.append(self.source.locate(path, key=key))

    def raise_if_any(self) -> None:
        """Raise one ``SpecError`` with every line collected, in the order of the file."""
        if self.lines:
            order = sorted(range(len(self.lines)), key=lambda i: self.positions[i])
            raise SpecError([self.lines[i] for i in order])


def describe_path(path: Path) -> str:
    """``("edges", 2, "target")`` -> ``edges[2].target``."""
    return format_path(path)
