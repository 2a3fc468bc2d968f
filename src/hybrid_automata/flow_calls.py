"""A run's calls of its locations' flows: counted, checked, with typed failures."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence

import numpy as np

from .codegen import VectorFunction
from .discrete import RunStop
from .errors import HybridAutomatonError
from .model import FloatArray
from .runtime import CompiledLocation

__all__ = ["FlowCalls"]

#: ``progress(t)`` is also called every this many flow evaluations (long segments).
_PROGRESS_EVERY = 512

#: What a flow may raise that ends the run as a ``solver_failure``.
_FLOW_ERRORS = (HybridAutomatonError, np.linalg.LinAlgError, ArithmeticError, ValueError, TypeError)

#: Up to this many variables the flow's finiteness is tested on its list of values (a sum),
#: beyond it on the array (a dot product): whichever is cheaper.
_LIST_CHECK_MAX = 8


class FlowCalls:
    """The flows of one run's locations as the simulator and the solver call them.

    Every evaluation is counted (:attr:`evaluations`); a flow that raises, or gives a
    derivative of the wrong shape or not finite, raises the typed
    :class:`~hybrid_automata.discrete.RunStop` (``solver_failure``, ``non_finite``). With
    ``progress``, ``progress(t)`` is called every :data:`_PROGRESS_EVERY` evaluations at a
    later time than the last call's (``t0`` at first).
    """

    def __init__(
        self, variables: Sequence[str], progress: Callable[[float], None] | None, t0: float
    ) -> None:
        self.variables = list(variables)
        self.progress = progress
        #: Flow evaluations so far.
        self.evaluations = 0
        self._progress_t = t0
        self._memo_t: float | None = None
        self._memo_loc: CompiledLocation | None = None
        self._memo_y = b""
        self._memo_dy = np.empty(0)
        self._checked: dict[tuple[str, bool], Callable[[float, FloatArray], FloatArray]] = {}

    def rhs(self, loc: CompiledLocation, t: float, y: FloatArray) -> FloatArray:
        """The flow of ``loc`` at ``(t, y)``, counted, with typed failures. The last point is
        remembered: a slope taken at a segment's start and the solver's first evaluation
        there cost one evaluation."""
        key = y.tobytes()
        if t == self._memo_t and loc is self._memo_loc and key == self._memo_y:
            return self._memo_dy.copy()
        dy = self._flow(loc, t, y)
        self._memo_t, self._memo_loc, self._memo_y, self._memo_dy = t, loc, key, dy
        return dy

    def solver_rhs(self, loc: CompiledLocation) -> Callable[[float, FloatArray], FloatArray]:
        """:meth:`_flow` for the solver's calls: the remembered point is looked at where the
        time matches (the first call is at the segment's start), but the solver's other
        points are not remembered (it never asks twice, and a slope at the stop is taken at
        the root, not at a step)."""
        if self.progress is None:
            return self._checked_flow(loc, solver=True)
        # with a progress callback, every evaluation goes through _flow, which reports
        flow = functools.partial(self._flow, loc)

        def fun(t: float, y: FloatArray) -> FloatArray:
            if t == self._memo_t:  # (rare: the remembered point's full test is rhs's)
                return self.rhs(loc, t, y)
            return flow(t, y)

        return fun

    def _flow(self, loc: CompiledLocation, t: float, y: FloatArray) -> FloatArray:
        """One counted evaluation of ``loc``'s flow, with typed failures."""
        progress = self.progress
        if progress is not None and (self.evaluations + 1) % _PROGRESS_EVERY == 0 and t > self._progress_t:
            self._progress_t = t
            progress(t)
        return self._checked_flow(loc)(t, y)

    def _checked_flow(
        self, loc: CompiledLocation, solver: bool = False
    ) -> Callable[[float, FloatArray], FloatArray]:
        """``loc``'s flow kernel, counted, with typed failures (one function per location).
        With ``solver``, the function :meth:`solver_rhs` gives the solver: the same, but the
        remembered point is looked at where the time matches."""
        checked = self._checked.get((loc.name, solver))
        if checked is not None:
            return checked
        n = len(loc.owner.automaton.variables)
        fn = loc.flow_code
        if fn is not None and n <= _LIST_CHECK_MAX:
            counted = self._code_flow(loc, solver, n, fn)
        else:
            counted = self._kernel_flow(loc, solver)
        self._checked[(loc.name, solver)] = counted
        return counted

    def _code_flow(
        self,
        loc: CompiledLocation,
        solver: bool,
        n: int,
        fn: VectorFunction,
    ) -> Callable[[float, FloatArray], FloatArray]:
        """The counted flow of :meth:`_checked_flow` for generated scalar code, the code
        called in place (one Python call per evaluation: the solver makes hundreds per run).
        The test on its list of values is a sum: cheap, and it may overflow, so the full test
        runs on a sum that is not finite. A failing point is repeated through the function's
        diagnosing :meth:`~hybrid_automata.codegen.VectorFunction.point`, which names the
        expression."""
        raw = fn.raw_code()
        assert raw is not None  # (flow_code gives functions without externals)
        code, index = raw
        array, isfinite = np.array, math.isfinite

        def diagnosed(t: float, y: FloatArray, exc: Exception) -> RunStop:
            try:
                fn.point(t, fn.select(y), ())
            except _FLOW_ERRORS as again:
                exc = again
            return self._flow_failure(loc, t, exc)

        def counted(t: float, y: FloatArray) -> FloatArray:
            if solver and t == self._memo_t:  # (rare: the remembered point's full test is rhs's)
                return self.rhs(loc, t, y)
            self.evaluations += 1
            try:
                vals = code(t, (y if index is None else y[index]).tolist(), ())
                dy: FloatArray = array(vals, dtype=float)
            except RunStop:
                raise
            except _FLOW_ERRORS as exc:
                raise diagnosed(t, y, exc) from None
            if len(vals) != n or not isfinite(sum(vals)):
                self._check_flow(loc, t, y, dy)
            return dy

        return counted

    def _kernel_flow(self, loc: CompiledLocation, solver: bool) -> Callable[[float, FloatArray], FloatArray]:
        """The counted flow of :meth:`_checked_flow` through the location's flow kernel (a
        plug-in's callable, an affine flow, externals, or more than :data:`_LIST_CHECK_MAX`
        variables); the test on the array is a dot product: cheap, and it may overflow."""
        kernel = loc.flow_kernel

        def counted(t: float, y: FloatArray) -> FloatArray:
            if solver and t == self._memo_t:  # (rare: the remembered point's full test is rhs's)
                return self.rhs(loc, t, y)
            self.evaluations += 1
            try:
                dy = kernel(t, y)
            except RunStop:
                raise
            except _FLOW_ERRORS as exc:
                raise self._flow_failure(loc, t, exc) from None
            if dy.shape != y.shape or not math.isfinite(dy.dot(dy)):
                self._check_flow(loc, t, y, dy)
            return dy

        return counted

    @staticmethod
    def _flow_failure(loc: CompiledLocation, t: float, exc: Exception) -> RunStop:
        """The typed stop for a flow that raised ``exc`` at ``t``."""
        if isinstance(exc, HybridAutomatonError):
            prefix = f"location {loc.name!r}: "
            msg = str(exc) if str(exc).startswith(prefix) else prefix + str(exc)
            return RunStop("solver_failure", t, msg)
        return RunStop("solver_failure", t, f"location {loc.name!r}: flow failed at t={t:.12g}: {exc}")

    def _check_flow(self, loc: CompiledLocation, t: float, y: FloatArray, dy: FloatArray) -> None:
        """Raise the typed stop for a derivative of the wrong shape or not finite."""
        if dy.shape != y.shape:
            raise RunStop(
                "solver_failure",
                t,
                f"location {loc.name!r}: flow returned shape {dy.shape}, expected {y.shape}",
            )
        if not np.isfinite(dy).all():
            bad = [v for v, d in zip(self.variables, dy, strict=True) if not math.isfinite(d)]
            raise RunStop(
                "non_finite",
                t,
                f"location {loc.name!r}: derivative of {', '.join(bad)} is not finite at t={t:.12g}",
            )
