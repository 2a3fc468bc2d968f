"""``hybrid reproduce``: plain-text help, and an unwritable ``--out`` rejected before the runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybrid_automata import cli


def test_help_is_plain_text(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        cli.main(["reproduce", "--help"])
    assert done.value.code == 0
    text = capsys.readouterr().out
    assert "summary.json" in text and "--out" in text
    assert "``" not in text and ":func:" not in text and ":mod:" not in text


@pytest.mark.parametrize("where", ["/proc/no-such/results", "{tmp}/file/results"])
def test_unwritable_out_exits_2_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], where: str
) -> None:
    (tmp_path / "file").write_text("")
    out = where.format(tmp=tmp_path)
    assert cli.main(["reproduce", "--out", out, "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert f"--out {out}: " in err and "reproduce:" not in err  # no scenario was started
