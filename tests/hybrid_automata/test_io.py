"""Output files: atomic replacement, symlinks followed, devices and FIFOs written through,
paths checked before the work, several outputs committed all or none."""

from __future__ import annotations

import os
import stat
import threading
from pathlib import Path

import pytest

from hybrid_automata.errors import HybridAutomatonError, OutputError
from hybrid_automata.io import (
    StagedOutputs,
    atomic_path,
    atomic_write_text,
    check_output_dir,
    check_outputs,
    output_problem,
)


def test_atomic_write_replaces_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    target.write_text("old")
    atomic_write_text(target, "new")
    assert target.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_a_failing_writer_keeps_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "a.png"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path
        tmp.write_text("partial")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.png"]


def test_a_symlink_is_followed_and_its_target_replaced(tmp_path: Path) -> None:
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    atomic_write_text(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text() == "new"


def test_dev_null_is_written_through_not_replaced() -> None:
    before = os.stat("/dev/null")
    atomic_write_text("/dev/null", "discarded")
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_ino == before.st_ino


def test_a_fifo_is_written_through(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    atomic_write_text(fifo, "through the pipe")
    reader.join(timeout=30)
    assert received == [b"through the pipe"]
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_output_problem_names_the_reason(tmp_path: Path) -> None:
    assert output_problem("-") is None
    assert output_problem(tmp_path / "new" / "deeper" / "x.json") is None  # directories are created
    assert output_problem(tmp_path) == "is a directory"
    (tmp_path / "file").write_text("")
    assert "not a directory" in str(output_problem(tmp_path / "file" / "x.json"))
    assert output_problem("/proc/no-such/x.json") is not None
    assert output_problem("/dev/null") is None
    assert [p.name for p in tmp_path.iterdir()] == ["file"]  # the probes left nothing


def test_check_outputs_lists_every_problem_with_the_users_paths(tmp_path: Path) -> None:
    with pytest.raises(OutputError) as info:
        check_outputs([("--json", str(tmp_path)), ("--csv", None), ("--plot", "/proc/nope/x.png")])
    message = str(info.value)
    assert f"--json {tmp_path}: cannot write: is a directory" in message
    assert "--plot /proc/nope/x.png: cannot write" in message
    assert isinstance(info.value, HybridAutomatonError) and isinstance(info.value, OSError)
    with pytest.raises(OutputError, match="both write to standard output"):
        check_outputs([("--json", "-"), ("--csv", "-")])


def test_check_output_dir(tmp_path: Path) -> None:
    check_output_dir("--out", tmp_path / "new")
    assert not (tmp_path / "new").exists()
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputError, match=r"--out .*f: exists and is not a directory"):
        check_output_dir("--out", tmp_path / "f")
    with pytest.raises(OutputError, match="--out /proc/nope/x: cannot write"):
        check_output_dir("--out", "/proc/nope/x")


def test_staged_outputs_commit_all_or_none(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError), StagedOutputs() as out:
        out.write_text(tmp_path / "a.json", "{}")
        out.path(tmp_path / "b.png").write_bytes(b"png")
        raise RuntimeError("the second writer failed")
    assert list(tmp_path.iterdir()) == []
    with StagedOutputs() as out:
        out.write_text(tmp_path / "a.json", "{}")
        out.path(tmp_path / "b.png").write_bytes(b"png")
        assert not (tmp_path / "a.json").exists()  # nothing visible before the commit
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.png"]


def test_an_unwritable_staged_output_names_the_users_path(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("")
    bad = tmp_path / "file" / "x.json"
    with pytest.raises(OutputError, match=f"cannot write {bad}: "), StagedOutputs() as out:
        out.write_text(tmp_path / "ok.json", "{}")
        out.write_text(bad, "{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
