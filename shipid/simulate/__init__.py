"""The time-domain core every simulation uses.

- :mod:`shipid.simulate.plant` — the plant ν̇ = f(t, x, u, params) from a vessel file (forces at the
  velocity relative to the current, external forces as inputs), symbolic and numeric.
- :mod:`shipid.simulate.integrators` — fixed-step RK4 (and Euler, adaptive RK45 for checks).
- :mod:`shipid.simulate.engine` — compiled closed-loop steps run in chunks, output sinks.
- :mod:`shipid.simulate.result` — one result type with named signals, units and settings.
- :mod:`shipid.simulate.manoeuvres` — the IMO manoeuvres (zigzag, turning circle), users of the core;
  :mod:`~shipid.simulate.propulsion` (held propeller rate or thrust), :mod:`~shipid.simulate.manoeuvre_metrics`
  (overshoots, advance, tactical diameter, ...), :mod:`~shipid.simulate.imo` (MSC.137(76) criteria) and
  :mod:`~shipid.simulate.replay` (free-running trials re-simulated with their measured rudder).

The DP simulator (:mod:`shipid.dp`) and the mooring study are the other users; they live beside
the manoeuvres and never import them.
"""
from shipid.simulate.engine import Decimated, HDF5Sink, MemorySink, SteppedSystem
from shipid.simulate.integrators import INTEGRATORS, euler_step, integrate_adaptive, rk4_step
from shipid.simulate.plant import LinearPlant, Plant, added_mass_matrix_of, current_velocity_earth
from shipid.simulate.result import SimulationResult, read_result_hdf5
from shipid.simulate.manoeuvres import (ManoeuvreResult, ManoeuvreSimulator, turning_circle, turning_circle_of,
                                        vessel_accelerations, zigzag, zigzag_of)
from shipid.simulate.imo import imo_criteria
from shipid.simulate.propulsion import Propulsion, approach_propulsion
from shipid.simulate.replay import ReplayResult, free_running_runs, replay

__all__ = [
    "Plant", "LinearPlant", "added_mass_matrix_of", "current_velocity_earth",
    "rk4_step", "euler_step", "integrate_adaptive", "INTEGRATORS",
    "SteppedSystem", "MemorySink", "HDF5Sink", "Decimated",
    "SimulationResult", "read_result_hdf5",
    "zigzag", "zigzag_of", "turning_circle", "turning_circle_of", "vessel_accelerations", "ManoeuvreResult",
    "ManoeuvreSimulator", "imo_criteria", "Propulsion", "approach_propulsion", "replay", "free_running_runs", "ReplayResult",
]
