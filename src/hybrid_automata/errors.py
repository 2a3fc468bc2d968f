"""Error hierarchy of the framework.

Every defect the framework reports is a subclass of :class:`HybridAutomatonError`, so a
caller (the CLI in particular) can catch one root class and print a clean message. Each
subclass names one kind of defect; messages name the offending element and, where it helps,
list the valid alternatives.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "DuplicateNameError",
    "EvaluationError",
    "ExpressionError",
    "ExpressionSyntaxError",
    "FlowMismatchError",
    "ForbiddenExpressionError",
    "HybridAutomatonError",
    "InvalidInitialStateError",
    "InvalidOptionError",
    "ModelError",
    "OutputError",
    "PluginError",
    "SimulationError",
    "SpecError",
    "UnknownFunctionError",
    "UnknownLabelError",
    "UnknownLocationError",
    "UnknownNameError",
    "UnknownResetVariableError",
    "UnknownSymbolError",
    "UnknownVariableError",
    "known_list",
]


def known_list(names: Iterable[str]) -> str:
    """Return ``names`` sorted and comma-separated, or ``(none)`` when empty."""
    items = sorted(str(n) for n in names)
    return ", ".join(items) if items else "(none)"


class HybridAutomatonError(Exception):
    """Root of every error raised by the framework and its plug-ins."""


class ModelError(HybridAutomatonError):
    """An automaton definition is inconsistent (raised at construction)."""


class DuplicateNameError(ModelError):
    """Two elements of one kind share a name, or one name is used for two kinds."""


class UnknownNameError(ModelError):
    """A reference names an element that does not exist."""


class UnknownLocationError(UnknownNameError):
    """An edge, the initial condition or a reference names an unknown location."""


class UnknownVariableError(UnknownNameError):
    """A flow, state or reference names an unknown continuous variable."""


class UnknownLabelError(UnknownNameError):
    """An edge carries a label that is not in the automaton's label set A."""


class UnknownResetVariableError(UnknownVariableError):
    """A reset assigns a variable that is not a continuous variable of the automaton."""


class FlowMismatchError(ModelError):
    """A location's flow misses variables or defines variables that do not exist."""


class InvalidInitialStateError(ModelError):
    """The initial state misses variables, has non-finite values or violates the invariant."""


class InvalidOptionError(HybridAutomatonError):
    """A simulation or command option has an invalid value."""


class ExpressionError(HybridAutomatonError):
    """An expression of the safe expression language is invalid."""


class ExpressionSyntaxError(ExpressionError):
    """The expression text does not parse."""


class ForbiddenExpressionError(ExpressionError):
    """The expression uses a construct outside the allow-list (attributes, subscripts, ...)."""


class UnknownSymbolError(ExpressionError):
    """The expression names a symbol that is not a parameter, variable, input or signal."""


class UnknownFunctionError(ExpressionError):
    """The expression calls a function that is not in the allow-list."""


class SimulationError(HybridAutomatonError):
    """A simulation could not be set up or continued (not a termination cause)."""


class EvaluationError(SimulationError):
    """An expression cannot be evaluated at a point: division by zero, overflow, a value
    outside a function's real domain (``log(-1)``, ``acos(2)``), a complex or ``nan`` result.

    ``expression`` is the failing expression as written, ``t`` the time of the point (``None``
    when the failure does not depend on it), ``reason`` a short description (``"division by
    zero"``, ``"overflow ..."``, ``"nan"``, ...)."""

    def __init__(
        self, message: str, *, expression: str = "", t: float | None = None, reason: str = ""
    ) -> None:
        super().__init__(message)
        self.expression = expression
        self.t = t
        self.reason = reason


class SpecError(HybridAutomatonError):
    """A spec file is invalid. ``errors`` holds every problem found, already formatted as
    ``file:line:column: path: message``."""

    def __init__(self, errors: list[str]) -> None:
        self.errors = list(errors)
        super().__init__("\n".join(self.errors))


class OutputError(HybridAutomatonError, OSError):
    """An output file cannot be written. The message names the path the user gave; it is an
    ``OSError`` too, so callers that tolerate failed writes keep working."""

    def __init__(self, message: str) -> None:
        super().__init__(message)

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class PluginError(HybridAutomatonError):
    """A plug-in cannot be found, loaded or used."""
