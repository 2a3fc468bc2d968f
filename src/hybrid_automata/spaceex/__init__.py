"""SpaceEx interoperability: import (``.xml`` + ``.cfg`` -> spec) and export (spec -> ``.xml`` +
``.cfg``). See ``docs/spaceex.md`` for the mapping and what is not supported."""

from __future__ import annotations

from .cfg import Cfg, parse_cfg, read_cfg
from .importer import ImportResult, import_model
from .xml_reader import SpaceExError, parse_model, read_model

__all__ = [
    "Cfg",
    "ImportResult",
    "SpaceExError",
    "import_model",
    "parse_cfg",
    "parse_model",
    "read_cfg",
    "read_model",
]
