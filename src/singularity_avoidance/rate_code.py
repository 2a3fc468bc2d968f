"""Straight-line Python for the joint rates of one kinematic state (the flow's hot path).

:func:`joint_rate_function` writes, for a planar chain, one state's primary and secondary
joints and a task, the function ``rates(t, yl)`` of the flow ``Ψs = −Ns⁻¹ Np Ψp``: the
forward kinematics of :meth:`.fast_kinematics.FastChain.columns`, the quintics of
:func:`.dynamics.quintic_rate`, the task of :meth:`.task.EndEffectorTask.pose_and_rate`, the
CLIK twist and Cramer's rule of :func:`.fast_kinematics.solve3`, unrolled for that chain and
state. It is the loop-based path written out: the same floating-point operations in the same
order, so the same floats wherever they are finite (a zero's sign aside). What the
generation removes is work whose result is known from the geometry alone: a product by a
constant 0 or 1 of the chain's axes, offsets and columns, the forward kinematics before the
first revolute joint. (With a non-finite rate the loop-based path's ``0 * inf`` gives
``nan`` where the generated code has no product; the run stops as non-finite either way.)

Conventions: ``yl`` is the state as a list of floats, the joints first (metres, radians),
then the maneuver plans (6 floats per joint, :data:`.dynamics.PLAN_FIELDS`); ``rates``
returns the n joint rates (m/s, rad/s) in joint order, or ``None`` where the secondary
matrix is singular by :func:`.fast_kinematics.solve3`'s test (the caller raises the error).
The task's numbers and the CLIK gain are names of the function's namespace, so a campaign
that varies them reuses the compiled code; the chain's geometry is written into the code.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any

from .fast_kinematics import FastChain

__all__ = ["RateFunction", "joint_rate_function", "joint_rate_source"]

#: ``rates(t, yl)``: the joint rates, or ``None`` where the secondary matrix is singular.
RateFunction = Callable[[float, list[float]], "list[float] | None"]

#: A value while the code is written: a float known now, or the name of a local variable.
Value = float | str

#: Plan fields per joint (t0, p0, v0, a0, pf, T), as in :data:`.dynamics.PLAN_FIELDS`.
_PLAN_SIZE = 6


class _Writer:
    """Lines of one function body; arithmetic on :data:`Value` that folds what is known."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self._count = 0

    def emit(self, line: str, indent: int = 1) -> None:
        self.lines.append("    " * indent + line)

    def bind(self, value: Value, stem: str = "v") -> Value:
        """``value`` as a constant or a single name (a compound expression gets a local)."""
        if isinstance(value, float) or value.isidentifier():
            return value
        self._count += 1
        name = f"_{stem}{self._count}"  # "_": apart from the plain locals of the quintics and the task
        self.emit(f"{name} = {value}")
        return name

    @staticmethod
    def text(value: Value) -> str:
        return repr(value) if isinstance(value, float) else value

    def mul(self, a: Value, b: Value) -> Value:
        if isinstance(a, float) and isinstance(b, float):
            return a * b
        if a == 0.0 or b == 0.0:  # (a finite other factor)
            return 0.0
        if a == 1.0:
            return b
        if b == 1.0:
            return a
        return f"({self.text(a)} * {self.text(b)})"

    def add(self, a: Value, b: Value) -> Value:
        if isinstance(a, float) and isinstance(b, float):
            return a + b
        if a == 0.0:
            return b
        if b == 0.0:
            return a
        return f"({self.text(a)} + {self.text(b)})"

    def sub(self, a: Value, b: Value) -> Value:
        if isinstance(a, float) and isinstance(b, float):
            return a - b
        if b == 0.0:
            return a
        if a == 0.0:
            return f"(-{self.text(b)})"
        return f"({self.text(a)} - {self.text(b)})"

    def neg(self, a: Value) -> Value:
        return -a if isinstance(a, float) else f"(-{a})"

    def det3(self, a: Sequence[Value], b: Sequence[Value], c: Sequence[Value]) -> Value:
        """:func:`.fast_kinematics.det3`, term by term."""
        first = self.mul(a[0], self.sub(self.mul(b[1], c[2]), self.mul(b[2], c[1])))
        second = self.mul(b[0], self.sub(self.mul(a[1], c[2]), self.mul(a[2], c[1])))
        third = self.mul(c[0], self.sub(self.mul(a[1], b[2]), self.mul(a[2], b[1])))
        return self.add(self.sub(first, second), third)

    def square(self, a: Sequence[Value]) -> Value:
        return self.add(self.add(self.mul(a[0], a[0]), self.mul(a[1], a[1])), self.mul(a[2], a[2]))


def _kinematics(w: _Writer, chain: FastChain) -> tuple[tuple[Value, Value, Value], list[tuple[Value, ...]]]:
    """The pose and the joint screws, as :meth:`FastChain.columns` computes them."""
    x: Value = 0.0
    y: Value = 0.0
    theta: Value = 0.0
    turned = False  # cos and sin of theta not written yet (only where they are used)
    c: Value = 1.0
    s: Value = 0.0
    cols: list[tuple[Value, ...]] = []

    def rotation() -> tuple[Value, Value]:
        nonlocal c, s, turned
        if turned:
            c, s, turned = w.bind(f"_cos({theta})", "c"), w.bind(f"_sin({theta})", "s"), False
        return c, s

    def shift(ox: float, oy: float) -> None:
        nonlocal x, y
        c, s = rotation()
        x = w.bind(w.add(x, w.sub(w.mul(c, ox), w.mul(s, oy))), "x")
        y = w.bind(w.add(y, w.add(w.mul(s, ox), w.mul(c, oy))), "y")

    for i in range(chain.n):
        ox, oy = chain.offsets[i]
        if ox != 0.0 or oy != 0.0:
            shift(ox, oy)
        q = f"q{i}"
        if chain.revolute[i]:
            cols.append((1.0, y, w.bind(w.neg(x), "m")))
            theta = w.bind(w.add(theta, q), "th")
            turned = True
        else:
            ax, ay = chain.axes[i]
            c, s = rotation()
            ux = w.bind(w.sub(w.mul(c, ax), w.mul(s, ay)), "ux")
            uy = w.bind(w.add(w.mul(s, ax), w.mul(c, ay)), "uy")
            cols.append((0.0, ux, uy))
            x = w.bind(w.add(x, w.mul(q, ux)), "x")
            y = w.bind(w.add(y, w.mul(q, uy)), "y")
    ex, ey = chain.end_effector_offset
    if ex != 0.0 or ey != 0.0:
        shift(ex, ey)
    return (x, y, theta), cols


def _quintic(w: _Writer, j: int, base: int) -> str:
    """The rate of primary joint ``j`` from its plan at ``yl[base:base+6]``
    (:func:`.dynamics.quintic_rate`)."""
    rate = f"w{j}"
    w.emit(f"T = yl[{base + 5}]")
    w.emit(f"tau = t - yl[{base}]")
    w.emit("if tau >= T or T <= 0.0:")
    w.emit(f"{rate} = 0.0", 2)
    w.emit("else:")
    body = [
        "if tau < 0.0:",
        "    tau = 0.0",
        f"p0 = yl[{base + 1}]",
        f"v0 = yl[{base + 2}]",
        f"a0 = yl[{base + 3}]",
        f"d = yl[{base + 4}] - p0",
        "k = 3.0 * a0 * T",
        "c3 = (20.0 * d - (12.0 * v0 + k) * T) / (2.0 * T**3)",
        "c4 = (-30.0 * d + (16.0 * v0 + k) * T) / (2.0 * T**4)",
        "c5 = (12.0 * d - (6.0 * v0 + a0 * T) * T) / (2.0 * T**5)",
        f"{rate} = v0 + tau * (a0 + tau * (3.0 * c3 + tau * (4.0 * c4 + tau * 5.0 * c5)))",
    ]
    for line in body:
        w.emit(line, 2)
    return rate


def _task(w: _Writer, moves: Sequence[tuple[int, bool]]) -> tuple[list[str], list[Value]]:
    """Desired pose and rate (:meth:`.task.EndEffectorTask.pose_and_rate`); move ``m`` reads
    ``START{m}``, ``SPAN{m}``, ``D{m}`` and the pose starts at ``XI0_0..2``."""
    p = [f"pd{k}" for k in range(3)]
    v: list[Value] = [0.0, 0.0, 0.0]
    for k in range(3):
        w.emit(f"{p[k]} = XI0_{k}")
    for m, (k, quintic) in enumerate(moves):
        rate = f"vd{k}"
        w.emit(f"s = (t - START{m}) / SPAN{m}")
        w.emit("if s <= 0.0:")
        w.emit(f"dv{m} = 0.0", 2)
        w.emit("elif s >= 1.0:")
        w.emit(f"{p[k]} = {p[k]} + D{m} * 1.0", 2)
        w.emit(f"dv{m} = 0.0", 2)
        w.emit("else:")
        f, df = (("s**3 * (10 - 15 * s + 6 * s * s)", "30 * s * s * (1 - s) ** 2") if quintic
                 else ("3 * s * s - 2 * s**3", "6 * s * (1 - s)"))
        w.emit(f"{p[k]} = {p[k]} + D{m} * ({f})", 2)
        w.emit(f"dv{m} = D{m} * ({df}) / SPAN{m}", 2)
        # v[k] += d * df / span, also when df is 0 (the reference path adds that zero too)
        w.emit(f"{rate} = {w.text(v[k])} + dv{m}")
        v[k] = rate
    return p, v


def joint_rate_source(
    chain: FastChain, primary: Sequence[int], secondary: Sequence[int], moves: Sequence[tuple[int, bool]]
) -> str:
    """The source of ``rates(t, yl)`` (see the module docstring); ``moves`` gives each task
    move's coordinate (0 x_e, 1 y_e, 2 φ_e) and whether its profile is quintic."""
    w = _Writer()
    n = chain.n
    if n:
        w.emit(f"{', '.join(f'q{i}' for i in range(n))}{',' if n == 1 else ''} = yl[:{n}]")
    (x_e, y_e, phi_e), cols = _kinematics(w, chain)
    rates: dict[int, Value] = {j: _quintic(w, j, n + _PLAN_SIZE * j) for j in primary}
    (xd, yd, phid), (vx, vy, vphi) = _task(w, moves)
    # Ψ*e = ξ̇d + K (ξd − ξ), in the order of the virtual columns −$φe, −$ye, −$xe
    psi = [w.bind(w.add(v, w.mul("K", w.sub(d, e))), "psi") for v, d, e in
           ((vphi, phid, phi_e), (vy, yd, y_e), (vx, xd, x_e))]
    virtual = [(-1.0, w.bind(w.neg(y_e), "m"), x_e), (0.0, 0.0, -1.0), (0.0, -1.0, 0.0)]
    network = [*cols, *virtual]
    r: list[Value] = [0.0, 0.0, 0.0]
    for column, rate in [*((cols[j], rates[j]) for j in primary), *zip(virtual, psi, strict=True)]:
        for k in range(3):
            r[k] = w.bind(w.sub(r[k], w.mul(column[k], rate)), f"r{k}_")
    a, b, c = (network[i] for i in secondary)
    det = w.bind(w.det3(a, b, c), "det")
    bound = w.bind(f"_sqrt({w.text(w.mul(w.mul(w.square(a), w.square(b)), w.square(c)))})", "bound")
    w.emit(f"if not abs({w.text(det)}) > RTOL * {w.text(bound)}:")
    w.emit("return None", 2)
    solved = [w.det3(r, b, c), w.det3(a, r, c), w.det3(a, b, r)]
    for i, value in zip(secondary, solved, strict=True):
        rates[i] = w.bind(f"{w.text(value)} / {w.text(det)}", f"w{i}_")
    w.emit(f"return [{', '.join(w.text(rates.get(j, 0.0)) for j in range(n))}]")
    return "def rates(t, yl):\n" + "\n".join(w.lines) + "\n"


#: :func:`joint_rate_source` remembered by the chain's geometry (chains compare by it): the
#: examples of a campaign share their sources.
_source = lru_cache(maxsize=256)(joint_rate_source)


@lru_cache(maxsize=256)
def _compiled(source: str) -> Any:
    return compile(source, "<joint rates>", "exec")


def joint_rate_function(
    chain: FastChain,
    primary: Sequence[int],
    secondary: Sequence[int],
    moves: Sequence[tuple[int, float, float, float, bool]],
    xi0: Sequence[float],
    gain: float,
    rtol: float,
) -> RateFunction:
    """``rates(t, yl)`` of one state: ``moves`` as :attr:`.task.EndEffectorTask.hot_moves`
    (coordinate, start (s), span (s), displacement, quintic), ``xi0`` the task's start pose,
    ``gain`` the CLIK gain K (1/s), ``rtol`` :func:`.fast_kinematics.solve3`'s singularity
    tolerance. The compiled code is shared by every chain with the same geometry."""
    if len(secondary) != 3:
        raise ValueError(f"a kinematic state has 3 secondary joints, got {len(secondary)}")
    source = _source(chain, tuple(primary), tuple(secondary), tuple((m[0], m[4]) for m in moves))
    namespace: dict[str, Any] = {"_cos": math.cos, "_sin": math.sin, "_sqrt": math.sqrt,
                                 "K": float(gain), "RTOL": float(rtol)}
    for k in range(3):
        namespace[f"XI0_{k}"] = float(xi0[k])
    for m, (_, start, span, d, _) in enumerate(moves):
        namespace.update({f"START{m}": float(start), f"SPAN{m}": float(span), f"D{m}": float(d)})
    exec(_compiled(source), namespace)  # our own generated source: no input text in it
    fn: RateFunction = namespace["rates"]
    return fn
