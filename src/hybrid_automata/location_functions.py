"""The compiled whole-location functions of one location: its flow vector and the signed
functions of the distinct atoms of its outgoing guards and invariant, at one point or over a
grid (see :mod:`hybrid_automata.codegen`).

Atoms are de-duplicated on their kind and their signed function with the parameters
substituted (sympy's structural equality, numbers compared as floats): ``x <= high`` in a
guard and ``x <= 22`` in the invariant with ``high = 22`` are one entry. Expression inputs and
explicit algebraic variables are intermediates of the generated code (each computed once per point, only when
used); plug-in signals and algebraic variables, callable inputs and implicit algebraic
variables are *externals*, evaluated once per point through a
:class:`~hybrid_automata.runtime.Scope` and passed in.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np
import sympy

from .affine_flow import affine_rows_with_constants, affine_split
from .code_cache import compile_vector
from .codegen import Output, VectorFunction, describe_point
from .errors import EvaluationError
from .expressions import Atom, condition_atoms
from .model import FloatArray
from .symbolic_expression import replace_numbers

if TYPE_CHECKING:
    from .runtime import CompiledLocation, Scope

__all__ = ["LocationFunctions"]


@functools.lru_cache(maxsize=4096)
def _normal_form(sym: sympy.Expr) -> sympy.Expr:
    """``sym`` with its numbers as floats (exponents kept), so that ``x - 2`` and ``x - high``
    with ``high = 2.0`` compare equal. Cached per process: every simulation of a campaign
    builds its locations again from the same expressions."""
    return sympy.nfloat(sym, exponent=False)


def _band_scale(sym: sympy.Expr, parameters: Mapping[str, float]) -> sympy.Expr:
    """``sum_a |ds/da| * (1 + |a|)`` over the names ``a`` of ``s`` other than the parameters
    (see :mod:`hybrid_automata.boundary`), with the parameters' values put in. The symbolic
    part is cached per process with the parameters as symbols: the models of a campaign,
    which differ in those values, share it."""
    names = {str(s) for s in sym.free_symbols}
    fixed = tuple(sorted(k for k in parameters if k in names))
    scale = _band_scale_shape(sym, fixed)
    if not fixed:
        return scale
    values = {sympy.Symbol(k, real=True): sympy.Float(float(parameters[k])) for k in fixed}
    return replace_numbers(scale, values)


@functools.lru_cache(maxsize=4096)
def _band_scale_shape(sym: sympy.Expr, parameters: tuple[str, ...]) -> sympy.Expr:
    terms = [
        sympy.Abs(sympy.diff(sym, a)) * (1 + sympy.Abs(a))
        for a in sorted(sym.free_symbols, key=str)
        if str(a) not in parameters
    ]
    total = sympy.Add(*terms) if terms else sympy.Integer(0)
    return total.replace(sympy.DiracDelta, lambda *_: sympy.Integer(0))


class LocationFunctions:
    """Flow and atom functions of ``loc`` (a :class:`~hybrid_automata.runtime.CompiledLocation`
    whose flow is given by expressions, or by a plug-in callable for the atoms only)."""

    def __init__(self, loc: CompiledLocation) -> None:
        self.loc = loc
        owner = loc.owner
        model = owner.automaton
        self.variables: tuple[str, ...] = model.variables
        self.parameters = model.parameters
        self.where = f"location {loc.name!r}"
        self.definitions: list[tuple[str, sympy.Expr]] = list(owner.input_definitions.items())
        self.definitions += [(z, e.substitute(self.parameters)) for z, e in loc._explicit_exprs.items()]
        self._flow: VectorFunction | None = None
        self._affine: tuple[FloatArray, VectorFunction, FloatArray | None] | None = None
        self._affine_checked = False
        # -- atoms: distinct (kind, signed function) in order of first appearance ---------
        atoms: list[Atom] = []
        self._atom_syms: list[sympy.Expr] = []
        self._slot_by_key: dict[tuple[str, sympy.Expr], int] = {}
        self._slot_by_id: dict[int, int] = {}
        for cond in [e.guard for _, e in loc.edges] + [loc.invariant]:
            for atom in condition_atoms(cond):
                if id(atom) in self._slot_by_id:
                    continue
                sym = atom.s.substitute(self.parameters)
                key = (atom.kind, _normal_form(sym))
                slot = self._slot_by_key.get(key)
                if slot is None:
                    slot = self._slot_by_key[key] = len(atoms)
                    atoms.append(atom)
                    self._atom_syms.append(sym)
                self._slot_by_id[id(atom)] = slot
        self.atoms: tuple[Atom, ...] = tuple(atoms)
        self._atoms_fn: VectorFunction | None = None
        self._memo_t = math.nan
        self._memo_y = b""
        self._memo_list: list[float] = []
        self._scales_fn: VectorFunction | None = None
        self._scales_failed = False
        self._scales_memo: tuple[float, bytes, list[float]] = (math.nan, b"", [])
        #: :meth:`scale_list`'s bare generated code (``False``: it reads externals; ``None``:
        #: not looked up yet).
        self._scales_kernel: Callable[[float, FloatArray], list[float]] | Literal[False] | None = None

    # -- building -------------------------------------------------------------------------
    def vector(self, outputs: Sequence[Output], where: str | None = None) -> VectorFunction:
        """``outputs`` compiled over this location's names (variables, definitions, externals)."""
        return compile_vector(
            outputs, self.variables, self.definitions, self.where if where is None else where
        )

    def _flow_outputs(self) -> list[Output]:
        flow = self.loc.location.flow
        assert not callable(getattr(flow, "fn", None)), "plug-in flows are not compiled"
        return [
            Output(f"flow of {v!r}", flow[v].text, flow[v].substitute(self.parameters))  # type: ignore[index]
            for v in self.variables
        ]

    @property
    def flow_function(self) -> VectorFunction:
        """The flow vector as one scalar-code function."""
        if self._flow is None:
            self._flow = self.vector(self._flow_outputs())
        return self._flow

    @property
    def affine(self) -> tuple[FloatArray, VectorFunction, FloatArray | None] | None:
        """``(A, remainder, constant remainder or None)`` when the flow is evaluated as
        ``A @ y + remainder`` (see :mod:`hybrid_automata.affine_flow`), else ``None``."""
        if not self._affine_checked:
            self._affine_checked = True
            split = affine_split(self._flow_outputs(), self.variables, self.definitions)
            if split is None:
                self._affine = None
            else:
                matrix, rest = split
                fn = self.vector(rest)
                const = np.array(fn.point(0.0, [], []), dtype=float) if fn.constant else None
                self._affine = (matrix, fn, const)
        return self._affine

    @property
    def affine_atoms(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(C, e, affine)``: atom ``i`` is ``C[i] . y + e[i] t + const`` where ``affine[i]``
        (names of variables, ``t`` and parameters only, number coefficients once the
        parameters are put in; see
        :func:`~hybrid_automata.affine_flow.affine_rows`)."""
        C, e, _, affine = self.affine_atoms_with_constants
        return C, e, affine

    @functools.cached_property
    def affine_atoms_with_constants(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(C, e, d, affine)``: :attr:`affine_atoms` with the constants, atom ``i`` being
        ``C[i] . y + e[i] t + d[i]`` where ``affine[i]`` (evaluated once per location; the
        arrays are read-only)."""
        return affine_rows_with_constants(tuple(a.s.sym for a in self.atoms), self.variables, self.parameters)

    @property
    def affine_mask(self) -> list[bool] | None:
        """Per atom, whether it is affine (:attr:`affine_atoms`); ``None`` when none is."""
        rows = self._slope_rows
        return rows[2] if rows is not None else None

    def affine_slopes(self, dy: FloatArray) -> list[float]:
        """``ds/dt = c . dy + e`` of every atom along the tangent ``dy``: exact for the affine
        atoms (:attr:`affine_mask`; the others read 0 there and must not be used). Requires
        some affine atom."""
        rows = self._slope_rows
        assert rows is not None
        C, e, _ = rows
        out: list[float] = (C @ dy + e).tolist()
        return out

    @property
    def affine_slope_rows(self) -> tuple[FloatArray, list[float]]:
        """``(C, e)`` of :meth:`affine_slopes` (``ds/dt = C . dy + e``; rows of non-affine atoms
        zero). Requires some affine atom."""
        rows = self._slope_rows
        assert rows is not None
        return rows[0], self._slope_e

    @functools.cached_property
    def _slope_e(self) -> list[float]:
        rows = self._slope_rows
        assert rows is not None
        return rows[1].tolist()

    @functools.cached_property
    def _slope_rows(self) -> tuple[FloatArray, FloatArray, list[bool]] | None:
        """``(C, e, mask)`` of :attr:`affine_atoms` with the rows of non-affine atoms zero."""
        C, e, affine = self.affine_atoms
        if not affine.any():
            return None
        return np.where(affine[:, None], C, 0.0), np.where(affine, e, 0.0), affine.tolist()

    @property
    def atoms_function(self) -> VectorFunction:
        if self._atoms_fn is None:
            self._atoms_fn = self.vector(
                [
                    Output(f"condition {a.text!r}", a.text, sym)
                    for a, sym in zip(self.atoms, self._atom_syms, strict=True)
                ]
            )
        return self._atoms_fn

    @property
    def scales_function(self) -> VectorFunction | None:
        """The band scales ``sum_a |ds/da| * (1 + |a|)`` of all atoms in one function (see
        :mod:`hybrid_automata.boundary`), or ``None`` when sympy cannot differentiate one."""
        if self._scales_fn is None and not self._scales_failed:
            try:
                outputs = [
                    Output(f"scale of {atom.text!r}", atom.text, _band_scale(atom.s.sym, self.parameters))
                    for atom in self.atoms
                ]
                self._scales_fn = self.vector(outputs)
            except Exception:  # sympy may refuse to differentiate: per-atom fallback
                self._scales_failed = True
        return self._scales_fn

    def scale_list(self, t: float, y: FloatArray) -> list[float] | None:
        """The band scales of all atoms at ``(t, y)`` (memoised on the last point), or
        ``None`` when they are not available or not finite there."""
        kernel = self._scales_kernel
        if kernel is None:
            fn = self.scales_function
            if fn is None:
                return None
            kernel = self._scales_kernel = fn.state_kernel() or False
        yb = y.tobytes()
        memo = self._scales_memo
        if t == memo[0] and yb == memo[1]:
            return memo[2]
        try:
            if kernel:  # the generated code called directly (no externals)
                vals = list(map(float, kernel(t, y)))
            else:
                fn = self.scales_function
                assert fn is not None
                ext = self.loc.external_values(fn.externals, t, y)
                vals = [float(v) for v in fn.point(t, fn.select(y), ext)]
        except (EvaluationError, ArithmeticError, ValueError, TypeError):
            return None
        if not math.isfinite(sum(vals)) and not all(math.isfinite(v) for v in vals):  # (sum: may overflow)
            return None
        self._scales_memo = (t, yb, vals)
        return vals

    # -- evaluation -----------------------------------------------------------------------
    def evaluate(self, fn: VectorFunction, t: float, y: FloatArray) -> FloatArray:
        """Outputs of ``fn`` at one point, as a float array."""
        ext = self.loc.external_values(fn.externals, t, y) if fn.externals else ()
        return np.array(fn.point(t, fn.select(np.asarray(y, dtype=float)), ext), dtype=float)

    def evaluate_grid(self, fn: VectorFunction, ts: FloatArray, Y: FloatArray) -> FloatArray:
        """Outputs of ``fn`` over a grid, shape ``(fn.size, n)``."""
        ts = np.asarray(ts, dtype=float).reshape(-1)
        Y = np.asarray(Y, dtype=float).reshape(len(self.variables), ts.shape[0])
        ext = self.loc.external_grid(fn.externals, ts, Y) if fn.externals else None
        return fn.grid_values(ts, Y, ext)

    def flow(self, t: float, y: FloatArray) -> FloatArray:
        affine = self.affine
        if affine is not None:
            matrix, rest, const = affine
            yy = np.asarray(y, dtype=float)
            out: FloatArray = matrix @ yy + (const if const is not None else self.evaluate(rest, t, yy))
            return out
        return self.evaluate(self.flow_function, t, y)

    def flow_kernel(self) -> Callable[[float, FloatArray], FloatArray]:
        """``dy/dt`` as one bare function of ``(t, y)`` (``y`` a float array), with the same
        values as :meth:`flow`: the generated scalar code called directly when the flow needs
        no externals and no matrix product (the solver calls it at every stage)."""
        if self.affine is not None:  # (its matrix product: the flow function is not built)
            return self.flow
        fn = self.flow_function
        if fn.externals:
            return self.flow
        point = fn.point
        if fn.uses_all_variables:

            def kernel(t: float, y: FloatArray) -> FloatArray:
                return np.array(point(t, y.tolist(), ()), dtype=float)

        else:
            index = fn.argument_index

            def kernel(t: float, y: FloatArray) -> FloatArray:
                return np.array(point(t, y[index].tolist(), ()), dtype=float)

        return kernel

    def flow_code(self) -> VectorFunction | None:
        """The flow's generated scalar function where the flow is that code without externals
        (its :meth:`~hybrid_automata.codegen.VectorFunction.raw_code` is then not ``None``);
        ``None`` for an affine flow or externals."""
        if self.affine is not None:
            return None
        fn = self.flow_function
        return None if fn.externals else fn

    def flow_grid(self, ts: FloatArray, Y: FloatArray) -> FloatArray:
        affine = self.affine
        if affine is not None:
            matrix, rest, const = affine
            Y = np.asarray(Y, dtype=float).reshape(len(self.variables), -1)
            grid: FloatArray = matrix @ Y + (
                const[:, None] if const is not None else self.evaluate_grid(rest, ts, Y)
            )
            return grid
        return self.evaluate_grid(self.flow_function, ts, Y)

    def atom_list(self, t: float, y: FloatArray) -> list[float]:
        """The atom values at ``(t, y)`` as a list (memoised on the last point: do not modify)."""
        if not isinstance(y, np.ndarray) or y.dtype != np.float64:
            y = np.asarray(y, dtype=float)
        yb = y.tobytes()
        if t == self._memo_t and yb == self._memo_y:
            return self._memo_list
        fn = self._atoms_fn if self._atoms_fn is not None else self.atoms_function
        ext = self.loc.external_values(fn.externals, t, y) if fn.externals else ()
        vals = fn.point(t, fn.select(y), ext)
        total = sum(vals)
        if total != total:  # a nan (or inf - inf): find out which
            self._check_nan(vals, t, y)
        self._memo_t, self._memo_y, self._memo_list = t, yb, vals
        return vals

    @functools.cached_property
    def atoms_kernel(self) -> Callable[[float, FloatArray], list[float]] | None:
        """The atom values at ``(t, y)`` as one bare call of the generated code
        (:meth:`~hybrid_automata.codegen.VectorFunction.state_kernel`: no memo, no ``nan``
        test, arithmetic errors raised as they are; the caller repeats the point with
        :meth:`atom_list` for the error it reports), or ``None`` when the atoms read externals."""
        return self.atoms_function.state_kernel()

    def atom_values(self, t: float, y: FloatArray) -> FloatArray:
        return np.array(self.atom_list(t, y), dtype=float)

    def atom_values_grid(self, ts: FloatArray, Y: FloatArray) -> FloatArray:
        values = self.evaluate_grid(self.atoms_function, ts, Y)
        if values.size and np.isnan(values).any():
            j = int(np.flatnonzero(np.isnan(values).any(axis=0))[0])
            ts_ = np.asarray(ts, dtype=float).reshape(-1)
            self._check_nan(values[:, j].tolist(), float(ts_[j]), np.asarray(Y, dtype=float)[:, j])
        return values

    # -- slots and errors -----------------------------------------------------------------
    def find_slot(self, atom: Atom) -> int | None:
        slot = self._slot_by_id.get(id(atom))
        if slot is None:
            slot = self._slot_by_key.get((atom.kind, _normal_form(atom.s.substitute(self.parameters))))
        return slot

    def atom_slot(self, atom: Atom) -> int:
        slot = self.find_slot(atom)
        if slot is None:
            raise KeyError(f"{self.where}: {atom.text!r} is not an atom of its guards or invariant")
        return slot

    def _check_nan(self, values: Sequence[float], t: float, y: FloatArray) -> None:
        for k, v in enumerate(values):
            if math.isnan(float(v)):
                from .runtime import Scope

                atom = self.atoms[k]
                raise self.nan_error(
                    atom.text, t, atom.s.names, Scope(self.loc, t, np.asarray(y, dtype=float))
                )

    def nan_error(self, text: str, t: float, names: frozenset[str], scope: Scope) -> EvaluationError:
        """The error for a condition whose signed function is ``nan`` at a point."""
        shown: list[tuple[str, float]] = []
        for n in sorted(names - {"t"}):
            try:
                shown.append((n, scope.get(n)))
            except EvaluationError:
                continue
        point = describe_point(t, shown)
        return EvaluationError(
            f"{self.where}: condition {text!r} cannot be decided at {point}: its value is nan",
            expression=text,
            t=t,
            reason="nan",
        )
