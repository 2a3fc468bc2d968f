"""Importing SpaceEx files into loaded specs for the tests."""

from __future__ import annotations

from pathlib import Path

from hybrid_automata.spaceex import import_model, read_cfg, read_model
from hybrid_automata.spec import LoadedSpec, load_spec
from hybrid_automata.spec.write import document_yaml

DATA = Path(__file__).parent / "data"


def import_spec(xml: Path, cfg: Path | None, tmp_path: Path) -> tuple[LoadedSpec, list[str]]:
    result = import_model(read_model(str(xml)), read_cfg(str(cfg)) if cfg else None)
    out = tmp_path / f"{xml.stem}.yaml"
    out.write_text(document_yaml(result.document))
    return load_spec(out), result.notes
