"""The Python API example of docs/verification.md works when saved to a file and run
(spawned workers re-import the main module; the example must guard its work)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def _example() -> str:
    text = (ROOT / "docs" / "verification.md").read_text(encoding="utf-8")
    section = text.split("## Python API", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, flags=re.S)
    assert match is not None
    return match.group(1)


def test_the_api_example_runs_as_a_script_with_workers(tmp_path: Path) -> None:
    code = _example()
    assert 'if __name__ == "__main__":' in code and "jobs=4" in code
    script = tmp_path / "campaign.py"
    script.write_text(code.replace("examples=100", "examples=2").replace("jobs=4", "jobs=2"))
    done = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["spec"] == "specs/bouncing_ball.yaml" and report["properties"]
