"""The spec's ``avoidance:`` section: every reconstruction choice of the case study.

The paper (dos Santos et al., CCA 2006) leaves several points open; each is a field here with
a documented default, so a user can rerun the study under another reading of the paper by
editing the spec, not the code (see ``docs/reconstruction.md``). Units: seconds, metres,
radians.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["AvoidanceSpec", "ManeuverSpec", "RecoverySpec", "SwitchingSpec"]


class ManeuverSpec(BaseModel):
    """Quintic maneuvers of joints that become primary at a switch (eq. 9)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    duration: float = Field(default=12.0, gt=0.0, description="default maneuver duration T (s)")
    durations: dict[str, float] = Field(
        default_factory=dict, description="per-joint maneuver durations (s), overriding `duration`"
    )
    alpha: Literal["source", "target", "one"] = Field(
        default="source",
        description=(
            "where α = 1/γ of eq. 9 is evaluated: 'source' = γ of the state being left, at the "
            "switching instant (γ = γ_tol = 1, so pf = pi); 'target' = γ of the state entered; "
            "'one' = α = 1 (a keep-position quintic)"
        ),
    )
    start_acceleration: Literal["current", "zero"] = Field(
        default="current",
        description=(
            "initial acceleration a0 of a maneuver quintic: 'current' = the joint's acceleration "
            "at the switch (the paper's reading: acceleration and velocity continuous); 'zero' = "
            "a0 = 0 (velocity still continuous, the acceleration may jump; stops the growth of a "
            "switching cascade, docs/robust-switching.md)"
        ),
    )
    alpha_joints: list[str] | None = Field(
        default=None,
        description=(
            "joints whose final position is scaled by α (pf = α·pi); the others get a "
            "keep-position quintic (pf = pi). Default: every joint"
        ),
    )


class RecoverySpec(BaseModel):
    """What the arm does on entering a state whose determinant is constant (type 3, e.g. q3).

    There every arm joint is primary and the base carries the end-effector, so the arm is free
    to change posture. Read literally, eq. 9 leaves it where it is, and the automaton can never
    return to q0 (docs/reconstruction.md, open point 6). ``mode``:

    * ``hold``: the newly primary joints follow the ordinary eq. 9 maneuvers (the literal
      reading; joints already primary keep their maneuver);
    * ``home``: the joints in ``joints`` (default: every joint that is primary in the type-3
      state) move by quintics of ``duration`` back to their initial posture;
    * ``posture``: the joints listed in ``posture`` move by quintics of ``duration`` to the given
      values; ``sign: velocity`` takes each target's sign from the joint's velocity at the
      switch (``initial``: from its initial value; ``as_given``: unchanged).

    Every recovery quintic starts from the joint's current position, velocity and acceleration.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    mode: Literal["hold", "home", "posture"] = "home"
    joints: list[str] | None = Field(default=None, description="joints sent home (mode home)")
    posture: dict[str, float] = Field(default_factory=dict, description="targets (mode posture)")
    sign: Literal["velocity", "initial", "as_given"] = "as_given"
    duration: float = Field(default=6.0, gt=0.0, description="recovery quintic duration (s)")


class SwitchingSpec(BaseModel):
    """Robustness options of the switching rule (docs/robust-switching.md); the defaults are
    the paper's rule."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    entry_margin: float | None = Field(
        default=None,
        ge=0.0,
        description=(
            "null: the paper's rule (the state of largest γ is entered even when its γ is below "
            "γ_tol). A number h >= 0: a state whose determinant depends on joints is a target "
            "only when its γ >= γ_tol + h (the parameter gamma_entry), the type-3 state being the "
            "fallback; states are still left at γ_tol, so h > 0 is a hysteresis band"
        ),
    )


class AvoidanceSpec(BaseModel):
    """The singularity-avoidance automaton: locations L, thresholds, maneuvers, tie-break."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    locations: list[str] = Field(min_length=1, description="kinematic states used as locations L")
    initial: str | None = Field(default=None, description="initial location (default: the first)")
    gamma_tol: float = Field(default=1.0, gt=0.0, description="γ_tol: invariant γ_i ≥ γ_tol")
    gamma_saf: float = Field(
        default=2.2, gt=0.0, description="γ_saf: leave a type-3 state when Σ others' γ ≥ γ_saf"
    )
    clik_gain: float = Field(default=1.0, ge=0.0, description="K of Ψ*e = Ψe + K(ξd − ξ) (1/s)")
    maneuver: ManeuverSpec = ManeuverSpec()
    recovery: RecoverySpec = RecoverySpec()
    switching: SwitchingSpec = SwitchingSpec()
    tie_break: list[str] | None = Field(
        default=None,
        description="preference order among targets of equal γ (default: the order of `locations`)",
    )
    accel_step: float = Field(
        default=1e-5, gt=0.0, description="time step (s) of the central difference giving joint accelerations"
    )
