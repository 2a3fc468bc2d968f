"""Running the installed ``hybrid`` command in a subprocess."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
SPECS = ROOT / "specs"
SHIPPED = ["bouncing_ball", "thermostat", "water_tanks"]


def hybrid(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    exe = shutil.which("hybrid")
    cmd = [exe] if exe else [sys.executable, "-m", "hybrid_automata.cli"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, cwd=cwd or ROOT, timeout=300)
