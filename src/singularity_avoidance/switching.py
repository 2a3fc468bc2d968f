"""The switching rule as guard and invariant text (paper §IV, with optional hysteresis).

Paper's rule (``hysteresis = 0``, the default): a location whose determinant depends on joints
is left when ``γ_s < γ_tol``; a type-3 location (constant determinant) when the others' γ sum
to ``γ_saf``; the edge to the location of largest γ among the others fires::

    invariant(s) = γ_s ≥ γ_tol                       (type 3: Σ_{k≠s} γ_k ≤ γ_saf)
    guard(s → T) = not invariant(s) and γ_T ≥ γ_k for every other k

With a re-entry margin ``h > 0`` (``avoidance.switching.hysteresis``) a state with a
non-constant determinant is *admissible* as a target only when ``γ_T ≥ γ_entry = γ_tol + h``;
constant-determinant (type-3) states are always admissible. The target is the admissible
location of largest γ; the type-3 state is the fallback when no other one is admissible::

    guard(s → T) = not invariant(s) and γ_T ≥ γ_entry and γ_T ≥ γ_k ∀k        (T non-constant)
    guard(s → C) = not invariant(s) and (γ_k < γ_entry or γ_C ≥ γ_k) ∀k non-constant
                   and γ_C ≥ γ_c ∀c constant                                  (C constant)

and a type-3 location also stays while no other location is admissible:
``Σ_{k≠s} γ_k ≤ γ_saf or γ_k < γ_entry ∀k`` (when L has no other constant state). A state is
thus left at γ_tol and re-entered only at γ_tol + h: the hysteresis band. Whenever an
invariant fails one edge is enabled, provided L holds a constant state or an admissible one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

__all__ = ["SwitchingRule"]


@dataclass(frozen=True)
class SwitchingRule:
    """Invariant and guard texts over the signals ``gamma_<state>`` and the parameters
    ``gamma_tol``, ``gamma_saf`` and (with hysteresis) ``gamma_entry``."""

    locations: tuple[str, ...]
    constant: frozenset[str]
    hysteresis: float = 0.0

    @classmethod
    def of(
        cls, locations: Sequence[str], is_constant: Callable[[str], bool], hysteresis: float
    ) -> SwitchingRule:
        """The rule for ``locations``; ``is_constant`` tells the type-3 states."""
        return cls(tuple(locations), frozenset(s for s in locations if is_constant(s)), float(hysteresis))

    @property
    def uses_entry(self) -> bool:
        """Whether the texts use the parameter ``gamma_entry``."""
        return self.hysteresis > 0.0

    def _others(self, s: str) -> list[str]:
        return [k for k in self.locations if k != s]

    def leave(self, s: str) -> str:
        """Condition under which location ``s`` must be left."""
        if s in self.constant:
            total = " + ".join(f"gamma_{k}" for k in self._others(s)) or "0"
            return f"{total} >= gamma_saf"  # with hysteresis the guards add γ_T ≥ γ_entry
        return f"gamma_{s} < gamma_tol"

    def invariant(self, s: str) -> str:
        """Invariant of location ``s``."""
        if s in self.constant:
            total = " + ".join(f"gamma_{k}" for k in self._others(s)) or "0"
            stay_blocked = self._nothing_admissible(s)
            return f"{total} <= gamma_saf or {stay_blocked}" if stay_blocked else f"{total} <= gamma_saf"
        return f"gamma_{s} >= gamma_tol"

    def _nothing_admissible(self, s: str) -> str:
        """With hysteresis, in the only constant state ``s``: "no other state is admissible"."""
        if not self.uses_entry or any(k in self.constant for k in self._others(s)):
            return ""
        return " and ".join(f"gamma_{k} < gamma_entry" for k in self._others(s))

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
