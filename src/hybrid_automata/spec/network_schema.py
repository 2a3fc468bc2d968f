"""Pydantic models of the network sections of a spec: ``components:`` and ``network:``.

``components`` maps a template name to its variables, labels, parameters (with optional
defaults), locations and edges (expressions in the template's own names); ``network`` maps an
instance name to ``{component, bind, constants}``. See ``docs/spec-format.md`` (Networks).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictInt, StrictStr

from .primitives import ConditionText, ExprText, Name, Number

__all__ = ["ComponentEdgeSpec", "ComponentLocationSpec", "ComponentSpec", "InstanceSpec"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ComponentLocationSpec(_Strict):
    """A template location: flows of the variables the component controls, its invariant."""

    flow: dict[Name, ExprText] = Field(default_factory=dict, description="variable -> derivative")
    invariant: ConditionText = True
    urgent: StrictBool = Field(default=False, description="no time may pass in this location")
    algebraic: dict[Name, ExprText] = Field(
        default_factory=dict, description="explicit algebraic variables (network names)"
    )
    description: StrictStr = ""


class ComponentEdgeSpec(_Strict):
    """A template edge (labels synchronise with every other component that has the label)."""

    source: Name
    target: Name
    label: Name | None = None
    guard: ConditionText = True
    reset: dict[Name, ExprText] = Field(default_factory=dict)
    priority: StrictInt = 0
    urgency: Literal["urgent", "forced"] | None = None


class ComponentSpec(_Strict):
    """A template automaton."""

    variables: list[Name] = Field(default_factory=list)
    labels: list[Name] = Field(default_factory=list)
    parameters: dict[Name, Number | None] = Field(
        default_factory=dict, description="parameter -> default value (null: each instance gives it)"
    )
    locations: dict[Name, ComponentLocationSpec]
    edges: list[ComponentEdgeSpec] = Field(default_factory=list)
    description: StrictStr = ""


class InstanceSpec(_Strict):
    """An instance of a component: renaming of its variables, labels and parameters."""

    component: Name
    bind: dict[Name, Name] = Field(
        default_factory=dict, description="template name -> network name (unbound: <instance>_<name>)"
    )
    constants: dict[Name, Number] = Field(default_factory=dict, description="per-instance parameter values")
