"""The propeller model: K_T(J_s) identified from the campaign's n and thrust, and its vessel-file section."""
from __future__ import annotations

import json

import numpy as np
import pytest

from manoeuvre_helpers import container_vessel, generator, pmm_campaign
from shipid.errors import FitError, VesselFileError
from shipid.identify.propeller import fit_propeller, propeller_for_campaign, rudder_slipstream_links
from shipid.vessel import PropellerModel, load_vessel


@pytest.fixture(scope="module")
def campaign():
    return pmm_campaign()


def test_recovers_the_published_open_water_line(campaign):
    ship = generator().ContainerShip()
    prop = fit_propeller(campaign)
    # K_T = 0.527 − 0.455 J with J = (1 − w) J_s in straight flow: the wake is folded into the slope
    assert prop.kt[0] == pytest.approx(ship.KT0, rel=0.01)
    assert prop.kt[1] == pytest.approx(ship.KT1 * (1 - ship.wp), rel=0.01)
    assert all(0 < se < 0.01 * abs(k) for se, k in zip(prop.kt_stderr, prop.kt))
    assert prop.diameter == ship.D and prop.statistics["loadings"] >= 2 and prop.statistics["r2"] > 0.99
    lo, hi = prop.J_range
    assert lo < 0.85 and hi > 1.15   # the runs at 0.8 and 1.2 x n_SP
    # the approach rate that gives the self-propulsion thrust is the generator's self-propulsion rate
    U = 7.0
    T_sp = ship.propeller(np.array([U]), np.array([0.0]), np.array([0.0]), ship.self_propulsion_rps(np.array([U])))["T"][0]
    assert prop.rps_for_thrust(T_sp, U, ship.rho) == pytest.approx(float(ship.self_propulsion_rps(U)), rel=2e-3)
    assert prop.thrust(U, prop.rps_for_thrust(T_sp, U, ship.rho), ship.rho) == pytest.approx(T_sp, rel=1e-9)


def test_higher_degrees_and_what_cannot_be_identified(campaign):
    quad = fit_propeller(campaign, degree=2)
    assert len(quad.kt) == 3 and quad.kt_of(0.9) == pytest.approx(fit_propeller(campaign).kt_of(0.9), rel=0.01)
    n = quad.rps_for_thrust(4e5, 7.0, 1025.0)
    assert quad.thrust(7.0, n, 1025.0) == pytest.approx(4e5, rel=1e-9)
    at_self_propulsion = campaign.select(test_type="resistance")   # one propeller loading: no slope
    with pytest.raises(FitError, match="loading"):
        fit_propeller(at_self_propulsion)
    notes = []
    assert propeller_for_campaign(at_self_propulsion, notes) is None and "no propeller model" in notes[0]
    from manoeuvre_helpers import ROOT
    from shipid.data import read_campaign

    assert propeller_for_campaign(read_campaign(ROOT / "datasets" / "mariner")) is None   # no n, thrust


def test_fit_attaches_it_and_the_vessel_file_round_trips(tmp_path):
    vessel = container_vessel(linked=False)
    assert isinstance(vessel.propeller, PropellerModel)
    path = tmp_path / "c.vessel.json"
    vessel.save(path)
    data = json.loads(path.read_text())
    assert data["propeller"]["kt"] == list(vessel.propeller.kt) and "wake" in data["propeller"]["note"]
    back = load_vessel(path)
    assert back.propeller == vessel.propeller and back.to_dict() == data
    # a file without the section stays valid and has no propeller
    del data["propeller"]
    old = tmp_path / "old.vessel.json"
    old.write_text(json.dumps(data))
    assert load_vessel(old).propeller is None and "propeller" not in load_vessel(old).to_dict()


@pytest.mark.parametrize("mutate, column", [
    (lambda p: p.update(diameter=-1.0), "propeller.diameter"),
    (lambda p: p.update(kt=[0.5]), "propeller.kt"),
    (lambda p: p.update(kt=[-0.1, 0.2]), "propeller.kt"),
    (lambda p: p.update(kt=["a", 0.2]), "propeller.kt"),
    (lambda p: p.update(kt_stderr=[0.1]), "propeller.kt_stderr"),
    (lambda p: p.update(kt_covariance=[[1.0]]), "propeller.kt_covariance"),
    (lambda p: p.update(J_range=[0.5]), "propeller.J_range"),
])
def test_bad_propeller_sections_give_typed_errors(tmp_path, mutate, column):
    vessel = container_vessel(linked=False)
    data = vessel.to_dict()
    mutate(data["propeller"])
    path = tmp_path / "bad.vessel.json"
    path.write_text(json.dumps(data))
    with pytest.raises(VesselFileError) as err:
        load_vessel(path)
    assert err.value.column == column and str(path) in str(err.value)
    data["propeller"] = "nope"
    path.write_text(json.dumps(data))
    with pytest.raises(VesselFileError, match="propeller"):
        load_vessel(path)


def test_slipstream_links_from_momentum_theory(campaign):
    from shipid.models import model_for_campaign

    model = model_for_campaign("lagrangian", campaign)
    links = rudder_slipstream_links(model, campaign.particulars)
    part = campaign.particulars
    k = 8 / (part.rho * np.pi * part.hull["propeller_diameter"] ** 2 * (1 - part.hull["wake_fraction"]) ** 2)
    assert links == {"XTdd": ("Xuudd", pytest.approx(k)), "YTd": ("Yuud", pytest.approx(k)),
                     "KTd": ("Kuud", pytest.approx(k)), "NTd": ("Nuud", pytest.approx(k))}
    vessel = container_vessel(linked=True)
    assert vessel.coefficients["NTd"]["value"] == pytest.approx(k * vessel.coefficients["Nuud"]["value"])
