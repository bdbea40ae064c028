"""Thrusters: layouts (TOML), DNV-ST-0111 thrust and interaction formulas, attainable force sets.

- :mod:`shipid.thrusters.layout` — reading and validating ``[[thruster]]`` files.
- :mod:`shipid.thrusters.dnv` — the Level 1 thrust, rudder, ventilation and flushing formulas.
- :mod:`shipid.thrusters.regions` — what one thruster can deliver, as convex pieces.
- :mod:`shipid.thrusters.cases` — intact and failure cases, losses and interactions applied.
- :mod:`shipid.thrusters.attainable` — the polytope of deliverable [X, Y, N] and exact limits along a path.
- :mod:`shipid.thrusters.allocation` — one allocation (per-thruster force) for a deliverable load.
"""
from shipid.thrusters.layout import Thruster, ThrusterLayout, load_thrusters, parse_thrusters

__all__ = ["Thruster", "ThrusterLayout", "load_thrusters", "parse_thrusters"]
