"""The affine forms of a location's slots (the atoms of
:class:`~hybrid_automata.slot_values.SlotValues`), and what they let the missed-crossing
scan decide over the solver's steps without evaluating the atoms there."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .dense_output import StepSpans
from .errors import HybridAutomatonError
from .runtime import CompiledLocation

__all__ = ["AffineSlots"]

_EPS = float(np.finfo(float).eps)


class AffineSlots:
    """The slots' atoms that are affine, ``s = c . y + e t + d``
    (:attr:`~hybrid_automata.location_functions.LocationFunctions.affine_atoms`): ``loc``'s
    atoms at ``columns`` (one per slot), of the given ``kinds``, with the event tolerance
    ``event_tol`` their bands scale from. Everything is derived on first use."""

    def __init__(
        self, loc: CompiledLocation, columns: Sequence[int], kinds: Sequence[str], event_tol: float
    ) -> None:
        self._loc = loc
        self._columns = list(columns)
        self._kinds = list(kinds)
        self._event_tol = event_tol
        self._key: StepSpans | None = None
        self._signs: tuple[np.ndarray, np.ndarray] | None = None
        self._rows: Any = False  # _affine_rows, computed on first use
        self._shape: Any = False  # shape(), computed on first use

    def step_signs(self, spans: StepSpans) -> tuple[np.ndarray, np.ndarray] | None:
        """What the dense output lets each slot do over each step (the scan's skip rule):
        the sign a slot provably keeps (-1 or +1; 0 where not known) and whether it provably
        moves monotonically off its resting band (bool), both of shape (n_slots, m).

        Only affine atoms (``s = c . y + e t + d``,
        :attr:`~hybrid_automata.location_functions.LocationFunctions.affine_atoms`) are
        decided. Over step ``j`` (length ``h``), ``beta`` bounds the atom's band
        (``event_tol (1 + sum_k |c_k| (1 + |y_k|) + |e| (1 + |t|))`` with ``|y_k|`` at most its
        start value plus ``P max |coeffs|``, :class:`~hybrid_automata.dense_output.StepSpans`):

        * it keeps its sign when ``|s(start)| > B + beta``, ``B = sum_p |c . coeffs_p| + |e| h``
          bounding how far ``s`` moves; then ``psi = s`` throughout;
        * it moves when its slope provably exceeds ``beta`` throughout
          (:meth:`~hybrid_automata.dense_output.StepSpans.linear_bounds`): ``s`` is strictly
          monotone, never resting, so it has at most one zero in the step.

        Rounding is covered by a margin of a few hundred ulps of the terms. Remembered for the
        last ``spans`` (by identity). ``None`` when no atom is affine or the values at the
        steps' starts cannot be computed."""
        if spans is self._key:
            return self._signs
        self._key = spans
        self._signs = None
        rows = self._affine_rows()
        if rows is None:
            return None
        C, abs_CT, abs_e, affine = rows
        try:
            s0 = np.asarray(self._loc.atom_values_grid(spans.t_old, spans.y_old.T), dtype=float)
        except (HybridAutomatonError, ArithmeticError, ValueError, TypeError):
            return None
        s0 = s0[self._columns].T
        h = np.abs(spans.t_new - spans.t_old)[:, None]
        moves, floor = spans.linear_bounds(C)  # (m, n_slots)
        # sum_k |c_k| (1 + |y_k|) over the step, with |y_k| <= |y_old_k| + P max |coeffs|
        span = spans.coeffs.shape[2] * np.abs(spans.coeffs).max(axis=(1, 2))
        size = (1.0 + np.abs(spans.y_old)) @ abs_CT + span[:, None] * abs_CT.sum(axis=0)
        if abs_e is not None:  # atoms that read t
            moves = moves + abs_e * h
            floor = floor - abs_e * h
            size = size + abs_e * (1.0 + np.maximum(np.abs(spans.t_old), np.abs(spans.t_new)))[:, None]
        beta = self._event_tol * (1.0 + size)
        slack = 256 * _EPS * (size + np.abs(s0) + moves)
        with np.errstate(invalid="ignore"):
            kept = (np.abs(s0) > moves + beta + slack) & affine
            moving = (floor - slack > beta * h) & (h > 0) & affine
        self._signs = (np.where(kept, np.sign(s0), 0.0).T, moving.T)
        return self._signs

    def shape(self) -> tuple[tuple[Any, ...], tuple[float, ...], list[str]] | None:
        """The slots' affine forms for generated code: ``(structure, values, kinds)`` where
        ``structure`` has per slot ``None`` (not affine) or ``(variables, reads_t)`` for
        ``s = sum_v c_v y_v + e t + d`` (``variables`` the indices with ``c_v != 0``),
        ``values`` holds per affine slot ``c_v, |c_v|`` for each of its variables, then ``e``
        if it reads ``t``, then ``d``; ``kinds`` the atoms' kinds. ``None`` when no slot's
        atom is affine. (The structure is shared by models that differ in parameters.)"""
        if self._shape is False:
            C_all, e_all, d_all, affine_all = self._loc.functions.affine_atoms_with_constants
            cols = self._columns
            if not affine_all[cols].any():
                self._shape = None
            else:
                structure: list[tuple[tuple[int, ...], bool] | None] = []
                values: list[float] = []
                for col in cols:
                    if not affine_all[col] or not math.isfinite(d_all[col]):
                        structure.append(None)
                        continue
                    used = tuple(int(v) for v in np.flatnonzero(C_all[col]))
                    structure.append((used, bool(e_all[col])))
                    for v in used:
                        values += [float(C_all[col, v]), abs(float(C_all[col, v]))]
                    if e_all[col]:
                        values.append(float(e_all[col]))
                    values.append(float(d_all[col]))
                self._shape = (tuple(structure), tuple(values), list(self._kinds))
        return self._shape

    @property
    def any(self) -> bool:
        """Whether :meth:`step_signs` can decide anything (some slot's atom is affine)."""
        return self._affine_rows() is not None

    def _affine_rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray] | None:
        """``(C, |C|^T, |e| or None, affine)`` of the slots' atoms, or ``None`` when none is affine."""
        if self._rows is False:
            C_all, e_all, affine_all = self._loc.functions.affine_atoms
            cols = self._columns
            affine = affine_all[cols]
            if not affine.any():
                self._rows = None
            else:
                e = np.abs(e_all[cols])
                self._rows = (C_all[cols], np.abs(C_all[cols]).T.copy(), e if e.any() else None, affine)
        return self._rows
