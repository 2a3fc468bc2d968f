"""Reading the robot plug-in's sections of a spec file: ``robot:`` and ``states:``.

Until the framework's spec loader exists this module reads the YAML itself. Other top-level
keys (``name``, ``description``, ``plugin``, the automaton's sections) are left to the
framework. Every problem is reported in one :class:`~hybrid_automata.errors.SpecError` whose
lines read ``file:line:column: path: message`` (1-based line and column of the offending
YAML node, found with :func:`yaml.compose`).

``states:`` maps a state name to ``{secondary: [three joints], vicinity: {joint: value}}``;
the vicinity is the singular-vicinity posture q_sv of γ (eq. 7): the listed joints take the
given values (m or rad), the others their ``robot.initial`` value. The initial kinematic
state is ``robot.initial_secondary`` when given, else the first entry of ``states:``.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from hybrid_automata.errors import SpecError, known_list
from hybrid_automata.spec.yaml_source import YamlLoader, load_yaml
from singularity_avoidance.chain import (
    PlanarChain,
    RobotSection,
    chain_problems,
    secondary_problems,
)
from singularity_avoidance.states import KinematicState

__all__ = [
    "RobotDocument",
    "StateSpec",
    "load_robot_document",
    "load_robot_section",
    "parse_robot_document",
    "robot_document_from_data",
]

Path = tuple[str | int, ...]


class StateSpec(BaseModel):
    """One entry of ``states:``: secondary joints and singular-vicinity joint values."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    secondary: list[str] = Field(min_length=1)
    vicinity: dict[str, float] = Field(default_factory=dict)
    label: str | None = Field(
        default=None, description="label of the automaton edges entering this state (e.g. β)"
    )


@dataclass(frozen=True)
class RobotDocument:
    """The plug-in's view of a spec file."""

    path: str
    name: str | None
    chain: PlanarChain
    initial_secondary: tuple[str, ...] | None
    states: dict[str, StateSpec] = field(default_factory=dict)

    def kinematic_states(self) -> dict[str, KinematicState]:
        """Build every named state (raises ``SingularSecondaryError`` at a singular q_sv)."""
        return {
            name: KinematicState.build(self.chain, name, s.secondary, s.vicinity)
            for name, s in self.states.items()
        }


# ----------------------------------------------------------------------------- locating


def _format_path(path: Path) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _node_at(root: yaml.Node | None, path: Path, *, key_node: bool = False) -> tuple[yaml.Node | None, Path]:
    """Deepest node along ``path`` and the part of ``path`` that was found.

    With ``key_node``, a path ending in a mapping key gives the key's node (for errors about
    the key itself, such as an unknown key).
    """
    node: yaml.Node | None = root
    found: Path = ()
    for i, part in enumerate(path):
        child = None
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode) and key.value == str(part):
                    child = key if key_node and i == len(path) - 1 else value
                    break
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int) and 0 <= part < len(node.value):
            child = node.value[part]
        if child is None:
            break
        node, found = child, (*found, part)
    return node, found


def _locate(filename: str, root: yaml.Node | None, path: Path, message: str) -> str:
    about_key = message.startswith("unknown") and bool(path) and isinstance(path[-1], str)
    node, _ = _node_at(root, path, key_node=about_key)
    line, col = (node.start_mark.line + 1, node.start_mark.column + 1) if node else (1, 1)
    return f"{filename}:{line}:{col}: {_format_path(path)}: {message}"


def _model_at(model: Any, path: Path) -> Any:
    """The pydantic model class reached by following ``path`` from ``model`` (or None)."""
    current: Any = model
    for part in path:
        if isinstance(current, type) and issubclass(current, BaseModel):
            info = current.model_fields.get(str(part))
            if info is None:
                return None
            current = info.annotation
        else:
            args = typing.get_args(current)
            origin = typing.get_origin(current)
            if origin in (list, dict):
                current = args[-1]
            elif origin in (typing.Union, types.UnionType):
                models = [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]
                if not models:
                    return None
                current = _model_at(models[0], (part,))
            else:
                return None
    while typing.get_origin(current) in (typing.Union, types.UnionType):
        models = [a for a in typing.get_args(current) if isinstance(a, type) and issubclass(a, BaseModel)]
        current = models[0] if models else None
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _pydantic_problems(
    exc: ValidationError, model: type[BaseModel], data: Any, root_path: Path
) -> list[tuple[Path, str]]:
    out: list[tuple[Path, str]] = []
    for err in exc.errors():
        loc: Path = tuple(err["loc"])
        if err["type"] == "extra_forbidden":
            parent = _model_at(model, loc[:-1])
            allowed = known_list(parent.model_fields) if parent is not None else "(unknown)"
            message = f"unknown key {loc[-1]!r}; allowed keys: {allowed}"
        elif err["type"] == "missing":
            message = f"missing required key {loc[-1]!r}"
            loc = loc[:-1]
        else:
            message = str(err["msg"])
        # Union members add their type name to the location; keep the part in the data.
        trimmed: Path = ()
        node: Any = data
        for part in loc:
            in_mapping = isinstance(node, Mapping) and part in node
            in_list = isinstance(node, list) and isinstance(part, int) and part < len(node)
            if in_mapping or in_list:
                node = node[part]
            else:
                break
            trimmed = (*trimmed, part)
        item = ((*root_path, *trimmed), message)
        if item not in out:
            out.append(item)
    return out


# ----------------------------------------------------------------------------- loading


def parse_robot_document(text: str, filename: str = "<string>") -> RobotDocument:
    """Parse the plug-in's sections of the YAML ``text``; raise ``SpecError``."""
    # The framework's loader bounds size, nesting and alias expansion (raises SpecError).
    data, _ = load_yaml(text, filename)
    try:
        root = yaml.compose(text, Loader=YamlLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        problem = getattr(exc, "problem", None) or str(exc)
        raise SpecError([f"{filename}:{line}:{col}: (top level): invalid YAML: {problem}"]) from exc
    if not isinstance(data, dict):
        raise SpecError([_locate(filename, root, (), "a spec file is a mapping")])
    document, problems = robot_document_from_data(data, filename)
    if problems:
        raise SpecError([_locate(filename, root, p, m) for p, m in problems])
    assert document is not None
    return document


def robot_document_from_data(
    data: Mapping[str, Any], filename: str = "<string>"
) -> tuple[RobotDocument | None, list[tuple[Path, str]]]:
    """Validate the ``robot:`` and ``states:`` sections of plain ``data``.

    Returns the document (``None`` when invalid) and the problems as ``(path, message)``.
    """
    if "robot" not in data:
        return None, [((), "missing required section 'robot'")]
    problems: list[tuple[Path, str]] = []
    section: RobotSection | None = None
    try:
        section = RobotSection.model_validate(data["robot"])
    except ValidationError as exc:
        problems += _pydantic_problems(exc, RobotSection, data["robot"], ("robot",))
    if section is not None:
        problems += [(("robot", *p), m) for p, m in chain_problems(section)]
    states: dict[str, StateSpec] = {}
    raw_states = data.get("states") or {}
    if not isinstance(raw_states, dict):
        problems.append((("states",), "states must be a mapping of state name to state"))
        raw_states = {}
    names = [j.name for j in section.joints] if section is not None else []
    for state_name, raw in raw_states.items():
        where: Path = ("states", state_name)
        try:
            state = StateSpec.model_validate(raw)
        except ValidationError as exc:
            problems += _pydantic_problems(exc, StateSpec, raw, where)
            continue
        states[str(state_name)] = state
        if section is None:
            continue
        problems += [((*where, "secondary", *p), m) for p, m in secondary_problems(state.secondary, names)]
        for joint in state.vicinity:
            if joint not in names:
                problems.append(
                    (
                        (*where, "vicinity", joint),
                        f"unknown joint {joint!r}; joints: {known_list(set(names))}",
                    )
                )
    if section is not None and section.initial_secondary is None and not states and not problems:
        problems.append(
            (
                ("robot",),
                "no initial kinematic state: give robot.initial_secondary or at least one entry in states",
            )
        )
    if problems:
        return None, problems
    assert section is not None
    chain = PlanarChain.from_section(section)
    initial = (
        tuple(section.initial_secondary)
        if section.initial_secondary is not None
        else tuple(next(iter(states.values())).secondary)
    )
    name = data.get("name")
    return RobotDocument(filename, str(name) if name is not None else None, chain, initial, states), []


def load_robot_document(path: str | FilePath) -> RobotDocument:
    """Read ``path`` and parse its ``robot:`` and ``states:`` sections; raise ``SpecError``."""
    filename = str(path)
    try:
        text = FilePath(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise SpecError([f"{filename}:1:1: (top level): cannot read file: {exc.strerror}"]) from exc
    return parse_robot_document(text, filename)


def load_robot_section(path: str | FilePath) -> PlanarChain:
    """The :class:`PlanarChain` of the spec file ``path``; raise ``SpecError``."""
    return load_robot_document(path).chain
