"""Diagrams of hybrid automata as bytes and files: Graphviz ``dot`` or the matplotlib fallback.

The pipeline is ``automaton`` → :func:`hybrid_automata.graph.to_networkx` → :func:`to_pydot`
→ :func:`to_dot` (:mod:`hybrid_automata.render_dot`, with the texts of
:mod:`hybrid_automata.render_labels`) → :func:`run_dot` → :func:`render` →
:func:`write_diagram`. pydot and matplotlib are imported inside the functions that need
them, so the framework imports and simulates without either. This module re-exports the
names of the pipeline.

Detail levels (``detail``):

``"labels"``
    location names on the nodes, label display texts on the edges (the paper's figures);
``"guards"``
    as ``"labels"``, plus each edge's guard in brackets;
``"full"``
    as ``"guards"``, plus each edge's resets (``v := -e*v``) and non-zero priority, and on
    each node its flow (``x' = v``), algebraic variables and invariant (``inv: x >= 0``).

When Graphviz ``dot`` is not on ``PATH``, :func:`render` draws PNG/SVG/PDF with matplotlib
(:func:`draw_matplotlib`, :mod:`hybrid_automata.render_fallback`) and reports a one-line
notice; when ``dot`` fails it raises :class:`GraphvizError` carrying dot's own stderr.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

from .errors import InvalidOptionError, known_list
from .io import atomic_write_bytes
from .render_dot import to_dot, to_pydot
from .render_errors import GraphvizError, MissingDependencyError
from .render_fallback import draw_matplotlib
from .render_labels import DETAILS, check_detail, source_graph
from .render_labels import Source as Source

__all__ = [
    "DETAILS",
    "FORMATS",
    "GraphvizError",
    "MissingDependencyError",
    "dot_executable",
    "draw_matplotlib",
    "format_for_path",
    "render",
    "run_dot",
    "to_dot",
    "to_pydot",
    "write_diagram",
]

#: Output formats (``dot`` is the DOT source itself).
FORMATS: tuple[str, ...] = ("dot", "svg", "png", "pdf")


def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        raise InvalidOptionError(f"unknown diagram format {fmt!r}; known formats: {known_list(FORMATS)}")


# -- Graphviz -------------------------------------------------------------------------------


def dot_executable() -> str | None:
    """The path of Graphviz ``dot`` on ``PATH``, or ``None`` when it is not installed."""
    return shutil.which("dot")


def run_dot(dot_text: str, fmt: str, executable: str | None = None) -> bytes:
    """Lay out and render ``dot_text`` with Graphviz ``dot -T<fmt>``; return the output bytes.

    Raises
    ------
    GraphvizError
        If ``dot`` is not installed, cannot be run, or exits with an error (the message
        carries dot's stderr; so does the ``stderr`` attribute).
    """
    _check_format(fmt)
    exe = executable or dot_executable()
    if exe is None:
        raise GraphvizError("Graphviz 'dot' is not installed (not found on PATH)")
    try:
        proc = subprocess.run(
            [exe, f"-T{fmt}"], input=dot_text.encode("utf-8"), capture_output=True, check=False
        )
    except OSError as exc:
        raise GraphvizError(f"could not run Graphviz {exe!r}: {exc}") from exc
    stderr = proc.stderr.decode("utf-8", errors="replace")
    if proc.returncode != 0:
        raise GraphvizError(
            f"Graphviz 'dot -T{fmt}' failed with exit code {proc.returncode}:", stderr, proc.returncode
        )
    if not proc.stdout:
        raise GraphvizError(f"Graphviz 'dot -T{fmt}' produced no output:", stderr, proc.returncode)
    return bytes(proc.stdout)


# -- front ends -----------------------------------------------------------------------------


def _notice(message: str) -> None:
    print(message, file=sys.stderr)


def render(
    source: Source,
    fmt: str = "svg",
    detail: str = "labels",
    *,
    fallback: bool = True,
    notify: Callable[[str], None] | None = None,
) -> bytes:
    """The diagram as bytes in ``fmt`` (``dot``, ``svg``, ``png`` or ``pdf``).

    ``dot`` is the DOT text (UTF-8). Other formats run Graphviz ``dot``; when it is not on
    ``PATH`` and ``fallback`` is true, matplotlib draws the picture instead and ``notify``
    (default: print to stderr) receives a one-line notice.

    Raises
    ------
    GraphvizError
        If ``dot`` fails (with its stderr), or is missing and ``fallback`` is false.
    InvalidOptionError
        For an unknown format or detail level.
    """
    _check_format(fmt)
    check_detail(detail)
    graph = source_graph(source)
    text = to_dot(graph, detail)
    if fmt == "dot":
        return text.encode("utf-8")
    exe = dot_executable()
    if exe is None and fallback:
        (notify or _notice)(
            f"hybrid: notice: Graphviz 'dot' not found on PATH; drawing the {fmt.upper()} with matplotlib "
            "instead (install Graphviz for the proper layout)"
        )
        return draw_matplotlib(graph, fmt, detail)
    return run_dot(text, fmt, exe)


def format_for_path(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """The output format: ``fmt`` when given, else the extension of ``path`` (``-``: dot).

    Raises
    ------
    InvalidOptionError
        If the format is unknown or cannot be told from the extension.
    """
    if fmt is not None:
        _check_format(fmt)
        return fmt
    if str(path) == "-":
        return "dot"
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix == "gv":
        return "dot"
    if suffix not in FORMATS:
        raise InvalidOptionError(
            f"cannot tell the diagram format of {str(path)!r} from its extension; use one of "
            f"{', '.join('.' + f for f in FORMATS)} or --format {{{','.join(FORMATS)}}}"
        )
    return suffix


def write_diagram(
    source: Source,
    path: str | os.PathLike[str],
    fmt: str | None = None,
    detail: str = "labels",
    *,
    fallback: bool = True,
    notify: Callable[[str], None] | None = None,
) -> str:
    """Render the diagram and write it to ``path`` atomically; return the format used.

    The format follows ``fmt`` or the extension of ``path`` (:func:`format_for_path`).
    Nothing is written when rendering fails.
    """
    chosen = format_for_path(path, fmt)
    data = render(source, chosen, detail, fallback=fallback, notify=notify)
    atomic_write_bytes(path, data)
    return chosen
