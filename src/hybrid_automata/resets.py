"""An automaton's resets, compiled: each edge's assignments as one generated function of
the state before the jump."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from .codegen import Output, VectorFunction
from .errors import SimulationError
from .model import CallableReset, FloatArray

if TYPE_CHECKING:
    from .runtime import CompiledAutomaton

__all__ = ["CompiledResets"]


class CompiledResets:
    """The resets of ``owner``'s edges (a :class:`~hybrid_automata.runtime.CompiledAutomaton`):
    expression resets compiled per edge on first use, in the source location's functions,
    plug-in resets (:class:`~hybrid_automata.model.CallableReset`) called as they are."""

    def __init__(self, owner: CompiledAutomaton) -> None:
        self.owner = owner
        self._compiled: dict[int, tuple[tuple[int, ...], VectorFunction]] = {}
        self._kernels: dict[int, Callable[[float, FloatArray], FloatArray] | None] = {}

    def apply(self, edge_index: int, t: float, y: FloatArray) -> FloatArray:
        """State after firing edge ``edge_index`` from ``(t, y)``; unassigned variables keep
        their value, and every assignment reads the state before the jump."""
        edge = self.owner.automaton.edges[edge_index]
        if isinstance(edge.reset, CallableReset):
            out = np.asarray(edge.reset.fn(t, y.copy()), dtype=float)
            if out.shape != y.shape:
                raise SimulationError(
                    f"edge {edge_index}: plug-in reset returned shape {out.shape}, expected {y.shape}"
                )
            return out
        if edge_index not in self._kernels:
            self._kernels[edge_index] = _reset_kernel(*self._function(edge_index))
        fast = self._kernels[edge_index]
        if fast is not None:
            try:
                return fast(float(t), y)
            except (ArithmeticError, ValueError, TypeError):
                pass  # the full evaluation below reports it
        indices, fn = self._function(edge_index)
        new = np.array(y, dtype=float)
        if indices:
            new[list(indices)] = self.owner.locations[edge.source].functions.evaluate(fn, float(t), y)
        return new

    def _function(self, edge_index: int) -> tuple[tuple[int, ...], VectorFunction]:
        """The assigned variables' indices and their compiled expressions (built once)."""
        compiled = self._compiled.get(edge_index)
        if compiled is None:
            edge = self.owner.automaton.edges[edge_index]
            assert not isinstance(edge.reset, CallableReset)
            compiled = self._compiled[edge_index] = (
                tuple(self.owner.var_index[v] for v in edge.reset),
                self.owner.locations[edge.source].functions.vector(
                    [
                        Output(f"reset of {v!r}", e.text, e.substitute(self.owner.automaton.parameters))
                        for v, e in edge.reset.items()
                    ],
                    f"edge {edge_index} ({edge.source} -> {edge.target})",
                ),
            )
        return compiled


def _reset_kernel(
    indices: tuple[int, ...], fn: VectorFunction
) -> Callable[[float, FloatArray], FloatArray] | None:
    """A reset's assignments as one bare function of ``(t, y)`` (its generated code called
    directly; arithmetic errors raise as they are), or ``None`` when they read externals."""
    values_at = fn.state_kernel()
    if values_at is None:
        return None
    targets = list(indices)
    if not targets:  # no assignment: every variable keeps its value

        def keep(t: float, y: FloatArray) -> FloatArray:
            return np.array(y, dtype=float)

        return keep

    def reset(t: float, y: FloatArray) -> FloatArray:
        new = np.array(y, dtype=float)
        for i, v in zip(targets, values_at(t, y), strict=True):
            new[i] = v
        return new

    return reset
