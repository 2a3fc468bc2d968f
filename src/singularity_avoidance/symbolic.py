"""Symbolic network matrix and canonical secondary determinants (sympy).

Joint variables and length parameters are real sympy symbols named as in the chain (``x``,
``phi``, ``q1`` …; ``a1``, ``a2`` …). The robot's columns are built with the conventions of
:mod:`.twists` about the world origin (sign +1); |det Ns| does not depend on either choice.

A determinant is put in a canonical form: expanded, products and powers of sines and cosines
turned into sums (:func:`sympy.simplify.fu.TR8`) until a fixed point. The result is a sum of
``coefficient · sin/cos(linear form in the angles)`` (polynomial in prismatic variables and
lengths), where like terms have merged: it is identically zero exactly when it is ``0``, and it
depends on a joint exactly when that joint's symbol appears. For the 2P4R it gives the paper's
``a1*a2*sin(q2)``, ``a1*sin(phi + q1) + a2*sin(phi + q1 + q2)``, ``a1*cos(phi + q1)``, ``1``.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp
from sympy.simplify.fu import TR8

from singularity_avoidance.chain import PlanarChain

__all__ = [
    "canonical_trig",
    "exact_parameter_values",
    "joint_symbols",
    "parameter_symbols",
    "symbolic_determinant",
    "symbolic_robot_network",
]


def joint_symbols(chain: PlanarChain) -> tuple[sp.Symbol, ...]:
    """Real symbols of the joint variables, in chain order."""
    return tuple(sp.Symbol(name, real=True) for name in chain.names)


def parameter_symbols(chain: PlanarChain) -> dict[str, sp.Symbol]:
    """Real symbols of the length parameters, by name."""
    return {name: sp.Symbol(name, real=True) for name in chain.parameters}


def exact_parameter_values(chain: PlanarChain) -> dict[sp.Symbol, sp.Rational]:
    """Length parameter symbol → exact rational value (from the value's shortest repr)."""
    return {sp.Symbol(k, real=True): sp.Rational(repr(v)) for k, v in chain.parameters.items()}


def _exact(value: float) -> sp.Expr:
    return sp.Rational(repr(float(value)))


def _offset_expr(offset: tuple[float, float], symbols: tuple[str | None, str | None]) -> sp.Matrix:
    return sp.Matrix([sp.Symbol(s, real=True) if s is not None else sp.Integer(0) for s in symbols])


def _rotate(theta: sp.Expr, v: sp.Matrix) -> sp.Matrix:
    c, s = sp.cos(theta), sp.sin(theta)
    return sp.Matrix([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def symbolic_robot_network(chain: PlanarChain) -> sp.Matrix:
    """(3, n) symbolic normalized screws of the joints (reference O = world origin).

    Prismatic axes are exact: the given components as decimal rationals, divided by their
    exact norm.
    """
    q = joint_symbols(chain)
    origin = sp.Matrix([0, 0])
    theta: sp.Expr = sp.Integer(0)
    cols = []
    for i, joint in enumerate(chain.joints):
        origin = origin + _rotate(theta, _offset_expr(joint.offset, joint.offset_symbols))
        if joint.is_revolute:
            cols.append(sp.Matrix([1, origin[1], -origin[0]]))
            theta = theta + q[i]
        else:
            assert joint.axis_given is not None
            ax, ay = (_exact(c) for c in joint.axis_given)
            norm = sp.sqrt(ax**2 + ay**2)
            u = _rotate(theta, sp.Matrix([ax / norm, ay / norm]))
            cols.append(sp.Matrix([0, u[0], u[1]]))
            origin = origin + q[i] * u
    return sp.Matrix.hstack(*cols)


def canonical_trig(expr: sp.Expr, max_rounds: int = 10) -> sp.Expr:
    """Expand and linearize products of sines/cosines (TR8) until a fixed point."""
    current = sp.expand(expr)
    for _ in range(max_rounds):
        nxt = sp.expand(TR8(current))
        if nxt == current:
            break
        current = nxt
    return current


def symbolic_determinant(
    chain: PlanarChain, secondary: Sequence[str], network: sp.Matrix | None = None
) -> sp.Expr:
    """Canonical det Ns of the secondary joints ``secondary`` (columns in the given order)."""
    full = symbolic_robot_network(chain) if network is None else network
    ns = sp.Matrix.hstack(*[full[:, chain.index(name)] for name in secondary])
    return canonical_trig(ns.det(method="berkowitz"))
