"""The manoeuvre stage: an IMO zigzag or turning circle of a vessel file with its MSC.137(76) checks and
envelope warnings, or the replay of free-running trials; each written by :mod:`shipid.report.manoeuvres`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["ManoeuvreRun", "simulate_manoeuvre", "write_manoeuvre", "replay_stage", "write_replay"]

DT = 0.1
"""Fixed RK4 step of the standard manoeuvres, s."""


@dataclass
class ManoeuvreRun:
    """A simulated manoeuvre: the result (SI, angles in rad in the signals, metrics in deg/m/s), its label,
    the IMO checks and the warnings (envelope, a divergence first)."""

    result: object
    label: str
    checks: list
    warnings: list = field(default_factory=list)


def simulate_manoeuvre(vessel, speed=None, zigzag=None, turn=None, side: str = "starboard", duration=None,
                       rate: float = 2.5) -> ManoeuvreRun:
    """A ``zigzag`` (rudder, switching heading in deg) or a turning circle of rudder ``turn`` deg at ``speed``
    m/s (default U0), rudder ``rate`` in deg/s, ``duration`` in s (default: to the 5th execute or 720°)."""
    from shipid.simulate import ManoeuvreSimulator, imo_criteria
    from shipid.simulate.manoeuvres import envelope_warnings

    sim = ManoeuvreSimulator(vessel, DT, U=speed)
    if zigzag is not None:
        result = sim.zigzag(speed, zigzag[0], zigzag[1], side, duration, rate)
        label = f"zigzag {zigzag[0]:g}/{zigzag[1]:g}, {side} first"
    else:
        result = sim.turning_circle(speed, turn, side, duration, rate)
        label = f"turning circle {turn:g}° to {side}"
    checks = imo_criteria(vessel.particulars, result)
    warnings = envelope_warnings(vessel, result)
    if result.settings["diverged"]:
        warnings.insert(0, f"the simulation left all bounds at t = {result.t[-1]:.1f} s (the model is far outside its "
                           "envelope): the metrics cover the part before")
    return ManoeuvreRun(result, label, checks, warnings)


def write_manoeuvre(out, run: ManoeuvreRun, particulars, document: dict):
    """manoeuvre.json (``document``), timeseries.csv, figures and report.html into ``out``; returns the report."""
    from shipid.report.manoeuvres import write_manoeuvre_outputs

    return write_manoeuvre_outputs(out, run.result, run.checks, particulars, document, run.warnings)


def replay_stage(vessel, campaign):
    """Each free-running run of ``campaign`` re-simulated from its initial state with its measured rudder."""
    from shipid.simulate import replay

    return replay(vessel, campaign)


def write_replay(out, result, particulars, document: dict):
    """The replay's outputs into ``out``; returns the report's path."""
    from shipid.report.manoeuvres import write_replay_outputs

    return write_replay_outputs(out, result, particulars, document)
