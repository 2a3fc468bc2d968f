"""YAML spec files: loading with positions, validation, JSON Schema, ``--set`` overrides.

>>> from hybrid_automata.spec import load_spec            # doctest: +SKIP
>>> spec = load_spec("specs/bouncing_ball.yaml", overrides={"e": "0.7"})  # doctest: +SKIP
>>> spec.automaton.parameters["e"], spec.options.t_end     # doctest: +SKIP
(0.7, 10.0)

The format is documented in ``docs/spec-format.md``; its JSON Schema is
:func:`spec_json_schema` (shipped as ``spec.schema.json``).
"""

from __future__ import annotations

from .build import LoadedSpec, load_spec
from .overrides import apply_overrides
from .schema import SCHEMA_FILE, SpecDocument, schema_text, spec_json_schema
from .yaml_source import SourceMap, format_path, load_yaml

__all__ = [
    "SCHEMA_FILE",
    "LoadedSpec",
    "SourceMap",
    "SpecDocument",
    "apply_overrides",
    "format_path",
    "load_spec",
    "load_yaml",
    "schema_text",
    "spec_json_schema",
]
