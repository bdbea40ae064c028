"""The AHP-K study's cost and emission model (the paper's eqs. 1–5 and Table 1).

Thrust → power through the bollard point (696.61 kN at 4 MW per unit of the rig's thrusters):
``linear`` (the paper: P = P_b·|T|/T_b, which overestimates the power at low thrust) or ``momentum``
(P = P_b·(|T|/T_b)^1.5, momentum theory).  With the energy E_T = Σ P(t)·Δt of the thruster, logged at
1 Hz as in the paper, the engine's energy is E_E = E_T/η and

    M_oil = E_T/(E_oil·η)       (2)      M_CO2 = M_oil·F_CO2   (3)
    M_NOx = M_oil·F_NOx         (4)      T_cost = M_oil·C      (5)

E_oil, the lower heating value of marine diesel oil, is not given in the paper: 42.7 MJ/kg (a typical
MDO value [assumption]; with η = 0.3 it means 281 g of MDO per kWh of thrust power).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["CostModel", "thrust_power"]


@dataclass(frozen=True)
class CostModel:
    """Table 1 of the paper, with the thrust–power relation and the energy density of MDO."""

    bollard_thrust: float = 696.61e3     # N per thruster unit at its rated power
    bollard_power: float = 4.0e6         # W per unit
    power_law: str = "linear"            # "linear" (the paper) | "momentum" (P ∝ |T|^1.5)
    efficiency: float = 0.3              # engine → thruster, η
    energy_density: float = 42.7e6       # J/kg, E_oil of MDO [assumption: not in the paper]
    price: float = 520.0                 # $/t of MDO, C
    co2_per_t: float = 3.17              # t CO2 per t MDO, F_CO2
    nox_kg_per_t: float = 50.0           # kg NOx per t MDO, F_NOx
    log_interval: float = 1.0            # s, the paper's cost logger runs at 1 Hz

    def __post_init__(self):
        if self.power_law not in ("linear", "momentum"):
            raise ValueError("power_law must be 'linear' or 'momentum'")
        for name in ("bollard_thrust", "bollard_power", "efficiency", "energy_density", "log_interval"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive")

    def power(self, thrust):
        """Thruster power (W) for thrust magnitude(s) ``thrust`` (N), numpy or casadi."""
        return thrust_power(thrust, self.bollard_thrust, self.bollard_power, self.power_law)

    def account(self, energy_J: float) -> dict:
        """MDO (t), cost ($), CO2 (t), NOx (kg) for thruster energy ``energy_J`` (J)."""
        mdo_kg = energy_J / (self.energy_density * self.efficiency)
        mdo_t = mdo_kg / 1000.0
        return {"energy_MWh": energy_J / 3.6e9, "mdo_t": mdo_t, "cost_usd": mdo_t * self.price,
                "co2_t": mdo_t * self.co2_per_t, "nox_kg": mdo_t * self.nox_kg_per_t}

    def energy(self, t, power, mask=None) -> float:
        """Σ P(t_k)·Δt over the 1 Hz log (J): the samples of ``power`` (W) at times ``t`` (s) that fall on
        the logging grid, optionally only where ``mask`` is true."""
        t = np.asarray(t, float)
        on_grid = np.isclose(np.mod(t + 1e-9, self.log_interval), 0.0, atol=1e-6)
        if mask is not None:
            on_grid &= np.asarray(mask, bool)
        return float(np.asarray(power, float)[on_grid].sum() * self.log_interval)

    def to_dict(self) -> dict:
        return asdict(self)


def thrust_power(thrust, t_b: float, p_b: float, law: str = "linear"):
    """P (W) of a thruster delivering |T| (N) with bollard point (t_b N, p_b W)."""
    try:
        import casadi as ca

        symbolic = isinstance(thrust, (ca.SX, ca.MX))
    except ImportError:  # pragma: no cover
        symbolic = False
    r = (ca.fabs(thrust) if symbolic else np.abs(np.asarray(thrust, float))) / t_b
    if law == "linear":
        return p_b * r
    return p_b * r * (ca.sqrt(r) if symbolic else np.sqrt(r))
