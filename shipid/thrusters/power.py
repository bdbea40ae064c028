"""Shaft power without a four-quadrant torque, and fuel rate from power.

- With a diameter the time-domain system takes shaft power from the four-quadrant torque, P = 2π·n·Q
  (:mod:`shipid.thrusters.four_quadrant`).
- Without one, DNV-ST-0111 3.9's T = η1·η2·(D·P)^(2/3) inverted at fixed D gives P ∝ |T|^(3/2):
  P = P_rated·(|T|/T_rated)^(3/2), with P_rated the shaft power at rated thrust — ``power_kw``·η_M
  (DNV's P = P_B·η_M) when the layout gives it, else the bollard figure of merit of the Smogeli (2006)
  thruster, T/P = 490 kN / 3.8 MW ≈ 0.129 N/W (MarPowSim thrusterInit.m: Tbp, Pbp).
- Fuel: ṁ = P/η_transmission·SFOC.  Default SFOC 210 g/kWh — an assumption typical of medium-speed diesel
  generator sets at the part loads of DP operation (shop-test values of 180–200 g/kWh near 85 % MCR rise at
  low load); default transmission efficiency 0.90 from engine to propeller shaft in a diesel-electric
  plant (generator ≈ 0.96, switchboard/converter ≈ 0.98, motor and gear ≈ 0.96).
"""
from __future__ import annotations

__all__ = ["BOLLARD_THRUST_PER_POWER", "DEFAULT_SFOC_G_PER_KWH", "DEFAULT_TRANSMISSION_EFFICIENCY",
           "fuel_rate", "rated_shaft_power", "bollard_power"]

BOLLARD_THRUST_PER_POWER = 490e3 / 3.8e6      # N/W, Smogeli (2006) bollard pull thrust over shaft power
DEFAULT_SFOC_G_PER_KWH = 210.0
DEFAULT_TRANSMISSION_EFFICIENCY = 0.90


def fuel_rate(power_W, sfoc_g_per_kWh: float = DEFAULT_SFOC_G_PER_KWH,
              transmission_efficiency: float = DEFAULT_TRANSMISSION_EFFICIENCY):
    """Fuel mass rate (kg/s) for shaft power ``power_W`` (W; float, numpy or casadi).

    kg/s = P[W] / η · SFOC[g/kWh] / 3.6e9  (1 kWh = 3.6e6 J, 1 kg = 1000 g)."""
    if sfoc_g_per_kWh <= 0 or not 0 < transmission_efficiency <= 1:
        raise ValueError("sfoc_g_per_kWh must be > 0 and transmission_efficiency in (0, 1]")
    return power_W * (sfoc_g_per_kWh / (3.6e9 * transmission_efficiency))


def rated_shaft_power(thruster) -> tuple[float, str]:
    """(shaft power W at rated forward thrust, how it was obtained) for the |T|^(3/2) fallback."""
    from shipid.thrusters import dnv

    fwd, _ = thruster.rated()
    if thruster.power_kw is not None:
        drive = thruster.drive or ("tunnel" if thruster.kind == "tunnel" else
                                   "azimuth" if thruster.kind == "azimuth" else "shaft")
        return thruster.power_kw * 1e3 * dnv.ETA_M[drive], "power_kw·η_M"
    return fwd / BOLLARD_THRUST_PER_POWER, "bollard figure 0.129 N/W"


def bollard_power(thrust, t_rated: float, p_rated: float):
    """P = P_rated·(|T|/T_rated)^(3/2) (W) for thrust ``thrust`` (N; float or casadi)."""
    import casadi as ca

    if isinstance(thrust, (ca.SX, ca.MX)):
        r = ca.fabs(thrust) / t_rated
        return p_rated * r * ca.sqrt(r)
    r = abs(thrust) / t_rated
    return p_rated * r ** 1.5
