"""Physical constants of the load formulas, each named once with its source.

The DNV-ST-0111 Level 1 formulas fix their own densities (they are part of the prescriptive method and
must not follow a vessel file); the coefficient models use the hull's ``rho`` / ``rho_air`` when given,
else the standard values below.
"""
from __future__ import annotations

__all__ = ["RHO_AIR_DNV", "RHO_WATER_DNV", "RHO_AIR", "RHO_SEAWATER", "DNV_DYNAMIC_FACTOR", "G"]

RHO_AIR_DNV = 1.226          # kg/m³, DNV-ST-0111 (2021) 3.5: air density of the Level 1 wind formula
RHO_WATER_DNV = 1026.0       # kg/m³, DNV-ST-0111 (2021) 3.6 / 3.7: sea water of the Level 1 current and drift formulas
RHO_AIR = 1.226              # kg/m³, ISO standard atmosphere at 15 °C (the coefficient wind models' default)
RHO_SEAWATER = 1025.0        # kg/m³, ITTC sea water at 15 °C (the coefficient current / drift models' default)
DNV_DYNAMIC_FACTOR = 1.25    # -, DNV-ST-0111 (2021) 2.2.2: dynamic allowance on the Level 1 environmental loads
G = 9.81                     # m/s², the g of the wave relations (Hs = 0.21 V²/g, Pierson–Moskowitz)
