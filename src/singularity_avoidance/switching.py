"""The switching rule as guard and invariant text (paper §IV, optionally with admissible targets).

Paper's rule (``entry_margin = None``, the default): a location whose determinant depends on
joints is left when ``γ_s < γ_tol``; a type-3 location (constant determinant) when the others'
γ sum to ``γ_saf``; the edge to the location of largest γ among the others fires, even when
that γ is below γ_tol (the state entered is then left at once)::

    invariant(s) = γ_s ≥ γ_tol                       (type 3: Σ_{k≠s} γ_k ≤ γ_saf)
    guard(s → T) = not invariant(s) and γ_T ≥ γ_k for every other k

With an entry margin ``h ≥ 0`` (``avoidance.switching.entry_margin``) a state with a
non-constant determinant is *admissible* as a target only when ``γ_T ≥ γ_entry = γ_tol + h``;
constant-determinant (type-3) states are always admissible. The target is the admissible
location of largest γ, the type-3 state the fallback when no other one is admissible::

    guard(s → T) = not invariant(s) and γ_T ≥ γ_entry and γ_T ≥ γ_k ∀k        (T non-constant)
    guard(s → C) = not invariant(s) and (γ_k < γ_entry or γ_C ≥ γ_k) ∀k non-constant
                   and γ_C ≥ γ_c ∀c constant                                  (C constant)

and a type-3 location (the only one of L) stays while no other location is admissible:
``min(Σ_{k≠s} γ_k − γ_saf, max_k γ_k − γ_entry) ≤ 0`` (one atom: it changes truth exactly when
"Σ ≤ γ_saf or every γ_k < γ_entry" does). A state is thus left at γ_tol and re-entered only at
γ_tol + h: for h > 0 a hysteresis band. Whenever an invariant fails one edge is enabled,
provided L holds a constant state or an admissible one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

__all__ = ["SwitchingRule"]


@dataclass(frozen=True)
class SwitchingRule:
    """Invariant and guard texts over the signals ``gamma_<state>`` and the parameters
    ``gamma_tol``, ``gamma_saf`` and (with an entry margin) ``gamma_entry``."""

    locations: tuple[str, ...]
    constant: frozenset[str]
    entry_margin: float | None = None

    @classmethod
    def of(
        cls, locations: Sequence[str], is_constant: Callable[[str], bool], entry_margin: float | None
    ) -> SwitchingRule:
        """The rule for ``locations``; ``is_constant`` tells the type-3 states."""
        margin = None if entry_margin is None else float(entry_margin)
        return cls(tuple(locations), frozenset(s for s in locations if is_constant(s)), margin)

    @property
    def uses_entry(self) -> bool:
        """Whether the texts use the parameter ``gamma_entry`` (admissible targets)."""
        return self.entry_margin is not None

    def _others(self, s: str) -> list[str]:
        return [k for k in self.locations if k != s]

    def _total(self, s: str) -> str:
        return " + ".join(f"gamma_{k}" for k in self._others(s)) or "0"

    def _sole_constant_with_entry(self, s: str) -> bool:
        others = self._others(s)
        return self.uses_entry and bool(others) and not any(k in self.constant for k in others)

    def leave(self, s: str) -> str:
        """Condition under which location ``s`` must be left (with admissible targets, a
        type-3 location's guards add ``γ_T ≥ γ_entry``)."""
        if s in self.constant:
            return f"{self._total(s)} >= gamma_saf"
        return f"gamma_{s} < gamma_tol"

    def invariant(self, s: str) -> str:
        """Invariant of location ``s``."""
        if s not in self.constant:
            return f"gamma_{s} >= gamma_tol"
        if not self._sole_constant_with_entry(s):
            return f"{self._total(s)} <= gamma_saf"
        others = self._others(s)
        gammas = ", ".join(f"gamma_{k}" for k in others)
        best = gammas if len(others) == 1 else f"max({gammas})"
        return f"min({self._total(s)} - gamma_saf, {best} - gamma_entry) <= 0"

    def guard(self, s: str, target: str) -> str:
        """Guard of the edge ``s → target``."""
        rivals = [k for k in self.locations if k not in (s, target)]
        parts = [self.leave(s)]
        if not self.uses_entry:
            parts += [f"gamma_{target} >= gamma_{k}" for k in rivals]
        elif target in self.constant:
            for k in rivals:
                if k in self.constant:
                    parts.append(f"gamma_{target} >= gamma_{k}")
                else:
                    parts.append(f"(gamma_{k} < gamma_entry or gamma_{target} >= gamma_{k})")
        else:
            parts.append(f"gamma_{target} >= gamma_entry")
            parts += [f"gamma_{target} >= gamma_{k}" for k in rivals]
        return " and ".join(parts)
