"""Vessel files: bit-exact round trip, casadi export, validation, schema upgrade."""
from __future__ import annotations

import json

import numpy as np
import pytest

from shipid.errors import VesselFileError
from shipid.identify import fit_model
from shipid.vessel import SCHEMA, load_vessel


@pytest.fixture(scope="module", params=["lagrangian", "abkowitz"])
def vessel_and_file(request, tmp_path_factory, lagrangian_clean, abkowitz_clean):
    campaign, model, _ = lagrangian_clean if request.param == "lagrangian" else abkowitz_clean
    vessel = fit_model(campaign, model).to_vessel()
    path = tmp_path_factory.mktemp("v") / f"{request.param}.vessel.json"
    vessel.save(path)
    return vessel, path


def _states(n=500, seed=0):
    rng = np.random.default_rng(seed)
    nu = np.column_stack([rng.uniform(0.5, 1.5, n), rng.normal(0, 0.1, n), rng.normal(0, 0.1, n), rng.normal(0, 0.05, n)])
    return nu, rng.normal(0, 0.1, n), rng.normal(0, 0.1, (n, 4)), rng.normal(0, 0.2, n)


def test_round_trip_is_bit_exact(vessel_and_file):
    vessel, path = vessel_and_file
    loaded = load_vessel(path)
    nu, phi, nudot, delta = _states()
    assert np.array_equal(vessel.forces(nu, phi=phi, nudot=nudot, delta=delta), loaded.forces(nu, phi=phi, nudot=nudot, delta=delta))
    assert loaded.to_dict() == json.loads(path.read_text())
    assert np.array_equal(loaded.covariance, vessel.covariance)
    assert loaded.dofs == vessel.dofs and loaded.model_kind == vessel.model_kind


def test_save_if_changed_ignores_last_digit_noise(vessel_and_file, tmp_path):
    """Another BLAS build moves a fit's last digits: that is the same fit, the file stays; 1e-6 is not."""
    vessel, path = vessel_and_file
    copy_path = tmp_path / "copy.vessel.json"
    copy_path.write_bytes(path.read_bytes())
    again = load_vessel(copy_path)
    before = copy_path.read_bytes()
    name = vessel.model.names[1]
    value = again.coefficients[name]["value"]
    again.coefficients[name] = dict(again.coefficients[name], value=value * (1.0 + 1e-12))
    assert again.save_if_changed(copy_path) is False and copy_path.read_bytes() == before
    again.coefficients[name] = dict(again.coefficients[name], value=value * (1.0 + 1e-6) + 1e-6)
    assert again.save_if_changed(copy_path) is True


def test_save_if_changed_ignores_only_the_date(vessel_and_file, tmp_path):
    vessel, path = vessel_and_file
    copy_path = tmp_path / "copy.vessel.json"
    copy_path.write_bytes(path.read_bytes())
    again = load_vessel(copy_path)
    again.provenance = dict(again.provenance, date="2999-01-01T00:00:00+00:00")   # the same fit, made later
    before = copy_path.read_bytes()
    assert again.save_if_changed(copy_path) is False and copy_path.read_bytes() == before
    name = vessel.model.names[1]
    again.coefficients[name] = dict(again.coefficients[name], value=2.0 * again.coefficients[name]["value"] + 1.0)
    assert again.save_if_changed(copy_path) is True
    written = json.loads(copy_path.read_text())
    assert written["provenance"]["date"] == "2999-01-01T00:00:00+00:00" and written["coefficients"][name]["value"] != \
        json.loads(before)["coefficients"][name]["value"]
    fresh = tmp_path / "new.vessel.json"                  # no file yet, or not a vessel file: written
    assert again.save_if_changed(fresh) is True and load_vessel(fresh).coefficients == again.coefficients
    fresh.write_text("not json")
    assert again.save_if_changed(fresh) is True and json.loads(fresh.read_text())["schema"] == SCHEMA


def test_casadi_export_agrees(vessel_and_file):
    vessel, _ = vessel_and_file
    f = vessel.to_casadi()
    nu, phi, nudot, delta = _states(20, seed=3)
    for i in range(20):
        symbolic = np.array(f(nu[i], nudot[i], phi[i], delta[i], 0.0)).ravel()
        numeric = vessel.forces(nu[i], phi=phi[i], nudot=nudot[i], delta=delta[i])
        assert np.allclose(symbolic, numeric, rtol=1e-12, atol=1e-12 * np.abs(numeric).max())


def test_file_carries_envelope_and_provenance(vessel_and_file):
    _, path = vessel_and_file
    data = json.loads(path.read_text())
    assert data["schema"] == SCHEMA
    assert set(data["envelope"]) >= {"U", "v_prime", "r_prime", "p", "phi", "valid_at_low_speed"}
    assert data["provenance"]["estimator"]["estimator"] == "auto"  # fit_model's default estimator
    assert data["provenance"]["shipid_version"]
    assert all("stderr" in c or c["status"] in ("fixed", "estimated", "unidentified") for c in data["coefficients"].values())
    assert all(c["source"] for c in data["coefficients"].values() if c["status"] == "estimated")
    assert data["envelope"]["valid_at_low_speed"] == (data["model"]["kind"] == "lagrangian")


@pytest.mark.parametrize("mutate, match", [
    (lambda d: d.update(schema="other/9"), "unknown schema"),
    (lambda d: d["coefficients"].pop(next(iter(d["coefficients"]))), "coefficients"),
    (lambda d: d["coefficients"][next(iter(d["coefficients"]))].update(value="big"), "value"),
    (lambda d: d["particulars"].pop("L"), "particulars.L"),
    (lambda d: d["model"].update(kind="mmg"), "model"),
    (lambda d: d["covariance"].update(matrix=[[1.0]]), "covariance"),
])
def test_bad_vessel_files_give_typed_errors(vessel_and_file, tmp_path, mutate, match):
    _, path = vessel_and_file
    data = json.loads(path.read_text())
    mutate(data)
    bad = tmp_path / "bad.vessel.json"
    bad.write_text(json.dumps(data))
    with pytest.raises(VesselFileError, match=match):
        load_vessel(bad)


def test_not_json(tmp_path):
    bad = tmp_path / "x.vessel.json"
    bad.write_text("{nope")
    with pytest.raises(VesselFileError, match="not valid JSON"):
        load_vessel(bad)


def test_schema_zero_is_upgraded(vessel_and_file, tmp_path):
    vessel, path = vessel_and_file
    data = json.loads(path.read_text())
    data["schema"] = "shipid.vessel/0"
    data["coefficients"] = {n: c["value"] for n, c in data["coefficients"].items()}
    del data["covariance"]
    old = tmp_path / "old.vessel.json"
    old.write_text(json.dumps(data))
    loaded = load_vessel(old)
    nu, phi, nudot, delta = _states(50)
    assert np.array_equal(loaded.forces(nu, phi=phi), vessel.forces(nu, phi=phi))


def test_casadi_jacobian_is_finite_at_rest(lagrangian_clean):
    """Station keeping starts at ν = 0: the exported model must be differentiable there."""
    import casadi as ca

    campaign, model, _ = lagrangian_clean
    f = fit_model(campaign, model).to_vessel().to_casadi()
    nu = ca.SX.sym("nu", 4)
    J = ca.Function("J", [nu], [ca.jacobian(f(nu, ca.DM.zeros(4), 0.0, 0.0, 0.0), nu)])
    value = np.array(J(np.zeros(4)))
    assert np.all(np.isfinite(value))
    assert value[0, 0] < 0 and value[1, 1] < 0  # the low-speed drag damps surge and sway at rest
