"""The saved surrogate: reproducible (no run timing), its study inputs recorded, checked queries and files."""
import json

import numpy as np
import pandas as pd
import pytest

from shipid.workflow.capability import run_capability
from shipid.capability.surrogate import Surrogate, train_surrogate
from shipid.errors import InputError

from conftest import CONTAINER_THRUSTERS


def _table():
    rows = [{"hs": hs, "current": vc, "direction_deg": float(th),
             "max_wind": 30.0 - 10.0 * abs(np.sin(np.radians(th))) - 2.0 * hs - 4.0 * vc}
            for hs in (0.0, 2.0, 4.0) for vc in (0.0, 1.0) for th in range(0, 360, 20)]
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def model():
    return train_surrogate(_table(), hidden=(8,), seed=0, max_iter=300)[0]


def test_saved_model_is_reproducible_and_has_no_timing(tmp_path, model):
    a = model.save(tmp_path / "a.json").read_bytes()
    again = train_surrogate(_table(), hidden=(8,), seed=0, max_iter=300)[0]
    assert again.save(tmp_path / "b.json").read_bytes() == a
    meta = json.loads(a)["meta"]
    assert "train_seconds" not in meta
    assert meta["ranges"] == {"hs": [0.0, 4.0], "current": [0.0, 1.0]}


@pytest.mark.parametrize("query, column", [((np.nan, 0.5, 10.0), "hs"), ((2.0, 0.5, np.nan), "direction_deg"),
                                           ((9.0, 0.5, 10.0), "hs"), ((2.0, -0.1, 10.0), "current"),
                                           ((2.0, 3.0, 10.0), "current")])
def test_bad_queries_are_typed_errors(model, query, column):
    with pytest.raises(InputError) as err:
        model.predict(*query)
    assert err.value.column == column


@pytest.mark.parametrize("mutate", [lambda d: d.pop("weights"), lambda d: d.pop("y_mean"),
                                    lambda d: d.update(weights=[[1.0, 2.0]]), lambda d: d.update(biases="x"),
                                    lambda d: d.update(meta=3), lambda d: d.update(x_mean=[0.0])])
def test_malformed_file_is_a_typed_error(tmp_path, model, mutate):
    data = model.to_dict()
    mutate(data)
    path = tmp_path / "s.json"
    path.write_text(json.dumps(data))
    with pytest.raises(InputError):
        Surrogate.load(path)
    path.write_text("[1, 2]")
    with pytest.raises(InputError):
        Surrogate.load(path)


def test_pipeline_surrogate_records_its_study_and_times_in_summary(tmp_path):
    out = tmp_path / "out"
    summary = run_capability({"thrusters": str(CONTAINER_THRUSTERS), "current_model": "dnv", "step_deg": 90.0,
                              "currents": [0.0], "surrogate": True, "surrogate_hs": [0.0, 2.0],
                              "surrogate_currents": [0.0, 1.0], "surrogate_step_deg": 30.0}, tmp_path, out, progress=False)
    assert "train_seconds" in json.loads((out / "summary.json").read_text())["surrogate"]
    assert "train_seconds" in summary["surrogate"]
    meta = json.loads((out / "surrogate.json").read_text())["meta"]
    study = meta["study"]
    assert len(study["thrusters_sha256"]) == 64 and study["hull"]["L"] > 0
    assert "Dnv" in study["wind_model"] and study["current_model"] == "DnvCurrent" and "fixed Hs" in study["sea"]
    assert "train_seconds" not in meta


def test_a_surrogate_run_writes_nothing_beside_its_vessel_file(tmp_path, fitted_container_vessels):
    """The surrogate goes to the output folder (summary.json names it); the vessel's folder is left as it was
    (a run of pipelines/capability_container.toml must not rewrite the tracked models/ folder)."""
    import shutil

    vessels = tmp_path / "vessels"
    vessels.mkdir()
    vessel = shutil.copy(fitted_container_vessels["lagrangian"], vessels / "c.vessel.json")
    out = tmp_path / "out"
    run_capability({"vessel": str(vessel), "thrusters": str(CONTAINER_THRUSTERS), "step_deg": 90.0,
                    "currents": [0.0], "surrogate": True, "surrogate_hs": [0.0, 2.0],
                    "surrogate_currents": [0.0], "surrogate_step_deg": 90.0}, tmp_path, out, progress=False)
    assert sorted(p.name for p in vessels.iterdir()) == ["c.vessel.json"]
    assert json.loads((out / "summary.json").read_text())["surrogate_file"] == str(out / "surrogate.json")
    Surrogate.load(out / "surrogate.json")
