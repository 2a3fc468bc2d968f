"""Every relative link and every cited repository path in docs/ and README.md exists."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("**/*.md"))]

#: Markdown links and images: [text](target) / ![alt](target).
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
#: A repository path anywhere in the text, code blocks included (``specs/ball.yaml``,
#: ``src/.../x.py``, ``DESIGN.md``); not when followed by ``:<line>`` (an error-message sample).
CITED = re.compile(r"(?<![\w/.\-])((?:specs|docs|src|tests|benchmarks)/[\w.\-/]*\w|[\w\-]+\.md)(?![\w.\-/])")


def _targets(doc: Path) -> list[tuple[str, Path]]:
    text = doc.read_text(encoding="utf-8")
    out: list[tuple[str, Path]] = []
    for target in LINK.findall(text):
        if re.match(r"^[a-z]+:", target) or target.startswith("#"):
            continue  # a URL or an anchor in the same page
        path = target.split("#", 1)[0]
        out.append((target, (doc.parent / path).resolve()))
    for match in CITED.finditer(text):
        cited = match.group(1)
        if re.match(r":\d", text[match.end():]):
            continue
        base = doc.parent if "/" not in cited and (doc.parent / cited).exists() else ROOT
        out.append((cited, (base / cited).resolve()))
    return out


@pytest.mark.parametrize("doc", DOCS, ids=[str(d.relative_to(ROOT)) for d in DOCS])
def test_every_link_and_cited_path_exists(doc: Path) -> None:
    missing = [shown for shown, path in _targets(doc) if not path.exists()]
    assert not missing, f"{doc.relative_to(ROOT)} cites missing files: {missing}"


def test_the_checker_sees_links_and_citations(tmp_path: Path) -> None:
    doc = tmp_path / "x.md"
    doc.write_text("[a](gone.md) `specs/nope.yaml` [u](https://e.org) [s](#top)\n"
                   "```\nload('specs/in_code.yaml')  # DESIGN.md\nspecs/x.yaml:3:1: sample\n```\n")
    shown = [s for s, path in _targets(doc) if not path.exists()]
    assert shown == ["gone.md", "gone.md", "specs/nope.yaml", "specs/in_code.yaml", "DESIGN.md"]
