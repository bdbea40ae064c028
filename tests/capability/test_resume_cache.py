"""The study store (OUT/.study while running, OUT/study.h5 when finished) is keyed on the bytes of the input
files and every setting."""
import json
import shutil


from shipid.capability.outputs import read_table
from shipid.workflow.capability import run_capability

from conftest import CONTAINER_THRUSTERS


def _opts(vessel):
    return {"vessel": str(vessel), "thrusters": str(CONTAINER_THRUSTERS), "method": "cppp", "currents": [1.5],
            "waves": "none", "step_deg": 45.0, "current_model": "model", "failures": False}


def test_changed_vessel_file_is_recomputed(tmp_path, fitted_container_vessels):
    vessel = tmp_path / "v.vessel.json"
    shutil.copy(fitted_container_vessels["lagrangian"], vessel)
    out = tmp_path / "out"
    run_capability(_opts(vessel), tmp_path, out, progress=False)
    first = read_table(out / "capability.csv")["max_wind"].to_numpy()
    data = json.loads(vessel.read_text())
    for name, coef in data["coefficients"].items():
        if coef.get("group") != "added mass" and isinstance(coef.get("value"), (int, float)):
            coef["value"] = coef["value"] * 4.0        # a much stronger hull: the current loads change
    vessel.write_text(json.dumps(data))
    run_capability(_opts(vessel), tmp_path, out, progress=False)
    second = read_table(out / "capability.csv")["max_wind"].to_numpy()
    assert len(first) == len(second) == 8
    assert (abs(first - second) > 0.05).any(), (first, second)
    from shipid.execute import read_study

    assert not (out / ".study").exists()                    # every case succeeded: only study.h5 is kept
    cases = read_study(out / "study.h5")["cases"]
    # the intact case of this run only (no power sources: no checks); the first run's entry is not carried over
    assert len(cases) == 1 and next(iter(cases.values()))["task"]["stage"] == "capability sweep"
    assert list(next(iter(cases.values()))["result"]["rows"]["max_wind"]) == list(second)


def test_the_study_key_sees_every_bit_of_the_environment():
    """A study built in code (no file to hash) is keyed on its settings exactly: numpy's repr would round
    coefficient tables to 8 digits and summarise long ones."""
    from dataclasses import dataclass

    import numpy as np

    from shipid.capability.sweep import _env_settings
    from shipid.environment.wind import CoefficientWind

    @dataclass
    class Env:
        wind: object

    rad = np.linspace(0.0, np.pi, 2000)
    a = CoefficientWind(rad, np.full((2000, 3), 0.8000000001), 1.0, 1.0, 1.0)
    b = CoefficientWind(rad, np.full((2000, 3), 0.8000000004), 1.0, 1.0, 1.0)
    assert _env_settings(Env(a)) != _env_settings(Env(b))
    assert _env_settings(Env(a)) == _env_settings(Env(CoefficientWind(rad, np.full((2000, 3), 0.8000000001), 1.0, 1.0, 1.0)))
