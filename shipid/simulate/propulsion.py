"""What drives the ship ahead during a manoeuvre: the propeller at a held rate, or a held thrust.

Three modes, chosen from what the vessel file holds (``mode="auto"``):

- ``"propeller"`` — the vessel file has a propeller model (:class:`shipid.vessel.PropellerModel`) and
  its manoeuvring model a thrust term: the rate n is held at the approach value n₀ (the n whose
  thrust balances surge at the approach speed) and the thrust follows the speed through the water,
  T = ρ n₀² D⁴ K_T(u_r/(n₀ D)) — it rises as the ship slows in a turn, as a real fixed-rpm propeller's.
- ``"thrust"`` — a thrust term but no propeller model: the approach thrust T₀ is held.
- ``"surge force"`` — no thrust term (the propeller is lumped into the hull's surge force): a constant
  external surge force balancing the model's surge force at the approach speed is held.

The approach condition is straight running at U (m/s) through still water with the rudder amidships.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from shipid.errors import InputError

__all__ = ["Propulsion", "approach_propulsion", "PROPULSION_MODES", "steering_sign"]

PROPULSION_MODES = ("auto", "propeller", "thrust", "surge force")


@dataclass(frozen=True)
class Propulsion:
    """The propulsion of one manoeuvre.

    mode : "propeller", "thrust" or "surge force"; U : approach speed (m/s); n : held rate (1/s,
    propeller mode, else None); thrust : approach thrust T₀ (N, 0 without a thrust term);
    surge_force : held external surge force (N, "surge force" mode, else 0).
    """

    mode: str
    U: float
    n: float | None
    thrust: float
    surge_force: float

    def describe(self) -> str:
        if self.mode == "propeller":
            return (f"propeller at a held rate n = {self.n:.4g} 1/s ({60 * self.n:.4g} rpm), thrust from the identified "
                    f"K_T(J_s) (approach thrust {self.thrust / 1e3:.4g} kN at {self.U:.4g} m/s)")
        if self.mode == "thrust":
            return f"approach thrust held, T = {self.thrust / 1e3:.4g} kN (the vessel file has no propeller model)"
        return (f"constant surge force {self.surge_force / 1e3:.4g} kN balancing the model's surge force at "
                f"{self.U:.4g} m/s (the model has no thrust term: its X includes the propeller)")

    def to_dict(self) -> dict:
        return {**asdict(self), "description": self.describe()}


def _has_thrust_term(vessel) -> bool:
    nu0 = np.array([vessel.particulars.U0, 0.0, 0.0, 0.0])
    return bool(vessel.forces(nu0, thrust=1.0)[0] != vessel.forces(nu0, thrust=0.0)[0])


def approach_propulsion(vessel, U: float, mode: str = "auto") -> Propulsion:
    """The propulsion holding straight running at ``U`` (m/s): see the module text for the modes.

    Raises :class:`~shipid.errors.InputError` when ``mode`` asks for something the vessel file lacks.
    """
    if mode not in PROPULSION_MODES:
        raise InputError(f"unknown propulsion mode {mode!r}", column="propulsion", expected=", ".join(PROPULSION_MODES))
    U = float(U)
    nu0 = np.array([U, 0.0, 0.0, 0.0])
    thrust_term = _has_thrust_term(vessel)
    if mode == "auto":
        mode = "propeller" if vessel.propeller is not None and thrust_term else "thrust" if thrust_term else "surge force"
    if mode in ("propeller", "thrust") and not thrust_term:
        raise InputError(f"propulsion {mode!r} needs a model with a thrust term (XT); this model has none",
                         column="propulsion", expected="'surge force' or 'auto'")
    if mode == "propeller" and vessel.propeller is None:
        raise InputError("propulsion 'propeller' needs the vessel file's propeller section (K_T(J_s))",
                         column="propulsion", expected="'thrust' or 'auto', or a vessel fitted from a campaign with n and thrust")
    X0 = float(vessel.forces(nu0)[0])
    if mode == "surge force":
        return Propulsion("surge force", U, None, 0.0, -X0)
    per_newton = float(vessel.forces(nu0, thrust=1.0)[0]) - X0   # τ_H is linear in T (thrust deduction 1 − t)
    thrust0 = -X0 / per_newton
    if mode == "thrust":
        return Propulsion("thrust", U, None, thrust0, 0.0)
    try:
        n0 = vessel.propeller.rps_for_thrust(thrust0, U, vessel.particulars.rho)
    except ValueError as exc:
        raise InputError(f"the propeller cannot hold {U:g} m/s: {exc}", column="speed",
                         expected="a speed the propeller's K_T curve can reach ahead") from None
    return Propulsion("propeller", U, n0, thrust0, 0.0)


def steering_sign(vessel, propulsion: Propulsion) -> float:
    """+1 when a positive rudder angle turns this ship to starboard (a positive yaw moment), −1 if not
    (published coefficient sets differ: the Mariner's positive δ turns to port)."""
    nu0 = np.array([propulsion.U, 0.0, 0.0, 0.0])
    T = propulsion.thrust
    return 1.0 if vessel.forces(nu0, delta=0.01, thrust=T)[3] >= vessel.forces(nu0, delta=0.0, thrust=T)[3] else -1.0
