"""Resting-aware values of a location's atoms at a point or over a grid (the inputs of the
event functions of :mod:`hybrid_automata.events`)."""

from __future__ import annotations

import math
import types
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .affine_slots import AffineSlots
from .boundary import BoundaryError, PointView, atoms_ahead, probe_step
from .errors import HybridAutomatonError
from .expressions import Atom
from .runtime import CompiledLocation
from .stepping import current_interpolant, current_tangent, solution_tangent

__all__ = ["SlotValues"]


class SlotValues:
    """Distinct signed functions of a location's atoms, evaluated together at a point.

    ``slot(atom)`` gives an atom's index. ``at(t, y)`` returns the *resting-aware* values
    ``psi``: ``psi = s`` except for a ``>=``/``>`` atom that rests on its boundary
    (``|s| <= band`` and ``|ds/dt| <= band``), where ``psi = s + band`` (``>=``: true while it
    rests) or ``s - band`` (``>``: false while it rests). Moving atoms keep their exact
    crossings; resting ones cannot flicker around zero. ``raw(t, y)`` gives the plain ``s``.

    The raw values come from the location's compiled atom vector (``CompiledLocation.
    atom_values``, one call for all atoms, memoised on the last point); a
    :class:`~hybrid_automata.boundary.PointView` (``probe``) is built only at points where
    some atom is close enough to zero for its band to matter.

    While ``following`` is set (the runner sets it for the flowing location), a slope is taken
    along the computed solution: the tangent of the solver's current step
    (:func:`~hybrid_automata.stepping.current_tangent`), or of ``trajectory`` (a finished
    segment's dense output, for the scan) when that is set; no flow evaluation is needed.
    """

    def __init__(
        self,
        loc: CompiledLocation,
        atoms: Sequence[Atom],
        probe: Callable[[float, np.ndarray, np.ndarray | None], PointView],
        event_tol: float,
    ) -> None:
        self.atoms: list[Atom] = []
        self._index: dict[str, int] = {}
        for atom in atoms:
            if atom.s.text not in self._index:
                self._index[atom.s.text] = len(self.atoms)
                self.atoms.append(atom)
        self._loc = loc
        self._columns = [loc.atom_slot(a) for a in self.atoms]
        #: The slots are the location's atoms in its own order (the usual case): a row of
        #: atom values is the slot values as it is (read, never modified).
        self._same_order = self._columns == list(range(len(loc.atoms)))
        self._probe = probe
        self._cap = _BAND_CAP * event_tol
        self._event_tol = event_tol
        self._resting_rows = np.flatnonzero([a.kind in ("ge", "gt") for a in self.atoms])
        self._resting_list: list[int] = self._resting_rows.tolist()
        self._mask: list[bool] | None = None  # the location's affine_mask, read on first use
        self._mask_read = False
        self._near = [self._cap] * len(self.atoms)
        self._last_t: float | None = None
        self._last_y: bytes = b""
        self._last: list[float] = []
        self._last_raw: list[float] = []
        #: psi at the last few points computed one at a time (the scan's grid shares the
        #: segment's start and its end with the solver's own evaluations).
        self._recent: dict[tuple[float, bytes], list[float]] = {}
        self._grid_key: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
        self._grid_raw = np.empty((0, 0))
        self._grid_psi: np.ndarray | None = None
        #: The points asked for lie on the computed solution (set by the runner for the
        #: flowing location): slopes along it. ``at`` must then be given solution points only
        #: (values are remembered by point); other points go through :meth:`off_solution`.
        self.following = False
        #: A finished segment's dense output the points lie on (for the scan), or ``None``.
        self.trajectory: Any = None
        #: What the affine atoms among the slots let the scan decide over a step.
        self.affine = AffineSlots(loc, self._columns, [a.kind for a in self.atoms], event_tol)
        self._step_key: Any = _NO_STEP  # the solver step (an RK interpolant) _step_rows is for
        #: That step's t_min, t_max, t_old and h.
        self._step_span: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
        self._step_rows: list[list[float]] = []  # C Q of that step, per slot column
        self._step_e: list[float] = []
        self._point_fn: Callable[[float, np.ndarray], list[float]] | None = None
        self._value_fns: dict[str, Callable[[float, np.ndarray], float]] = {}

    def _tangent(self, t: float) -> np.ndarray | None:
        if not self.following:
            return None
        if self.trajectory is not None:
            return solution_tangent(self.trajectory, t)
        return current_tangent(t)

    def slot(self, atom: Atom) -> int:
        return self._index[atom.s.text]

    def _values(self, t: float, y: np.ndarray) -> list[float]:
        try:
            row = self._loc.functions.atom_list(t, y)
        except (HybridAutomatonError, ArithmeticError, ValueError, TypeError) as exc:
            raise BoundaryError(f"location {self._loc.name!r}: {exc}") from None
        return row if self._same_order else [row[c] for c in self._columns]

    def _rest(self, t: float, y: np.ndarray, raw: list[float]) -> list[float]:
        """``psi`` from ``raw`` at one point. An atom's band is computed only when ``|s|`` is
        within ``_NEAR`` times the last band computed for it (or within the cap before any).

        Bands come from the location's compiled scale vector and slopes along the tangent
        (the solution's, or the flow's) as :class:`~hybrid_automata.boundary.PointView`
        computes them: ``c . dy + e`` for an affine atom, else one evaluation of all atoms a
        probe step ahead; a ``PointView`` is built only when the compiled scales are not
        available."""
        psi = raw
        scales: list[float] | None = None
        view: PointView | None = None
        dy: np.ndarray | None = None
        exact: list[float] | None = None
        ahead: list[float] | None = None
        h = 0.0
        fns = self._loc.functions
        near = self._near
        for i in self._resting_list:
            s = raw[i]
            if abs(s) > near[i]:
                continue
            a = self.atoms[i]
            if scales is None and view is None:
                psi = list(raw)  # a copy, also when nothing rests: the band work is remembered
                scales = fns.scale_list(t, y)
                if scales is None:
                    view = self._probe(t, y, self._tangent(t))
            col = self._columns[i]
            if scales is not None:
                band = self._event_tol * (1.0 + scales[col])
            else:
                assert view is not None
                band = view.band(a)
            near[i] = min(_NEAR * band, self._cap)
            if abs(s) > band:
                continue
            if scales is not None:
                if not self._mask_read:
                    self._mask, self._mask_read = fns.affine_mask, True
                mask = self._mask
                if mask is not None and mask[col]:  # the finite difference in closed form
                    found = self._slope_in_step(t, col)
                    if found is None:
                        if dy is None:
                            dy = self._direction(t, y)
                        if exact is None:
                            exact = fns.affine_slopes(dy)
                        found = exact[col]
                    d = found
                else:
                    if dy is None:
                        dy = self._direction(t, y)
                    if ahead is None:
                        ahead, h = atoms_ahead(self._loc, t, y, dy), probe_step(t)
                    d = (ahead[col] - s) / h if ahead else 0.0
                resting = not math.isfinite(d) or abs(d) <= band  # as PointView.moving() == 0
            else:
                assert view is not None
                resting = view.moving(a) == 0
            if resting:
                psi[i] = s + band if a.kind == "ge" else s - band
        return psi

    def _slope_in_step(self, t: float, col: int) -> float | None:
        """``ds/dt`` of affine atom ``col`` along the solver's current RK23/RK45 step at ``t``:
        ``(C Q)[col] . [1, 2x, 3x^2, ...] + e[col]``, the product ``C Q`` once per step (the
        same slope as ``C . tangent + e``, summed in another order). ``None`` when the points
        are not the solver's (not following, or the scan's finished segment), or the step is of
        another method."""
        if not self.following or self.trajectory is not None:
            return None
        interp = current_interpolant()
        if interp is not self._step_key:
            if interp is None or type(interp).__name__ != "RkDenseOutput":
                return None
            C, self._step_e = self._loc.functions.affine_slope_rows
            self._step_key, self._step_rows = interp, (C @ interp.Q).tolist()
            self._step_span = (interp.t_min, interp.t_max, interp.t_old, interp.h)
        t_min, t_max, t_old, h = self._step_span
        if not t_min <= t <= t_max:
            return None
        x = (t - t_old) / h
        d, xk = 0.0, 1.0
        for k, q in enumerate(self._step_rows[col]):
            d += (k + 1) * q * xk
            xk *= x
        return d + self._step_e[col]

    def _direction(self, t: float, y: np.ndarray) -> np.ndarray:
        """The tangent at ``(t, y)`` along which slopes are taken: the solution's while
        ``following``, else the location's flow."""
        dy = self._tangent(t)
        return dy if dy is not None else self._probe(t, y, None).flow()

    def _compute(self, t: float, y: np.ndarray) -> None:
        key = y.tobytes()
        if t == self._last_t and key == self._last_y:
            return
        raw = self._values(t, y)
        psi = self._rest(t, y, raw)
        self._last_t, self._last_y, self._last, self._last_raw = t, key, psi, raw
        if psi is not raw:
            self._remember(t, key, psi)

    def _remember(self, t: float, key: bytes, psi: list[float]) -> None:
        if len(self._recent) >= _RECENT:
            del self._recent[next(iter(self._recent))]
        self._recent[(t, key)] = psi

    def at(self, t: float, y: np.ndarray) -> list[float]:
        self._compute(t, y)
        return self._last

    def point_function(self) -> Callable[[float, np.ndarray], list[float]]:
        """:meth:`at` as one bare function (for the event functions, called at every solver
        step and root-finding iteration): the atoms' generated code called directly and the
        resting test written out, ``_rest`` entered only where some atom is within reach of
        its band. The same values and the same memo; a point where the atoms cannot be
        evaluated (or give ``nan``) is handed to :meth:`at`, which reports it."""
        if self._point_fn is None:
            self._point_fn = self._build_point_function()
        return self._point_fn

    def value_function(
        self, expression: str, compiled: Callable[[list[float]], float]
    ) -> Callable[[float, np.ndarray], float]:
        """``expression`` (Python source over the slot values ``v``, such as a robustness
        tree's :attr:`~hybrid_automata.events.Robustness.source`) of :meth:`point_function`'s
        values, as one bare function of ``(t, y)``: the expression written into the same
        generated code (one Python call per evaluation; kept per expression). ``compiled``,
        the expression as a function of the values, serves where there is no generated code."""
        fn = self._value_fns.get(expression)
        if fn is None:
            if self._loc.functions.atoms_kernel is None:
                at = self.at

                def fn(t: float, y: np.ndarray) -> float:
                    return compiled(at(t, y))

            else:
                fn = self._build_point_function(expression)
            self._value_fns[expression] = fn
        return fn

    def _build_point_function(self, expression: str | None = None) -> Callable[..., Any]:
        """The generated code of :meth:`point_function`, returning the slot values, or with
        ``expression`` that expression of them (:meth:`value_function`)."""
        kernel = self._loc.functions.atoms_kernel
        if kernel is None:
            return self.at

        def give(value: str, indent: str) -> list[str]:
            if expression is None:
                return [f"{indent}return {value}"]
            return [f"{indent}v = {value}", f"{indent}return {expression}"]

        near_test = " or ".join(f"abs(raw[{int(i)}]) <= near[{int(i)}]" for i in self._resting_rows)
        source = "\n".join(
            [
                "def at(t, y):",
                "    key = y.tobytes()",
                "    if t == sv._last_t and key == sv._last_y:",
                *give("sv._last", "        "),
                "    try:",
                "        vals = kernel(t, y)",
                "    except errors:",
                *give("slow(t, y)", "        "),
                "    total = sum(vals)",
                "    if total != total:",  # a nan (or inf - inf): at() finds out which
                *give("slow(t, y)", "        "),
                "    raw = vals" if self._same_order else "    raw = [vals[c] for c in columns]",
                f"    if {near_test or 'False'}:",
                "        psi = rest(t, y, raw)",
                "        if psi is not raw:",
                "            remember(t, key, psi)",
                "    else:",
                "        psi = raw",
                "    sv._last_t, sv._last_y, sv._last, sv._last_raw = t, key, psi, raw",
                *give("psi", "    "),
            ]
        )
        namespace: dict[str, Any] = {
            **_VALUE_NAMESPACE,
            "sv": self, "kernel": kernel, "slow": self.at, "rest": self._rest, "remember": self._remember,
            "near": self._near, "columns": self._columns, "errors": (ArithmeticError, ValueError, TypeError),
        }
        code = _POINT_CODE.get(source)
        if code is None:
            if len(_POINT_CODE) >= 1024:
                _POINT_CODE.clear()
            code = _POINT_CODE[source] = compile(source, "<slot values>", "exec")
        exec(code, namespace)
        fn: Callable[..., Any] = namespace["at"]
        return fn

    def off_solution(self, t: float, y: np.ndarray) -> list[float]:
        """:meth:`at` at a point that is not on the computed solution (an edge's reset state,
        for a self-loop's target invariant): slopes along the location's flow there, never
        along the solution's tangent at ``t``. Not remembered (the memo holds solution
        points)."""
        if not self.following:
            return self.point_function()(t, y)
        self.following = False
        try:
            return self._rest(t, y, self._values(t, y))
        finally:
            self.following = True

    def raw(self, t: float, y: np.ndarray) -> list[float]:
        self._compute(t, y)
        return self._last_raw

    def raw_grid(self, ts: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Plain ``s`` at every grid point: shape (n_slots, n_points). The scan hands every
        event the same arrays: the last grid is remembered (by identity), so the atoms are
        evaluated once per scan, not once per event."""
        if ts is not self._grid_key[0] or ys is not self._grid_key[1]:
            try:
                full = self._loc.atom_values_grid(ts, ys)
            except (HybridAutomatonError, ArithmeticError, ValueError, TypeError) as exc:
                raise BoundaryError(f"location {self._loc.name!r}: {exc}") from None
            self._grid_key = (ts, ys)
            full = np.asarray(full, dtype=float)
            self._grid_raw = full if self._same_order else full[self._columns, :]
            self._grid_psi = None
        return self._grid_raw

    @property
    def event_tol(self) -> float:
        return self._event_tol

    def grid(self, ts: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """``psi`` at every grid point: shape (n_slots, n_points); ``ys`` is (n_vars, n_points).
        One array call for the raw values; per-point work only where an atom is near zero."""
        raw = self.raw_grid(ts, ys)
        if self._grid_psi is not None:
            return self._grid_psi
        rows = self._resting_rows
        if len(rows) == len(self.atoms):
            close = np.abs(raw) <= np.array(self._near)[:, None]
        else:
            close = np.abs(raw[rows]) <= np.array(self._near)[rows, None]
        near = np.flatnonzero(close.any(axis=0))
        psi = raw.copy() if len(near) else raw  # (read only, like the raw values)
        for j in near:
            y = np.ascontiguousarray(ys[:, j])
            tj = float(ts[j])
            known = self._recent.get((tj, y.tobytes()))
            psi[:, j] = known if known is not None else self._rest(tj, y, [float(v) for v in raw[:, j]])
        self._grid_psi = psi
        return psi


#: No solver step yet (``None`` means outside a step).
_NO_STEP = object()

#: No band is wider than this many ``event_tol`` (a cheap pre-test before a band is computed).
_BAND_CAP = 1e7

#: How many points :class:`SlotValues` remembers the resting-aware values of.
_RECENT = 8

#: An atom's band is recomputed when ``|s|`` is within this many of its last band.
_NEAR = 100.0

#: Names a robustness expression's source may use besides Python's ``min``/``max``/``abs``.
_VALUE_NAMESPACE: dict[str, float] = {"inf": math.inf, "nan": math.nan}

#: Compiled point functions by their source (it holds slot indices only: runs and models
#: with the same slots share it).
_POINT_CODE: dict[str, types.CodeType] = {}
