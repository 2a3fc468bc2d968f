"""The ``verify:`` section of a spec: what to vary and which properties to check.

.. code-block:: yaml

    verify:
      examples: 50            # hypothesis examples per property (``--examples`` overrides)
      seed: 1                 # reproducible search (``--seed`` overrides)
      vary:
        parameters: {e: [0.5, 0.95]}          # [low, high]: a float range
        initial: {x: [0.5, 3.0]}              # initial values of continuous variables
        plugin: {robot.initial.q2: [0.3, 1.2]}  # dotted paths into the document (plug-ins)
      constants: {E0: "0.5*v**2 + g*x"}       # evaluated once per run at the initial point
      properties:
        - {name: energy, always: "0.5*v**2 + g*x <= E0 + 1e-6"}
        - {name: invariants, invariants: true}
        - {name: position continuous, continuous: [x], tolerance: 1.0e-9}
        - {name: lands, eventually: "x <= 0.01"}
        - {name: few bounces, max_jumps: 5}
        - {name: ends well, termination: [zeno, t_end]}
        - {name: bounces back, stl: "always (x <= 0.01 implies eventually[0, 0.5] (v > 0))"}

A range is a list of exactly two numbers ``[low, high]`` (floats drawn from the closed
interval); any other list, or ``{choices: [...]}``, is a set of choices (drawn with
``sampled_from``). Every name under ``vary.parameters`` must be a parameter of the
automaton, every name under ``vary.initial`` a continuous variable; ``vary.plugin`` keys are
``--set`` dotted paths handed to the spec loader as they are.

Validation is a pydantic v2 model with ``extra="forbid"``; :func:`parse_verify_section`
turns every problem into a ``file:line:column: verify.path: message`` line.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from ..errors import ExpressionError, SpecError, known_list
from ..expressions import parse_condition, parse_expression
from ..trajectory import CAUSES

__all__ = [
    "KINDS",
    "Choices",
    "PropertySpec",
    "Range",
    "ResolutionSpec",
    "Varied",
    "VarySpec",
    "VerifySection",
    "check_names",
    "parse_verify_section",
]

Path = tuple[str | int, ...]

#: The property kinds, i.e. the keys of which each property has exactly one.
KINDS: tuple[str, ...] = (
    "always", "invariants", "continuous", "eventually", "max_jumps", "termination", "stl",
)


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


@dataclass(frozen=True)
class Range:
    """A closed float interval ``[low, high]``."""

    low: float
    high: float

    def to_data(self) -> list[float]:
        return [self.low, self.high]


@dataclass(frozen=True)
class Choices:
    """A finite set of values, drawn in the order given."""

    values: tuple[Any, ...]

    def to_data(self) -> dict[str, list[Any]]:
        return {"choices": list(self.values)}


def _domain(value: Any) -> Range | Choices:
    """``[low, high]`` of two numbers -> :class:`Range`; other lists or ``{choices: [...]}``
    -> :class:`Choices`."""
    if isinstance(value, Range | Choices):
        return value
    if isinstance(value, Mapping):
        if set(value) != {"choices"}:
            raise ValueError(f"expected [low, high], a list of choices or {{choices: [...]}}; got keys "
                             f"{known_list(value)} (allowed: choices)")
        value = value["choices"]
        if not isinstance(value, list) or not value:
            raise ValueError("choices must be a non-empty list")
        return Choices(tuple(_scalar(v) for v in value))
    if not isinstance(value, list) or not value:
        raise ValueError(f"expected [low, high] or a non-empty list of choices, got {value!r}")
    if len(value) == 2 and all(_is_number(v) for v in value):
        low, high = float(value[0]), float(value[1])
        if not (math.isfinite(low) and math.isfinite(high)):
            raise ValueError(f"range bounds must be finite, got [{value[0]!r}, {value[1]!r}]")
        if low > high:
            raise ValueError(f"empty range: low {low:g} > high {high:g}")
        return Range(low, high)
    return Choices(tuple(_scalar(v) for v in value))


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _scalar(v: Any) -> Any:
    if _is_number(v):
        if not math.isfinite(float(v)):
            raise ValueError(f"choice {v!r} is not finite")
        return v
    if isinstance(v, str | bool):
        return v
    raise ValueError(f"a choice must be a number, a string or a boolean, got {v!r}")


class ResolutionSpec(_Model):
    """Where ``always``/``eventually`` are checked on a flow: every integrator point, plus
    ``points`` uniformly spaced points per segment, plus points at most ``max_dt`` apart
    (time units) when given."""

    points: int = Field(default=100, ge=2, le=100_000)
    max_dt: float | None = Field(default=None, gt=0)


class PropertySpec(_Model):
    """One property: a ``name`` and exactly one of the :data:`KINDS` keys.

    ``tolerance`` widens every comparison boundary (``always``, ``eventually``, ``stl``,
    ``invariants``; default 0, 0, 0 and 1e-6) or bounds a jump of a ``continuous`` signal
    (absolute, default 1e-6).
    """

    name: str = Field(min_length=1)
    always: str | None = None
    invariants: Literal[True] | None = None
    continuous: list[str] | None = Field(default=None, min_length=1)
    eventually: str | None = None
    max_jumps: int | None = Field(default=None, ge=0)
    termination: list[str] | None = Field(default=None, min_length=1)
    stl: str | None = Field(default=None, min_length=1)
    resolution: ResolutionSpec | None = None
    tolerance: float | None = Field(default=None, ge=0)
    description: str = ""

    @field_validator("termination")
    @classmethod
    def _causes(cls, v: list[str] | None) -> list[str] | None:
        if v is not None:
            bad = [c for c in v if c not in CAUSES]
            if bad:
                raise ValueError(f"unknown termination cause(s) {', '.join(map(repr, bad))}; "
                                 f"known causes: {known_list(CAUSES)}")
        return v

    @model_validator(mode="after")
    def _one_kind(self) -> PropertySpec:
        given = [k for k in KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            what = f"got {', '.join(given)}" if given else "got none"
            raise ValueError(f"property {self.name!r} needs exactly one of {', '.join(KINDS)}; {what}")
        if self.resolution is not None and given[0] not in ("always", "eventually", "invariants", "stl"):
            raise ValueError(f"property {self.name!r}: resolution applies to always, eventually, "
                             f"invariants and stl, not to {given[0]}")
        if self.tolerance is not None and given[0] in ("max_jumps", "termination"):
            raise ValueError(f"property {self.name!r}: tolerance does not apply to {given[0]}")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in KINDS if getattr(self, k) is not None)


Domain = Annotated[Any, AfterValidator(_domain)]


class VarySpec(_Model):
    """Names to vary, each mapped to ``[low, high]`` or a list of choices."""

    parameters: dict[str, Domain] = Field(default_factory=dict)
    initial: dict[str, Domain] = Field(default_factory=dict)
    plugin: dict[str, Domain] = Field(default_factory=dict)


class VerifySection(_Model):
    """The whole ``verify:`` section."""

    vary: VarySpec = Field(default_factory=VarySpec)
    constants: dict[str, str | float] = Field(default_factory=dict)
    properties: list[PropertySpec] = Field(min_length=1)
    examples: int = Field(default=50, ge=1, le=1_000_000)
    seed: int = 0

    @model_validator(mode="after")
    def _unique(self) -> VerifySection:
        seen: set[str] = set()
        for p in self.properties:
            if p.name in seen:
                raise ValueError(f"duplicate property name {p.name!r}")
            seen.add(p.name)
        return self

    def varied(self) -> list[Varied]:
        """Every varied name in a fixed order: parameters, initial values, plug-in paths."""
        out: list[Varied] = []
        for group in ("parameters", "initial", "plugin"):
            for name, dom in getattr(self.vary, group).items():
                out.append(Varied(group, name, dom))
        return out


@dataclass(frozen=True)
class Varied:
    """One varied name: ``group`` is ``parameters``, ``initial`` or ``plugin``."""

    group: str
    name: str
    domain: Range | Choices


def _loc_path(loc: Iterable[Any]) -> Path:
    return tuple(x for x in loc if isinstance(x, str | int) and not str(x).startswith("function-"))


def parse_verify_section(
    data: Any,
    error: Callable[[Path, str], str],
    *,
    root: Path = ("verify",),
    key_error: Callable[[Path, str], str] | None = None,
) -> VerifySection:
    """Validate ``data`` (the plain value of the ``verify`` key).

    ``error(path, message)`` formats one problem (``LoadedSpec.error``); ``key_error`` the
    same at the position of a mapping key (used for unknown keys). Every problem is collected
    into one :class:`SpecError`.
    """
    try:
        return VerifySection.model_validate(data)
    except ValidationError as exc:
        lines = []
        for err in exc.errors():
            path = root + _loc_path(err["loc"])
            msg = err["msg"]
            fmt = error
            if err["type"] == "extra_forbidden":
                msg = f"unknown key {path[-1]!r}; allowed: {_allowed_at(path[len(root):-1])}"
                fmt = key_error or error
            elif msg.startswith("Value error, "):
                msg = msg[len("Value error, "):]
            lines.append(_safe_error(fmt, path, msg))
        raise SpecError(lines) from None


def _allowed_at(path: Path) -> str:
    model: type[BaseModel] = VerifySection
    for key in path:
        if isinstance(key, int):
            continue
        if model is VerifySection and key == "vary":
            model = VarySpec
        elif model is VerifySection and key == "properties":
            model = PropertySpec
        elif model is PropertySpec and key == "resolution":
            model = ResolutionSpec
    return known_list(model.model_fields)


def _safe_error(error: Callable[[Path, str], str], path: Path, message: str) -> str:
    """``error(path, message)``, falling back to the nearest path the locator knows."""
    for cut in range(len(path), -1, -1):
        try:
            return error(path[:cut], message if cut == len(path) else f"{_dotted(path)}: {message}")
        except (KeyError, IndexError, TypeError, ValueError):
            continue
    return f"{_dotted(path)}: {message}"


def _dotted(path: Path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def check_names(
    section: VerifySection,
    *,
    parameters: Iterable[str],
    variables: Iterable[str],
    namespace: Iterable[str],
    error: Callable[[Path, str], str],
    root: Path = ("verify",),
    locations: Iterable[str] | None = None,
    formula_error: Callable[[Path, int, str], str] | None = None,
) -> None:
    """Check varied names and parse every expression against ``namespace`` (every name the
    automaton knows, including algebraic variables) plus the section's ``constants``; STL
    formulas also against ``locations``. ``formula_error(path, offset, message)`` formats an
    STL syntax error at character ``offset`` of the formula (``file:line:column``).

    Raises one :class:`SpecError` listing every problem.
    """
    from .stl import StlSyntaxError, parse_stl

    params, variables_ = set(parameters), set(variables)
    lines: list[str] = []
    for name in section.vary.parameters:
        if name not in params:
            lines.append(_safe_error(error, (*root, "vary", "parameters", name),
                                     f"unknown parameter {name!r}; known parameters: {known_list(params)}"))
    for name in section.vary.initial:
        if name not in variables_:
            lines.append(_safe_error(error, (*root, "vary", "initial", name),
                                     f"unknown variable {name!r}; known variables: {known_list(variables_)}"))
    known = set(namespace) | variables_ | params
    for cname, text in section.constants.items():
        path = (*root, "constants", cname)
        if cname in known:
            lines.append(_safe_error(error, path, f"constant {cname!r} shadows a name of the automaton"))
            continue
        try:
            parse_expression(text, known, f"constant {cname!r}")
        except ExpressionError as exc:
            lines.append(_safe_error(error, path, str(exc)))
    known |= set(section.constants)
    for i, prop in enumerate(section.properties):
        base = (*root, "properties", i)
        try:
            if prop.always is not None:
                parse_condition(prop.always, known, f"property {prop.name!r}")
            elif prop.eventually is not None:
                parse_condition(prop.eventually, known, f"property {prop.name!r}")
            elif prop.stl is not None:
                try:
                    parse_stl(prop.stl, known, locations, f"property {prop.name!r}")
                except StlSyntaxError as exc:
                    msg = f"property {prop.name!r}: STL formula: {exc}"
                    lines.append(formula_error((*base, "stl"), exc.offset, msg) if formula_error is not None
                                 else _safe_error(error, (*base, "stl"), msg))
            elif prop.continuous is not None:
                for k, text in enumerate(prop.continuous):
                    try:
                        parse_expression(text, known, f"property {prop.name!r}")
                    except ExpressionError as exc:
                        lines.append(_safe_error(error, (*base, "continuous", k), str(exc)))
        except ExpressionError as exc:
            lines.append(_safe_error(error, (*base, prop.kind), str(exc)))
    if lines:
        raise SpecError(lines)
