"""The automaton's signals over many points at once (``hybrid_automata.model.Signal.grid``).

The same quantities as the point signals of :class:`~.dynamics.AvoidanceDynamics`, with the
same operations per point, vectorised with numpy over the points (the columns of ``Y``):
forward kinematics by :meth:`~.fast_kinematics.FastChain.columns_grid`, the quintics by
:func:`quintic_rate_grid`, the task by :meth:`~.task.EndEffectorTask.pose_and_rate_grid` and
the secondary joints' rates by Cramer's rule per column. They agree with the point signals to
round-off, not bit for bit: numpy's ``**`` is not C's ``pow``, which Python's is. A
column where Ns is singular makes :meth:`SignalGrids.joint_rates` raise
:class:`ValueError`; the framework then falls back to the point signal, which names the
posture.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .fast_kinematics import det3

if TYPE_CHECKING:
    from .dynamics import AvoidanceDynamics

__all__ = ["SignalGrids", "quintic_rate_grid"]

FloatArray = NDArray[np.float64]
GridSignal = Callable[[FloatArray, FloatArray, str], FloatArray]

#: Grids whose joint rates :meth:`SignalGrids.joint_rates` keeps (one per location of a run).
MEMO_GRIDS = 8


def quintic_rate_grid(
    t: FloatArray, t0: FloatArray, p0: FloatArray, v0: FloatArray, a0: FloatArray, pf: FloatArray,
    duration: FloatArray,
) -> FloatArray:
    """:func:`quintic_rate` over arrays (the same operations per element)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        T = duration
        tau = np.maximum(t - t0, 0.0)
        d = pf - p0
        c3 = (20.0 * d - (12.0 * v0 + 3.0 * a0 * T) * T) / (2.0 * T**3)
        c4 = (-30.0 * d + (16.0 * v0 + 3.0 * a0 * T) * T) / (2.0 * T**4)
        c5 = (12.0 * d - (6.0 * v0 + a0 * T) * T) / (2.0 * T**5)
        rate = v0 + tau * (a0 + tau * (3.0 * c3 + tau * (4.0 * c4 + tau * 5.0 * c5)))
    return np.where((t - t0 >= duration) | (duration <= 0.0), 0.0, rate)


def _virtual_columns_grid(x_e: FloatArray, y_e: FloatArray) -> list[tuple[FloatArray, ...]]:
    """:func:`~.fast_kinematics.virtual_columns` over arrays of end-effector positions."""
    ones, zeros = np.ones_like(x_e), np.zeros_like(x_e)
    return [(-ones, -y_e, x_e), (zeros, zeros, -ones), (zeros, -ones, zeros)]


class SignalGrids:
    """Grid versions of the signals of one :class:`~.dynamics.AvoidanceDynamics`."""

    def __init__(self, dyn: AvoidanceDynamics) -> None:
        self.dyn = dyn
        self._rates: OrderedDict[tuple[str, bytes, bytes], FloatArray] = OrderedDict()

    def joint_rates(self, state: str, ts: FloatArray, Y: FloatArray) -> FloatArray:
        """:meth:`~.dynamics.AvoidanceDynamics.joint_rates` at many points (``ts`` (N,), ``Y``
        (n_vars, N)): shape (n, N), Cramer's rule per point, vectorised. Raises
        :class:`ValueError` where Ns is singular. Memoised for the last :data:`MEMO_GRIDS`
        grids (by content): a property's joint rates are asked for one joint at a time, each
        over every location's samples in turn."""
        key = (state, ts.tobytes(), Y.tobytes())
        hit = self._rates.get(key)
        if hit is not None:
            self._rates.move_to_end(key)
            return hit
        dyn = self.dyn
        n = dyn.n
        (x_e, y_e, phi_e), cols = dyn.kin.fast.columns_grid(Y[:n])
        cols = [*cols, *_virtual_columns_grid(x_e, y_e)]
        rates = np.zeros((n, len(ts)))
        for j in dyn.pri_idx[state]:
            b = dyn.plan_base + 6 * j
            rates[j] = quintic_rate_grid(ts, *Y[b : b + 6])
        (xd, yd, phid), (vx, vy, vphi) = dyn.cs.task.pose_and_rate_grid(ts)
        k = dyn.K
        psi_virtual = (vphi + k * (phid - phi_e), vy + k * (yd - y_e), vx + k * (xd - x_e))
        r = [np.zeros(len(ts)) for _ in range(3)]
        for j in dyn.pri_idx[state]:
            for m in range(3):
                r[m] = r[m] - cols[j][m] * rates[j]
        for v, w in enumerate(psi_virtual):
            for m in range(3):
                r[m] = r[m] - cols[n + v][m] * w
        s0, s1, s2 = dyn.sec_idx[state]
        a, b_, c = cols[s0], cols[s1], cols[s2]
        det = det3(a, b_, c)
        bound = np.sqrt(sum(u * u for u in a) * sum(u * u for u in b_) * sum(u * u for u in c))
        if not (np.abs(det) > dyn.rtol * bound).all():
            raise ValueError(f"Ns of {state!r} is singular at some point of the grid")
        rr = tuple(r)
        rates[s0], rates[s1], rates[s2] = det3(rr, b_, c) / det, det3(a, rr, c) / det, det3(a, b_, rr) / det
        self._rates[key] = rates
        while len(self._rates) > MEMO_GRIDS:
            self._rates.popitem(last=False)
        return rates

    def gamma(self, state: str, Y: FloatArray) -> FloatArray:
        """:meth:`~.dynamics.AvoidanceDynamics.gamma` at many postures (``Y`` (n_vars, N))."""
        dyn = self.dyn
        _, cols = dyn.kin.fast.columns_grid(Y[: dyn.n])
        i, j, k = dyn.sec_idx[state]
        return np.abs(det3(cols[i], cols[j], cols[k])) / dyn.den[state]

    def gamma_of(self, state: str) -> GridSignal:
        return lambda ts, Y, loc: self.gamma(state, Y)

    def active_gamma(self, ts: FloatArray, Y: FloatArray, loc: str) -> FloatArray:
        return self.gamma(loc, Y)

    def pose(self, k: int) -> GridSignal:
        return lambda ts, Y, loc: self.dyn.kin.fast.columns_grid(Y[: self.dyn.n])[0][k]

    def rate(self, j: int) -> GridSignal:
        return lambda ts, Y, loc: self.joint_rates(loc, ts, Y)[j]

    def _desired(self, ts: FloatArray) -> FloatArray:
        return self.dyn.cs.task.pose_and_rate_grid(ts)[0]

    def position_error(self, ts: FloatArray, Y: FloatArray, loc: str) -> FloatArray:
        xd, yd, _ = self._desired(ts)
        (x_e, y_e, _), _ = self.dyn.kin.fast.columns_grid(Y[: self.dyn.n])
        return np.hypot(xd - x_e, yd - y_e)

    def orientation_error(self, ts: FloatArray, Y: FloatArray, loc: str) -> FloatArray:
        _, _, phid = self._desired(ts)
        (_, _, phi_e), _ = self.dyn.kin.fast.columns_grid(Y[: self.dyn.n])
        return np.abs(phid - phi_e)
