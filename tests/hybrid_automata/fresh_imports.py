"""What a piece of code imports when run in a fresh interpreter."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def imported_after(code: str, packages: Iterable[str]) -> list[str]:
    """The modules of ``packages`` (top-level names) in ``sys.modules`` after ``code`` ran in a
    fresh interpreter from the repository's root, sorted. The code's own output is ignored."""
    probe = (
        f"{code}\n"
        "import json as _json, sys as _sys\n"
        f"print(_json.dumps(sorted(m for m in _sys.modules if m.split('.')[0] in {sorted(packages)!r})))"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, check=True)
    found: list[str] = json.loads(out.stdout.strip().splitlines()[-1])
    return found
