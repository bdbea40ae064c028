"""shipid: PMM campaigns in, validated manoeuvring models out, and the pipelines that use them.

Layers (a module imports only from layers above it in this list):

    errors, atomic, units, kinetics   no shipid imports (kinetics: Kirchhoff's equations)
    data                           campaigns: reading, validation, prime system
    models                         term libraries (lagrangian, abkowitz); no fitted values
    vessel                         the exported vessel file: load/save, force evaluation
    identify, synthetic            estimators, fit results, diagnostics, cross-validation; test campaigns
    simulate, environment,         the time-domain core (plant, integrators, compiled runs) and the IMO
    thrusters, control, execute    manoeuvres; environment, thrusters, controllers and observers shared by
                                   the pipelines; sweeps
    capability, dp, mooring        the pipelines' domain code (no report, no command line)
    report                         figures and HTML (the only place that plots): renders results, computes nothing
    workflow                       the stages (fit, compare, export, manoeuvre, capability, dp, mooring): run the
                                   domain code, hand the results to the report
    cli                            the command line (thin: parses and calls the workflow)
"""
from __future__ import annotations

__version__ = "0.1.0"

from shipid.errors import (  # noqa: E402
    CampaignError,
    FitError,
    InputError,
    ModelSpecError,
    ShipIdError,
    VesselFileError,
)


def load_vessel(path):
    """Load and validate a vessel file (see :func:`shipid.vessel.load_vessel`)."""
    from shipid.vessel import load_vessel as _load

    return _load(path)


__all__ = [
    "__version__",
    "load_vessel",
    "ShipIdError",
    "InputError",
    "CampaignError",
    "VesselFileError",
    "ModelSpecError",
    "FitError",
]
