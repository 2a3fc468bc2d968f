"""Event functions of one flow segment: one per outgoing edge, one for the invariant.

The solver stops only where a crossing can change an edge's enabledness or the invariant.
Each condition in negation normal form gets a *robustness* function ``rho`` built from its
atoms' signed values: an atom ``s >= 0`` / ``s > 0`` contributes ``s``, a conjunction the
minimum, a disjunction the maximum. ``rho`` is continuous and crosses zero upward exactly
when the condition becomes true, so a conjunction is one event: the bouncing ball's guard
``x <= 0 and v < 0`` is ``min(-x, -v)``, which does not cross zero at the apex (where only
``-v`` does).

* An edge's event is ``min(rho_guard, rho_target_invariant(reset(y)))`` when the target's
  invariant does not clearly hold at the reset state at the segment's start (the edge is
  enabled only if it holds, see ``target_invariant``), else ``rho_guard``; direction +1.
* The invariant's event is ``rho_invariant``, direction -1 (it becomes false).
* ``==`` atoms are surfaces: off their boundary at the start they cannot be part of a
  continuous ``rho`` (``-|s|`` only touches zero), so each gets its own crossing event
  (direction 0) and counts as false (``-inf``) in ``rho``. On their boundary at the start they
  count as ``band - |s|`` (true while the state rests on the surface). ``!=`` is the mirror.
* Starts on a boundary: a function whose start value lies within its band of zero (the run
  rests on a boundary, or has just crossed one) fires only once it has clearly left that
  value. Its sign at the start is not a crossing (``crossing_scan``), and a start on the
  firing side that the state leaves and returns to inside one sample interval is found by
  the scan (``_return_to_start_side``). After a segment that made no progress, the
  functions are offset by that hysteresis: ``rho - max(rho0, 0) - band`` for edges,
  ``rho - min(rho0, 0) + band`` for the invariant (:func:`edge_offset`,
  :func:`invariant_offset`, applied by ``segment_events``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .boundary import PointView
from .expressions import And, Atom, Condition
from .slot_values import SlotValues

__all__ = ["Robustness", "SegmentEvent", "SlotValues", "build_robustness"]

_INF = math.inf


# A robustness node: ("slot", i), ("band", i, b) -> b - |s_i|, ("absm", i, b) -> |s_i| - b,
# ("const", c), ("min", children), ("max", children).
Node = tuple[Any, ...]


@dataclass
class Robustness:
    """``rho`` of one condition as a tree over slot values, plus the ``==``/``!=`` surfaces
    (slot indices) that need crossing events of their own."""

    node: Node
    surfaces: list[int] = field(default_factory=list)
    _compiled: Callable[[Sequence[float]], float] | None = field(default=None, repr=False, compare=False)
    _compiled_grid: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False, compare=False)
    _source: str | None = field(default=None, repr=False, compare=False)

    def scalar(self, v: Sequence[float]) -> float:
        """``rho`` at one point from its slot values (the tree compiled to one expression)."""
        return self.compiled(v)

    @property
    def compiled(self) -> Callable[[Sequence[float]], float]:
        """:meth:`scalar` as a bare function of the slot values."""
        fn = self._compiled
        if fn is None:
            fn = self._compiled = _compile(self.node, grid=False)
        return fn

    @property
    def source(self) -> str:
        """:meth:`scalar` as Python source over the slot values ``v`` (slot indices and float
        literals; Python's ``min``/``max``/``abs``, ``inf``, ``nan``)."""
        text = self._source
        if text is None:
            text = self._source = _source(self.node)
        return text

    def grid(self, v: np.ndarray) -> np.ndarray:
        """``rho`` over a grid: ``v`` has shape (n_slots, n_points)."""
        out = _eval_grid(self.node, v)
        return np.broadcast_to(np.asarray(out, dtype=float), v.shape[1:]).copy()

    @property
    def compiled_grid(self) -> Callable[[np.ndarray], np.ndarray]:
        """:meth:`grid` as one numpy expression over the slot values ``v`` (n_slots,
        n_points), for a tree that reads some slot (the result may share memory with ``v``)."""
        fn = self._compiled_grid
        if fn is None:
            fn = self._compiled_grid = _compile(self.node, grid=True)
        return fn

    @property
    def constant(self) -> float | None:
        return self.node[1] if self.node[0] == "const" else None

    @property
    def slot_indices(self) -> tuple[int, ...] | None:
        """The slots the tree reads (each once), or ``None`` when it holds a ``band``/``absm``
        node (whose sign is not a function of slot signs)."""
        found: set[int] = set()

        def walk(node: Node) -> bool:
            tag = node[0]
            if tag == "slot":
                found.add(int(node[1]))
                return True
            if tag in ("min", "max"):
                return all(walk(k) for k in node[1])
            return tag == "const"

        return tuple(sorted(found)) if walk(self.node) else None

    def signs(self, slot_signs: np.ndarray) -> np.ndarray:
        """The sign of ``rho`` where the slots' signs decide it, else 0: ``slot_signs`` holds
        -1, 0 (unknown) or +1 per slot and column (shape (n_slots, m)). A minimum is negative
        when one child is, positive when all are; a maximum the mirror; ``band``/``absm``
        nodes compare a value with a band and stay unknown."""
        out = _eval_grid(self.node, slot_signs, signs=True)
        return np.broadcast_to(np.asarray(out, dtype=float), slot_signs.shape[1:])


def build_robustness(cond: Condition, slots: SlotValues, view: PointView) -> Robustness:
    """The robustness tree of ``cond`` for a segment starting at ``view``'s point."""
    surfaces: list[int] = []

    def build(c: Condition) -> Node:
        if isinstance(c, Atom):
            i = slots.slot(c)
            if c.kind in ("ge", "gt"):
                return ("slot", i)
            if view.on_boundary(c):
                band = view.band(c)
                return ("band", i, band) if c.kind == "eq" else ("absm", i, band)
            if c.kind == "eq":
                surfaces.append(i)
                return ("const", -_INF)
            return ("const", _INF)  # != off its boundary: true except on a null set
        kids = [build(k) for k in c.children]
        op = "min" if isinstance(c, And) else "max"
        identity = _INF if op == "min" else -_INF
        consts = [k[1] for k in kids if k[0] == "const"]
        rest = [k for k in kids if k[0] != "const"]
        if consts:
            folded = min(consts) if op == "min" else max(consts)
            if (op == "min" and folded == -_INF) or (op == "max" and folded == _INF):
                return ("const", folded)
            if folded != identity:
                rest.append(("const", folded))
        if not rest:
            return ("const", identity)
        return rest[0] if len(rest) == 1 else (op, rest)

    node = build(cond)
    return Robustness(node, sorted(set(surfaces)))


def _source(node: Node, grid: bool = False) -> str:
    """The tree as one expression over the slot values ``v``: Python's ``min``/``max``/``abs``
    over floats, or with ``grid`` numpy's ``minimum``/``maximum`` (pairwise, in the order of
    :func:`_eval_grid`) and ``absolute`` over arrays."""
    tag = node[0]
    if tag == "slot":
        return f"v[{int(node[1])}]"
    if tag in ("min", "max"):
        kids = [_source(k, grid) for k in node[1]]
        if len(kids) == 1:
            return kids[0]
        if not grid:
            return f"{tag}({', '.join(kids)})"
        out = kids[0]
        for k in kids[1:]:
            out = f"{tag}imum({out}, {k})"
        return out
    absolute = "absolute" if grid else "abs"
    if tag == "band":
        return f"({float(node[2])!r} - {absolute}(v[{int(node[1])}]))"
    if tag == "absm":
        return f"({absolute}(v[{int(node[1])}]) - {float(node[2])!r})"
    return repr(float(node[1]))


_NAMESPACE: dict[str, Any] = {
    "inf": math.inf, "nan": math.nan, "abs": abs, "min": min, "max": max,
    "absolute": np.absolute, "minimum": np.minimum, "maximum": np.maximum,
}

#: Compiled robustness expressions by (grid form, source): trees repeat from segment to segment.
_COMPILED: dict[tuple[bool, str], Callable[[Any], Any]] = {}


def _compile(node: Node, grid: bool) -> Callable[[Any], Any]:
    """The tree as one compiled expression (built from slot indices and float literals only;
    the scalar form gives the grid form's value column by column)."""
    key = (grid, _source(node, grid))
    fn = _COMPILED.get(key)
    if fn is None:
        fn = eval(f"lambda v: {key[1]}", dict(_NAMESPACE))
        if len(_COMPILED) >= 4096:
            _COMPILED.clear()
        _COMPILED[key] = fn
    return fn


def _eval_grid(node: Node, v: np.ndarray, signs: bool = False) -> Any:
    """The tree over slot values ``v``; with ``signs``, over slot signs (-1, 0, +1): then a
    constant gives its sign and a ``band``/``absm`` node 0 (unknown)."""
    tag = node[0]
    if tag == "slot":
        return v[node[1]]
    if tag in ("min", "max"):
        fn = np.minimum if tag == "min" else np.maximum
        out = _eval_grid(node[1][0], v, signs)
        for k in node[1][1:]:
            out = fn(out, _eval_grid(k, v, signs))
        return out
    if tag in ("band", "absm") and signs:
        return 0.0
    if tag == "band":
        return node[2] - np.abs(v[node[1]])
    if tag == "absm":
        return np.abs(v[node[1]]) - node[2]
    return float(np.sign(node[1])) if signs else float(node[1])


@dataclass
class SegmentEvent:
    """One event function of a segment: ``g(t, y) = rho(t, y) + offset``, terminal.

    ``role`` is ``"edge"`` (``edge`` set), ``"invariant"`` or ``"surface"`` (an ``==``/``!=``
    atom's own crossing); ``what`` names it in messages; ``band0`` is the band of its atoms at
    the segment's start.
    """

    role: str
    direction: float
    scalar: Callable[[float, np.ndarray], float]
    grid: Callable[[np.ndarray, np.ndarray, int], np.ndarray] | None
    what: str
    band0: float = 0.0
    offset: float = 0.0
    edge: int | None = None
    #: Before this time a +1 (-1) event reads -1 (+1): it cannot fire. Set after a segment
    #: that made no progress, so that an event at a discontinuity of its function (where the
    #: root lands on the old side) is looked at again just past it.
    gate: float = -math.inf
    #: For the scan's skip rule: the :class:`SlotValues` whose slots ``decided_by`` is built
    #: on; where that tree's sign is decided (:meth:`Robustness.signs`) the event has the
    #: same sign (``None``: not known, every step is scanned). With ``negative_only`` (an
    #: edge whose event is ``min(rho_guard, target term)``), only a negative sign carries over.
    slots: SlotValues | None = None
    decided_by: Robustness | None = None
    negative_only: bool = False

    def __call__(self, t: float, y: np.ndarray) -> float:
        if t < self.gate and self.direction:
            return -self.direction
        return self.scalar(t, y) + self.offset

    def point_function(self) -> Callable[[float, np.ndarray], float]:
        """The event as one bare function of ``(t, y)``, for a segment's integration (the
        solver evaluates it at every step and root-finding iteration): :attr:`scalar` itself
        where there is no offset and no gate, else the event. Taken when the segment starts:
        it does not follow later changes of :attr:`offset` or :attr:`gate`."""
        if self.offset or self.gate > -math.inf:
            return self
        return self.scalar

    def on_grid(self, ts: np.ndarray, ys: np.ndarray, upto: int | None = None) -> np.ndarray:
        """``g`` at the grid points (``ys`` of shape (n_vars, n_points)), the first ``upto``
        of them when given."""
        n = len(ts) if upto is None else upto
        if self.grid is None:
            return np.array([self(float(ts[i]), ys[:, i]) for i in range(n)])
        g = self.grid(ts, ys, n) + self.offset
        if self.direction and self.gate > -math.inf:
            g = np.where(ts[:n] < self.gate, -self.direction, g)
        return g


def edge_offset(rho0: float, band: float) -> float:
    """Offset of an edge event whose robustness starts at ``rho0`` (see the module doc)."""
    return -(max(rho0, 0.0) + band) if rho0 >= -band else 0.0


def invariant_offset(rho0: float, band: float) -> float:
    """Offset of an invariant event whose robustness starts at ``rho0``."""
    return -min(rho0, 0.0) + band if rho0 <= band else 0.0
