"""Safe file output: check paths before the work, stage every output, commit them together.

* A regular file (or a new path) is written to a temporary file beside it and renamed over
  it, so an interrupted or failing writer never leaves a half-written file.
* A symbolic link is followed: its target is replaced atomically, the link stays.
* Anything that is not a regular file (``/dev/null``, a FIFO, a terminal) is written
  through: opened and written, never replaced by a regular file.
* :func:`check_outputs` tells, before a command starts its work, whether every output path
  can be written; :class:`StagedOutputs` writes several outputs so that either all of them
  appear or none does.

Errors are :class:`~hybrid_automata.errors.OutputError` (also an ``OSError``) naming the
path the user gave, never a temporary file; the CLI exits 2 on them.
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import stat
import tempfile
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from .errors import OutputError

__all__ = [
    "StagedOutputs",
    "atomic_path",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_output_dir",
    "check_outputs",
    "json_safe",
    "output_problem",
    "write_with",
]

PathLike = str | os.PathLike[str]


def _resolve(target: Path) -> Path:
    """``target`` with symbolic links followed (a dangling link: the path it names)."""
    return Path(os.path.realpath(target)) if target.is_symlink() else target


def _is_special(path: Path) -> bool:
    """Whether ``path`` exists and is neither a regular file nor a directory (device, FIFO...)."""
    try:
        mode = path.stat().st_mode
    except OSError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _existing_ancestor(directory: Path) -> Path:
    current = directory.absolute()
    while not current.exists() and current != current.parent:
        current = current.parent
    return current


def output_problem(path: PathLike) -> str | None:
    """Why ``path`` cannot be written as an output file, or ``None`` when it can.

    ``-`` (standard output) is always fine. The check probes the target directory with a
    temporary file (removed at once), so it answers for the real file system and user.
    """
    if os.fspath(path) == "-":
        return None
    real = _resolve(Path(path))
    if real.is_dir():
        return "is a directory"
    if _is_special(real):
        return None if os.access(real, os.W_OK) else "permission denied"
    parent = real.parent if str(real.parent) else Path(".")
    ancestor = _existing_ancestor(parent)
    if not ancestor.is_dir():
        return f"{ancestor} is not a directory"
    try:
        if ancestor == parent.absolute():
            fd, probe = tempfile.mkstemp(prefix=".hybrid-probe-", dir=parent)
            os.close(fd)
            os.unlink(probe)
        else:
            os.rmdir(tempfile.mkdtemp(prefix=".hybrid-probe-", dir=ancestor))
    except OSError as exc:
        return _reason(exc)
    return None


def check_outputs(outputs: Iterable[tuple[str, PathLike | None]]) -> None:
    """Raise one :class:`OutputError` listing every ``(option, path)`` that cannot be written
    (``None`` paths are skipped); two outputs on standard output are an error too."""
    problems: list[str] = []
    to_stdout = [opt for opt, p in outputs if p is not None and os.fspath(p) == "-"]
    if len(to_stdout) > 1:
        problems.append(f"{' and '.join(to_stdout)} both write to standard output ('-'); choose one")
    for option, path in outputs:
        if path is None:
            continue
        problem = output_problem(path)
        if problem is not None:
            problems.append(f"{option} {os.fspath(path)}: cannot write: {problem}")
    if problems:
        raise OutputError("; ".join(problems))


def check_output_dir(option: str, path: PathLike) -> None:
    """Raise :class:`OutputError` unless ``path`` is (or can be created as) a writable directory."""
    directory = Path(path)
    if directory.exists() and not directory.is_dir():
        raise OutputError(f"{option} {os.fspath(path)}: exists and is not a directory")
    ancestor = _existing_ancestor(directory)
    problem = None if ancestor.is_dir() else f"{ancestor} is not a directory"
    if problem is None:
        try:
            os.rmdir(tempfile.mkdtemp(prefix=".hybrid-probe-", dir=ancestor))
        except OSError as exc:
            problem = _reason(exc)
    if problem is not None:
        raise OutputError(f"{option} {os.fspath(path)}: cannot write: {problem}")


@dataclass
class _Staged:
    shown: str  # the path the user gave
    target: Path  # symlinks followed
    tmp: Path
    through: bool  # write through (not a regular file)


class StagedOutputs:
    """Outputs written to temporary files and committed together.

    >>> with StagedOutputs() as out:                    # doctest: +SKIP
    ...     out.write_text("run.json", text)
    ...     plot(trajectory, out.path("run.png"))

    On a normal exit every output is moved into place (:meth:`commit`); on an exception
    none is and the temporary files are removed.
    """

    def __init__(self) -> None:
        self._staged: list[_Staged] = []
        self._scratch: Path | None = None

    def path(self, path: PathLike, suffix: str | None = None) -> Path:
        """A temporary path to write the output ``path`` to (same extension, or ``suffix``)."""
        shown = os.fspath(path)
        target = _resolve(Path(path))
        ext = suffix if suffix is not None else target.suffix
        through = _is_special(target)
        try:
            if through:
                if self._scratch is None:
                    self._scratch = Path(tempfile.mkdtemp(prefix="hybrid-out-"))
                tmp = self._scratch / f"{len(self._staged)}{ext}"
                tmp.touch()
            else:
                directory = target.parent if str(target.parent) else Path(".")
                directory.mkdir(parents=True, exist_ok=True)
                fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=ext, dir=directory)
                os.close(fd)
                tmp = Path(name)
        except OSError as exc:
            raise OutputError(f"cannot write {shown}: {_reason(exc)}") from exc
        self._staged.append(_Staged(shown, target, tmp, through))
        return tmp

    def write_bytes(self, path: PathLike, data: bytes) -> None:
        tmp = self.path(path)
        try:
            tmp.write_bytes(data)
        except OSError as exc:
            raise OutputError(f"cannot write {os.fspath(path)}: {_reason(exc)}") from exc

    def write_text(self, path: PathLike, text: str, encoding: str = "utf-8") -> None:
        self.write_bytes(path, text.encode(encoding))

    def commit(self) -> None:
        """Move every staged output into place (write through for non-regular targets)."""
        try:
            for item in self._staged:
                try:
                    if item.through:
                        with open(item.tmp, "rb") as src, open(item.target, "wb") as dst:
                            shutil.copyfileobj(src, dst)
                    else:
                        _set_mode(item.tmp, item.target)
                        os.replace(item.tmp, item.target)
                except OSError as exc:
                    raise OutputError(f"cannot write {item.shown}: {_reason(exc)}") from exc
        finally:
            self.discard()

    def discard(self) -> None:
        """Remove the temporary files of every output not committed."""
        for item in self._staged:
            with contextlib.suppress(OSError):
                item.tmp.unlink()
        self._staged.clear()
        if self._scratch is not None:
            shutil.rmtree(self._scratch, ignore_errors=True)
            self._scratch = None

    def __enter__(self) -> StagedOutputs:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if kind is None:
            self.commit()
        else:
            self.discard()


@contextlib.contextmanager
def atomic_path(path: PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path for the output ``path``; on success move it into place.

    Use it for writers that want a file name (e.g. ``matplotlib.savefig``). The temporary
    file keeps the target's extension (or ``suffix``) so format detection by suffix works. On
    error the temporary file is removed and the target is left as it was. Symlinks and
    non-regular targets are handled as described in the module docstring.
    """
    with StagedOutputs() as out:
        yield out.path(path, suffix)


def _set_mode(tmp: Path, target: Path) -> None:
    """Give the new file the target's mode, or the umask default (mkstemp makes it 0600)."""
    try:
        mode = target.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    with contextlib.suppress(OSError):
        os.chmod(tmp, mode)


def atomic_write_bytes(path: PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with StagedOutputs() as out:
        out.write_bytes(path, data)


def atomic_write_text(path: PathLike, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode(encoding))


def write_with(path: PathLike, writer: Callable[[Path], None]) -> None:
    """Call ``writer(tmp_path)`` and move the result to ``path`` atomically."""
    with atomic_path(path) as tmp:
        writer(tmp)


def json_safe(obj: Any) -> Any:
    """``obj`` with non-finite floats replaced by their text (``"nan"``, ``"inf"``), so that
    ``json.dumps(..., allow_nan=False)`` writes standard JSON; dicts, lists and tuples are
    converted recursively."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    return obj
