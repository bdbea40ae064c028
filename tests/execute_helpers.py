"""Small studies for the tests of shipid.execute: a capability study of the bundled container layout (no vessel
file: DNV current loads from the layout's [hull]) and a short DP heading sweep's options."""
from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
THRUSTERS = ROOT / "pipelines" / "container_thrusters.toml"
VESSEL = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"


def capability_options(failures="groups", step=45.0, method="cppp") -> dict:
    return {"thrusters": str(THRUSTERS), "method": method, "currents": [0.5], "waves": "wind-sea", "step_deg": step,
            "current_model": "dnv", "failures": failures}


def capability_study(failures="groups", step=45.0, method="cppp"):
    from shipid.capability.options import validate_options
    from shipid.capability.pipeline import build_study, load_inputs

    opts, _ = validate_options(capability_options(failures, step, method))
    layout, vessel, hull, _ = load_inputs(opts, ROOT)
    return build_study(opts, method, layout, vessel, hull, base_dir=ROOT)


def dp_options(headings=(0.0, 20.0), duration=60.0) -> dict:
    from shipid.dp.options import validate_dp_options

    return validate_dp_options({"vessel": str(VESSEL), "thrusters": str(THRUSTERS), "wind": 10.0, "wind_dir": 20.0,
                                "current": 0.4, "hs": 2.0, "tp": 8.0, "wave_dir": 20.0, "duration": duration,
                                "seed": 4, "sweep": list(headings), "sweep_duration": duration, "decay": [],
                                "station_keeping": False})


def same_frames(a, b) -> bool:
    """Two capability results with the same tables, bit for bit."""
    import pandas as pd

    for name in ("capability", "allocation", "loads"):
        pd.testing.assert_frame_equal(getattr(a, name), getattr(b, name), check_exact=True)
    return True
