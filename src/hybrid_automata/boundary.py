"""Truth of condition atoms at one instant: scale-aware boundary bands and spent surfaces.

An atom ``s >= 0`` (``ge``), ``s > 0`` (``gt``), ``s == 0`` (``eq``) or ``s != 0`` (``ne``) is
*on its boundary* at a point when ``|s| <= band``, with the scale-aware band

    band = event_tol * (1 + sum_a |ds/da| * (1 + |a|))

summed over the names ``a`` that ``s`` uses (state variables, ``t``, inputs, algebraic
variables, signals), derivatives taken symbolically once per atom. So the band grows with
the size of the atom's terms: ``x1*x2`` with ``|x2| = 1800`` near ``x1 = 0`` has a band of
about ``1.8e-6 * event_tol / 1e-9``, while ``x`` alone keeps ``~2 * event_tol``.

At an instant (see docs/semantics.md, "Enabledness at an instant"):

* non-strict atoms (``ge``, ``eq``) are *closed*: on their boundary they hold;
* strict atoms (``gt``, ``ne``) hold when they hold *just after* along the flow;
* a *spent surface* -- the boundary of an atom that a jump at this same instant relied on --
  is judged just after along the flow, whatever the atom's kind: a wall that was just
  crossed is not crossed back at the same instant unless the flow really goes back.

An atom is *stationary* on its boundary when its slope along the flow is within the band (per
unit time); stationary ``ge`` atoms count as true just after, stationary ``gt`` as false.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import sympy

from .errors import HybridAutomatonError
from .expressions import Atom, Expression
from .model import FloatArray
from .runtime import CompiledExpression, CompiledLocation, Scope

__all__ = ["AtomScales", "BoundaryError", "PointView", "atoms_ahead", "probe_step", "surface_key"]

#: Relative probe step of the one-sided finite difference that gives an atom's slope.
SLOPE_STEP = 1e-5

#: Relative time resolution: crossings closer than this to the current instant are at it.
_TIME_RESOLUTION = 1e-12


_SURFACE_KEYS: dict[str, str] = {}


def surface_key(atom: Atom) -> str:
    """A name for the surface ``s = 0`` of ``atom``, the same for ``s`` and ``-s``."""
    key = _SURFACE_KEYS.get(atom.s.text)
    if key is None:
        a, b = str(atom.s.sym), str(-atom.s.sym)
        key = _SURFACE_KEYS[atom.s.text] = a if a <= b else b
    return key


def probe_step(t: float) -> float:
    """The probe step ``h`` of the one-sided finite difference of a slope at time ``t``."""
    return SLOPE_STEP * max(1.0, abs(t))


def atoms_ahead(loc: CompiledLocation, t: float, y: FloatArray, dy: FloatArray) -> list[float]:
    """All of ``loc``'s atom values one probe step ahead along the tangent ``dy`` (an empty
    list when some atom cannot be evaluated there)."""
    h = probe_step(t)
    try:
        return list(loc.functions.atom_list(t + h, y + h * dy))
    except (ArithmeticError, ValueError, TypeError, HybridAutomatonError):
        return []


class AtomScales:
    """Compiles, once per atom, the scale ``sum_a |ds/da| * (1 + |a|)`` of its band."""

    def __init__(self, parameters: dict[str, float]) -> None:
        self._parameters = parameters
        self._compiled: dict[str, CompiledExpression | None] = {}

    def scale(self, atom: Atom, scope: Scope) -> float:
        key = atom.s.text
        if key not in self._compiled:
            self._compiled[key] = self._compile(atom)
        ce = self._compiled[key]
        if ce is None:
            return self._fallback(atom, scope)
        try:
            value = ce(scope)
        except (ArithmeticError, ValueError, TypeError, HybridAutomatonError):
            return self._fallback(atom, scope)
        return value if math.isfinite(value) else self._fallback(atom, scope)

    def _compile(self, atom: Atom) -> CompiledExpression | None:
        try:
            expr = atom.s.substitute(self._parameters)
            terms = [
                sympy.Abs(sympy.diff(expr, a)) * (1 + sympy.Abs(a))
                for a in sorted(expr.free_symbols, key=str)
            ]
            total = sympy.Add(*terms) if terms else sympy.Integer(0)
            total = total.replace(sympy.DiracDelta, lambda *_: sympy.Integer(0))
            return CompiledExpression(Expression(f"scale of {atom.text}", total), {})
        except Exception:  # sympy may refuse to differentiate: use the fallback
            return None

    @staticmethod
    def _fallback(atom: Atom, scope: Scope) -> float:
        """Sum of ``1 + |a|`` over the atom's names: a crude but finite scale."""
        total = 0.0
        for name in atom.s.names:
            try:
                v = abs(scope.get(name))
            except (ArithmeticError, ValueError, TypeError, HybridAutomatonError):
                continue
            if math.isfinite(v):
                total += 1.0 + v
        return total


class PointView:
    """Atom values, bands, slopes and truths at one point ``(t, y)`` of one location.

    ``rhs(loc, t, y)`` gives the flow (for slopes) unless ``tangent`` (``dy/dt`` along the
    computed solution through this point) is given; ``spent`` holds the surface keys that a
    jump at this instant relied on. Every quantity is computed at most once.
    """

    def __init__(
        self,
        loc: CompiledLocation,
        t: float,
        y: FloatArray,
        *,
        event_tol: float,
        scales: AtomScales,
        rhs: Callable[[CompiledLocation, float, FloatArray], FloatArray],
        spent: frozenset[str] | set[str] = frozenset(),
        tangent: FloatArray | None = None,
    ) -> None:
        self.loc = loc
        self._fns = loc.functions
        self.t = t
        self.y = y
        self.scope = Scope(loc, t, y)
        self.event_tol = event_tol
        self._scales = scales
        self._rhs = rhs
        self.spent = spent
        self._dy: FloatArray | None = tangent
        self._s: dict[str, float] = {}
        self._band: dict[str, float] = {}
        self._slope: dict[str, float] = {}
        self._scale_row: list[float] | None = None
        self._ahead_row: list[float] | None = None
        self._exact_row: list[float] | None = None
        self._row: list[float] | None = None

    def share_point(self, other: PointView) -> None:
        """Use what ``other`` (a view of the same location at the same ``(t, y)`` along the
        same flow, with other spent surfaces) has computed and will compute: values, bands
        and slopes do not depend on the spent surfaces, only the truths do."""
        self.scope = other.scope
        self._s, self._band, self._slope = other._s, other._band, other._slope
        if self._dy is None:
            self._dy = other._dy
        self._scale_row, self._ahead_row = other._scale_row, other._ahead_row
        self._exact_row, self._row = other._exact_row, other._row

    # -- raw quantities -------------------------------------------------------------------
    def _slot(self, atom: Atom) -> int | None:
        fns = self._fns
        slot = fns._slot_by_id.get(id(atom))
        return slot if slot is not None else fns.find_slot(atom)

    def value(self, atom: Atom) -> float:
        """The signed function ``s`` of ``atom`` here; :class:`BoundaryError` if undefined."""
        key = atom.s.text
        s = self._s.get(key)
        if s is None:
            try:
                slot = self._slot(atom)
                if slot is not None:  # the location's atoms: one row for all of them
                    if self._row is None:
                        self._row = self._fns.atom_list(self.t, self.y)  # (read only)
                    s = float(self._row[slot])
                else:
                    s = float(self.loc.atom_value(atom, self.t, self.y, self.scope))
            except HybridAutomatonError as exc:  # the runtime's message names the expression and point
                raise BoundaryError(str(exc)) from None
            except (ArithmeticError, ValueError, TypeError) as exc:
                raise BoundaryError(
                    f"condition {atom.text!r} cannot be evaluated at t={self.t:.12g} "
                    f"in location {self.loc.name!r}: {exc}"
                ) from None
            if not math.isfinite(s):
                raise BoundaryError(
                    f"condition {atom.text!r} is not finite at t={self.t:.12g} in location {self.loc.name!r}"
                )
            self._s[key] = s
        return s

    def band(self, atom: Atom) -> float:
        key = atom.s.text
        b = self._band.get(key)
        if b is None:
            slot = self._slot(atom)
            if slot is not None and self._scale_row is None:
                self._scale_row = self._fns.scale_list(self.t, self.y) or []
            if slot is not None and self._scale_row:
                scale = self._scale_row[slot]
            else:
                scale = self._scales.scale(atom, self.scope)
            b = self.event_tol * (1.0 + scale)
            self._band[key] = b
        return b

    def on_boundary(self, atom: Atom) -> bool:
        return abs(self.value(atom)) <= self.band(atom)

    def flow(self) -> FloatArray:
        """The tangent here: the given one, else the location's flow (evaluated once)."""
        if self._dy is None:
            self._dy = self._rhs(self.loc, self.t, self.y)
        return self._dy

    def slope(self, atom: Atom) -> float:
        """``ds/dt`` along the location's flow: the one-sided finite difference over the probe
        step, in closed form (``c . dy + e``, the same number up to rounding) for an affine
        atom of the location."""
        key = atom.s.text
        d = self._slope.get(key)
        if d is None:
            dy = self.flow()
            h = probe_step(self.t)
            slot = self._slot(atom)
            mask = self._fns.affine_mask if slot is not None else None
            if slot is not None and mask is not None and mask[slot]:  # the difference in closed form
                if self._exact_row is None:  # all atoms in one product
                    self._exact_row = self._fns.affine_slopes(dy)
                d = self._exact_row[slot]
                self._slope[key] = d if math.isfinite(d) else 0.0
                return self._slope[key]
            if slot is not None and self._ahead_row is None:  # all atoms in one call
                self._ahead_row = atoms_ahead(self.loc, self.t, self.y, dy)
            if slot is not None and self._ahead_row:  # (empty: some atom is undefined there)
                s_h = self._ahead_row[slot]
            else:
                try:
                    s_h = float(self.loc.atom_value(atom, self.t + h, self.y + h * dy))
                except (ArithmeticError, ValueError, TypeError, HybridAutomatonError):
                    s_h = math.nan
            d = (s_h - self.value(atom)) / h
            if not math.isfinite(d):
                d = 0.0
            self._slope[key] = d
        return d

    def moving(self, atom: Atom) -> int:
        """+1 if ``s`` clearly increases along the flow, -1 if it clearly decreases, else 0."""
        d = self.slope(atom)
        tol = self.band(atom)
        return 1 if d > tol else -1 if d < -tol else 0

    # -- truths ---------------------------------------------------------------------------
    def crossing_ahead(self, atom: Atom) -> bool:
        """On its boundary, ``s != 0`` and moving toward zero, with the crossing more than the
        time resolution ``1e-12 * max(1, |t|)`` away: the solver will stop exactly there, so
        the sign of ``s`` still stands at this instant."""
        s = self.value(atom)
        if s == 0 or self.moving(atom) == 0:
            return False
        d = self.slope(atom)
        return (s > 0) != (d > 0) and -s / d > _TIME_RESOLUTION * max(1.0, abs(self.t))

    def holds_after(self, atom: Atom) -> bool:
        """Whether the atom holds just after this point along the flow."""
        s = self.value(atom)
        if abs(s) > self.band(atom):
            return _sign_truth(atom, s)
        if self.crossing_ahead(atom):
            return _sign_truth(atom, s)
        m = self.moving(atom)
        if atom.kind in ("eq", "ne"):
            return (m == 0) == (atom.kind == "eq")
        return m > 0 if m != 0 else atom.kind == "ge"

    def clearly(self, atom: Atom) -> bool | None:
        """The atom's truth where it is off its band (``holds_now`` and ``holds_after`` agree
        there and need no slope), else ``None``; ``None`` also where it cannot be evaluated
        (the full evaluation raises then, if it gets to the atom)."""
        try:
            s = self.value(atom)
            if abs(s) <= self.band(atom):
                return None
        except (HybridAutomatonError, ArithmeticError, ValueError, TypeError):
            return None
        return _sign_truth(atom, s)

    def holds_now(self, atom: Atom) -> bool:
        """Whether the atom holds at this instant (closed non-strict, strict just after,
        spent surfaces just after)."""
        s = self.value(atom)
        if abs(s) > self.band(atom):
            return _sign_truth(atom, s)
        if atom.kind in ("gt", "ne") or surface_key(atom) in self.spent:
            return self.holds_after(atom)
        # Closed: ``>=`` and ``==`` hold on their boundary, unless an exact crossing is ahead.
        return not (self.crossing_ahead(atom) and (atom.kind == "eq" or s < 0))


def _sign_truth(atom: Atom, s: float) -> bool:
    """The atom's truth from the sign of ``s`` alone (``s`` off its band)."""
    return s > 0 if atom.kind in ("ge", "gt") else atom.kind == "ne"


class BoundaryError(HybridAutomatonError, ArithmeticError):
    """A condition could not be evaluated (division by zero, complex value, non-finite)."""
