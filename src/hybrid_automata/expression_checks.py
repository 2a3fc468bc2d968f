"""Value checks of translated expressions: numbers within the float range, no undefined
values, constants that are finite real numbers; and the shortening of texts for messages."""

from __future__ import annotations

import math

import sympy

from .errors import ExpressionError

_FLOAT_MAX = 1.7976931348623157e308


def _check_numbers(sym: sympy.Basic, text: str, where: str) -> None:
    """Every exact number (integer or fraction) in ``sym`` must be within the float range: a
    huge integer, written or made by exact arithmetic (``10**300*10**300``), cannot be
    compiled (Python limits integer-to-text conversion). Floats beyond the range that sympy
    makes by distributing (``1e308*(x + 10)``) are left to the run, which reports them."""
    for number in sym.atoms(sympy.Rational):
        ok = abs(number.p) <= _FLOAT_MAX and number.q <= _FLOAT_MAX
        if not ok:
            raise ExpressionError(
                f"{where + ': ' if where else ''}expression {_short(text)!r}: a number outside the "
                "floating-point range (about ±1.8e308)"
            )


def _short(text: str, limit: int = 80) -> str:
    """``text`` cut to ``limit`` characters for messages."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _check_value(sym: sympy.Basic, text: str, where: str, context: str = "") -> None:
    """Reject ``sym`` when it is undefined (division by zero), holds an out-of-range number,
    or is a constant that is not a finite real number; ``context`` ends the message."""
    _check_numbers(sym, text, where)
    prefix = f"{where}: " if where else ""
    if sym.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise ExpressionError(
            f"{prefix}expression {_short(text)!r} is undefined{context} (division by zero?)"
        )
    if sym.free_symbols:
        try:
            never_real = sym.is_extended_real is False
        except RecursionError:  # pragma: no cover - the depth limit keeps trees small
            never_real = False
        if never_real:
            raise ExpressionError(f"{prefix}expression {_short(text)!r} is never a real number{context}")
    else:
        try:
            value = complex(sym.evalf())
        except (TypeError, ValueError, OverflowError, RecursionError):
            value = complex(math.nan)
        if value.imag != 0 or not math.isfinite(value.real):
            shown = f" (it evaluates to {value:.6g})" if math.isfinite(abs(value)) else ""
            raise ExpressionError(
                f"{prefix}expression {_short(text)!r} is not a finite real number{context}{shown}"
            )
