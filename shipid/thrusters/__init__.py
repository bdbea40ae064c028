"""Thrusters: layouts (TOML), DNV-ST-0111 thrust and interaction formulas, attainable force sets.

- :mod:`shipid.thrusters.layout` — reading and validating ``[[thruster]]`` files (what the file says).
- :mod:`shipid.thrusters.checks` — the readers the package exports: the layout, then what it can do
  (every direction reachable), from the attainable sets.
- :mod:`shipid.thrusters.convex_pieces`, :mod:`shipid.thrusters.path_limit` (+ ``path_pd``, ``path_kernel``)
  — the pieces as constraint tables and the batched interior-point / branch-and-bound solver of the
  capability limits (primal-dual rows first, the barrier for the rows it leaves).
- :mod:`shipid.thrusters.dnv` — the Level 1 thrust, rudder, ventilation and flushing formulas.
- :mod:`shipid.thrusters.regions` — what one thruster can deliver, as convex pieces.
- :mod:`shipid.thrusters.cases` — intact and failure cases, losses and interactions applied.
- :mod:`shipid.thrusters.attainable` — the polytope of deliverable [X, Y, N] and exact limits along a path.
- :mod:`shipid.thrusters.allocation` — one allocation (per-thruster force) for a deliverable load.
"""
from shipid.thrusters.checks import load_thrusters, parse_thrusters
from shipid.thrusters.layout import Thruster, ThrusterLayout

__all__ = ["Thruster", "ThrusterLayout", "load_thrusters", "parse_thrusters"]

# The time-domain thruster system (casadi SX builders for the DP simulator), loaded on first use so that
# importing the layouts does not import casadi:
# - shipid.thrusters.timedomain — ThrusterSystem: allocation, actuator dynamics, delivered forces, power.
# - shipid.thrusters.allocation_td — TimeDomainAllocation (Serraris 2009 eq. 13, forbidden zones, scaling).
# - shipid.thrusters.four_quadrant — FourQuadrant, SMOGELI (C_T, C_Q Fourier sets).
# - shipid.thrusters.interaction — Lehn thruster–thruster factors, HullTable.
# - shipid.thrusters.power — fuel_rate and the power fallbacks.
_TIME_DOMAIN = {
    "ThrusterSystem": "shipid.thrusters.timedomain",
    "TimeDomainAllocation": "shipid.thrusters.allocation_td",
    "FourQuadrant": "shipid.thrusters.four_quadrant",
    "SMOGELI": "shipid.thrusters.four_quadrant",
    "HullTable": "shipid.thrusters.interaction",
    "fuel_rate": "shipid.thrusters.power",
}
__all__ += list(_TIME_DOMAIN)


def __getattr__(name):
    if name in _TIME_DOMAIN:
        import importlib

        return getattr(importlib.import_module(_TIME_DOMAIN[name]), name)
    raise AttributeError(f"module 'shipid.thrusters' has no attribute {name!r}")
