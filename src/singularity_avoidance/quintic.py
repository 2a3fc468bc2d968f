"""Quintic polynomial from a state (p0, v0, a0) at t0 to rest at pf after duration T.

``p(t) = Σ c_k τ^k``, ``τ = t − t0`` for ``0 ≤ τ ≤ T``, with p(0) = p0, p'(0) = v0,
p''(0) = a0, p(T) = pf, p'(T) = p''(T) = 0 (the paper's eq. 9 maneuver, pf = α·pi). After
``t0 + T`` the joint holds pf at rest; before ``t0`` the evaluation clamps to τ = 0. Units are
those of the joint (m or rad) and seconds.

Examples
--------
>>> qp = Quintic(t0=0.0, p0=0.0, v0=0.0, a0=0.0, pf=1.0, duration=2.0)
>>> round(qp.position(1.0), 12), qp.position(5.0), qp.velocity(5.0)
(0.5, 1.0, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

__all__ = ["Quintic", "quintic_coefficients"]

FloatArray = npt.NDArray[np.float64]


def quintic_coefficients(p0: float, v0: float, a0: float, pf: float, duration: float) -> FloatArray:
    """Coefficients ``[c0, …, c5]`` (ascending powers of τ) of the rest-to-rest quintic."""
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration must be finite and positive, got {duration!r}")
    t = float(duration)
    d = pf - p0
    c3 = (20.0 * d - (12.0 * v0 + 3.0 * a0 * t) * t) / (2.0 * t**3)
    c4 = (-30.0 * d + (16.0 * v0 + 3.0 * a0 * t) * t) / (2.0 * t**4)
    c5 = (12.0 * d - (6.0 * v0 + a0 * t) * t) / (2.0 * t**5)
    return np.array([p0, v0, 0.5 * a0, c3, c4, c5])


@dataclass(frozen=True)
class Quintic:
    """Quintic maneuver of one joint: starts at ``t0`` in (p0, v0, a0), rests at ``pf`` from
    ``t0 + duration`` on."""

    t0: float
    p0: float
    v0: float
    a0: float
    pf: float
    duration: float
    coefficients: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        coeffs = quintic_coefficients(self.p0, self.v0, self.a0, self.pf, self.duration)
        object.__setattr__(self, "coefficients", coeffs)

    @property
    def t_end(self) -> float:
        """End time ``t0 + duration`` (s)."""
        return self.t0 + self.duration

    def sample(self, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Vectorized ``(positions, velocities, accelerations)`` at the times ``t``."""
        t_arr = np.atleast_1d(np.asarray(t, dtype=float))
        tau = np.clip(t_arr - self.t0, 0.0, self.duration)
        after = t_arr - self.t0 >= self.duration
        c = self.coefficients
        poly = np.polynomial.polynomial.polyval
        p = poly(tau, c)
        v = poly(tau, c[1:] * np.arange(1.0, 6.0))
        a = poly(tau, c[2:] * np.array([2.0, 6.0, 12.0, 20.0]))
        return (np.where(after, self.pf, p), np.where(after, 0.0, v), np.where(after, 0.0, a))

    def evaluate(self, t: float) -> tuple[float, float, float]:
        """``(position, velocity, acceleration)`` at the time ``t`` (s)."""
        p, v, a = self.sample(t)
        return (float(p[0]), float(v[0]), float(a[0]))

    def position(self, t: float) -> float:
        """Position at time ``t``."""
        return self.evaluate(t)[0]

    def velocity(self, t: float) -> float:
        """Velocity at time ``t``."""
        return self.evaluate(t)[1]

    def acceleration(self, t: float) -> float:
        """Acceleration at time ``t``."""
        return self.evaluate(t)[2]
