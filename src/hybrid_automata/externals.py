"""Values the generated code cannot compute, for one location: plug-in signals, plug-in
algebraic variables, callable inputs and implicit algebraic variables, at one point or over
a grid.

At a point each plug-in callable is called once (a :class:`~hybrid_automata.scope.Scope`
caches what it resolves); when every name is a plain signal, the signals are called
directly. Over a grid, a signal with a grid function (``Signal.grid``) is one call; the
others are evaluated point by point. A plug-in's arithmetic failure becomes an
:class:`~hybrid_automata.errors.EvaluationError` naming the callable and the time.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NoReturn

import numpy as np

from .codegen import describe_point
from .errors import EvaluationError
from .model import FloatArray
from .scope import Scope

if TYPE_CHECKING:
    from .runtime import CompiledLocation

__all__ = ["PLUGIN_ERRORS", "ExternalValues", "plugin_error"]

#: Errors a plug-in callable (signal, algebraic variables) may raise on a bad point
#: (``TypeError`` only for a complex value, see :func:`plugin_error`).
PLUGIN_ERRORS: tuple[type[Exception], ...] = (ArithmeticError, ValueError, TypeError)

#: A marker for "not looked up yet".
_UNSET: Any = object()


def plugin_error(location: str, what: str, exc: Exception, t: float) -> Exception:
    """The EvaluationError for a plug-in callable's arithmetic failure at time ``t`` (a
    TypeError that is not about complex numbers is a bug: it is returned unchanged)."""
    if isinstance(exc, TypeError) and "complex" not in str(exc):
        return exc
    point = describe_point(t, [])
    return EvaluationError(
        f"location {location!r}: {what} cannot be evaluated at {point}: {type(exc).__name__}: {exc}",
        expression=what,
        t=t,
        reason=type(exc).__name__,
    )


class ExternalValues:
    """The external names of one :class:`~hybrid_automata.runtime.CompiledLocation`."""

    def __init__(self, loc: CompiledLocation) -> None:
        self.loc = loc
        self._direct: dict[tuple[str, ...], Any] = {}  # the fast path of values(), per names

    def _plain_signal(self, name: str) -> bool:
        """Whether ``name`` resolves to a plug-in signal here (no explicit or plug-in
        algebraic variable, implicit unknown, input or variable of that name)."""
        loc = self.loc
        owner = loc.owner
        if name not in owner.signals or name == "t":
            return False
        alg, implicit = loc._callable_alg, loc._implicit
        return not (
            name in loc._explicit_exprs
            or name in owner.inputs
            or name in owner.var_index
            or (alg is not None and name in alg.names)
            or (implicit is not None and name in implicit.unknowns)
        )

    def call(self, what: str, call: Callable[[], Any], t: float) -> Any:
        """Call a plug-in callable; its arithmetic failures become an EvaluationError."""
        try:
            value = call()
            return value if isinstance(value, np.ndarray | list | tuple) else float(value)
        except PLUGIN_ERRORS as exc:
            self._fail(what, exc, t)

    def _fail(self, what: str, exc: Exception, t: float) -> NoReturn:
        """Raise :func:`plugin_error` for ``exc`` (``exc`` itself when it is a bug)."""
        err = plugin_error(self.loc.name, what, exc, t)
        if err is exc:
            raise exc
        raise err from exc

    def values(self, names: tuple[str, ...], t: float, y: FloatArray) -> list[float]:
        """Values of ``names`` at one point, each plug-in callable called once. When all are
        plain signals they are called directly, without a :class:`Scope` (same values, same
        errors)."""
        direct = self._direct.get(names, _UNSET)
        if direct is _UNSET:
            plain = all(self._plain_signal(n) for n in names)
            signals = self.loc.owner.signals
            direct = self._direct[names] = [(f"signal {n!r}", signals[n]) for n in names] if plain else None
        if direct is None:
            scope = Scope(self.loc, t, y)
            return [scope.get(n) for n in names]
        out = []
        for what, fn in direct:
            try:
                out.append(float(fn(t, y, self.loc.name)))
            except PLUGIN_ERRORS as exc:
                self._fail(what, exc, t)
        return out

    def signal_grid(self, name: str, ts: FloatArray, Y: FloatArray) -> FloatArray | None:
        """Signal ``name`` over a grid (``ts`` (n,), ``Y`` (n_vars, n)) in one call of its
        ``Signal.grid``, or ``None``: the name does not resolve to such a signal here, or the
        call raised or gave a wrong shape or a non-finite value (then evaluate point by point,
        which reports the error where it is)."""
        fn = self.loc.owner.signal_grids.get(name)
        if fn is None or not self._plain_signal(name):
            return None
        try:
            values = np.asarray(fn(ts, Y, self.loc.name), dtype=float)
        except Exception:  # any failure: the point-by-point path reports it properly
            return None
        if values.shape != (len(ts),) or not np.isfinite(values).all():
            return None
        return values

    def grid(self, names: tuple[str, ...], ts: FloatArray, Y: FloatArray) -> list[FloatArray]:
        """Values of ``names`` over a grid: signals with a grid function in one call each
        (:meth:`signal_grid`), the others point by point as :meth:`values`."""
        found: dict[str, FloatArray] = {}
        rest = []
        for name in names:
            values = self.signal_grid(name, ts, Y)
            if values is None:
                rest.append(name)
            else:
                found[name] = values
        if rest:
            left = tuple(rest)
            cols = [self.values(left, float(tt), np.ascontiguousarray(Y[:, j])) for j, tt in enumerate(ts)]
            table = np.array(cols, dtype=float).reshape(len(ts), len(rest)).T
            found.update(zip(rest, table, strict=True))
        return [found[name] for name in names]
