"""The errors of the diagram pipeline: a failing Graphviz ``dot``, a missing optional dependency."""

from __future__ import annotations

from .errors import HybridAutomatonError

__all__ = ["GraphvizError", "MissingDependencyError"]


class GraphvizError(HybridAutomatonError):
    """Graphviz ``dot`` failed; ``stderr`` holds its own error output."""

    def __init__(self, message: str, stderr: str = "", returncode: int | None = None) -> None:
        self.stderr = stderr
        self.returncode = returncode
        detail = stderr.strip()
        super().__init__(f"{message}\n{detail}" if detail else message)


class MissingDependencyError(HybridAutomatonError):
    """An optional dependency of the diagram pipeline (pydot, matplotlib) is not installed."""
