"""The framework never imports the robot plug-in."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import hybrid_automata

PLUGIN = "singularity_avoidance"
PACKAGE_DIR = Path(hybrid_automata.__file__).resolve().parent

SCRIPT = f"""
import importlib, json, pkgutil, sys
import hybrid_automata
names = ["hybrid_automata"]
for info in pkgutil.walk_packages(hybrid_automata.__path__, "hybrid_automata."):
    names.append(info.name)
for name in names:
    importlib.import_module(name)
print(json.dumps({{"modules": names,
                  "leaked": sorted(m for m in sys.modules if m.split(".")[0] == {PLUGIN!r})}}))
"""


def test_importing_every_framework_module_does_not_import_the_plugin() -> None:
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert "hybrid_automata.simulate" in result["modules"]
    assert "hybrid_automata.expressions" in result["modules"]
    assert result["leaked"] == []


def test_no_framework_file_mentions_the_plugin() -> None:
    files = [
        p
        for p in PACKAGE_DIR.rglob("*")
        if p.is_file() and p.suffix in {".py", ".json", ".yaml", ".txt", ".typed"}
    ]
    assert any(p.name == "simulate.py" for p in files)
    offenders = [str(p.relative_to(PACKAGE_DIR)) for p in files if PLUGIN in p.read_text(encoding="utf-8")]
    assert offenders == []
