"""Automatic momentum-theory links of the rudder's thrust terms (shipid.identify.autolinks): made on the
bundled container campaign (every rudder run at the self-propulsion point), not made on a campaign whose
rudder runs vary the propeller loading, left alone where the user fixed or linked, and switched off on request."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from manoeuvre_helpers import BUNDLED, PMM, container_fit, generator, pmm_campaign
from shipid.cli import main
from shipid.identify import fit_model
from shipid.identify.autolinks import SEPARATION_CORRELATION, slipstream_autolinks
from shipid.identify.fit import build_design
from shipid.identify.propeller import rudder_slipstream_links
from shipid.models import model_for_campaign
from shipid.vessel import load_vessel

PAIRS = {"XTdd": "Xuudd", "YTd": "Yuud", "KTd": "Kuud", "NTd": "Nuud"}


def _momentum_factor(part, wake=None):
    w = part.hull.get("wake_fraction", 0.0) if wake is None else wake
    return 8.0 / (part.rho * np.pi * part.hull["propeller_diameter"] ** 2 * (1.0 - w) ** 2)


def _auto_warning(result):
    found = [w for w in result.diagnostics["warnings"] if w.startswith("the campaign does not separate the rudder's thrust")]
    return found[0] if found else None


@pytest.fixture(scope="module")
def varied_loading(tmp_path_factory):
    """The container campaign plus static rudder runs at 0.8 and 1.2 × the self-propulsion rate
    (generated from the same published model, so the forces are consistent)."""
    gen = generator()
    base = gen.container_test_matrix

    def matrix():
        U0 = gen.ContainerShip.U0
        return base() + [gen.RunSpec("static_rudder", U, delta_deg=d, n_factor=f, note=f"rudder at {f:g} x n_SP")
                         for U in (5.0, U0) for d in (-10, 10) for f in (0.8, 1.2)]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(gen, "container_test_matrix", matrix)
        vessel, runs, ts, _ = gen.generate_campaign("container_son_nomoto", seed=3)
    out = tmp_path_factory.mktemp("varied")
    gen.write_campaign(out, "container_son_nomoto", vessel, runs, ts)
    from shipid.data import read_campaign

    return read_campaign(out / "container_son_nomoto")


def test_container_campaign_links_the_rudder_thrust_terms():
    result = container_fit(True)
    part = result.particulars
    k = _momentum_factor(part)
    for thrust, u2 in PAIRS.items():
        c = result.coefficients[thrust]
        assert c.status == "linked" and c.link[0] == u2 and c.link[1] == pytest.approx(k, rel=1e-12)
        assert c.value == pytest.approx(k * result.coefficients[u2].value, rel=1e-12)
        assert result.coefficients[u2].status == "fitted"
    warning = _auto_warning(result)
    assert warning is not None and warning == result.diagnostics["warnings"][0]
    for text in ("XTdd = k·Xuudd", "NTd = k·Nuud", f"{k:.4g} 1/N", "one propeller loading", "D = 6.533 m",
                 "w = 0.184", "--no-auto-links", "auto_links=False", "--link"):
        assert text in warning, text
    # the pairs are no longer reported as correlated estimates
    assert not any("NTd" in w for w in result.diagnostics["warnings"][1:])
    auto = result.settings["auto_links"]
    assert set(auto["links"]) == set(PAIRS) and all(rho > SEPARATION_CORRELATION for rho in auto["correlation"].values())
    # the same fit as linking by hand (what the tests did before), bit for bit
    campaign = pmm_campaign()
    model = model_for_campaign("lagrangian", campaign)
    by_hand = fit_model(campaign, model, links=rudder_slipstream_links(model, part))
    assert by_hand.values_dict() == result.values_dict() and "auto_links" not in by_hand.settings
    assert _auto_warning(by_hand) is None


def test_the_vessel_file_records_them_as_linked(tmp_path):
    vessel = container_fit(True).to_vessel()
    path = tmp_path / "c.vessel.json"
    vessel.save(path)
    data = json.loads(path.read_text())
    k = _momentum_factor(vessel.particulars)
    for thrust, u2 in PAIRS.items():
        entry = data["coefficients"][thrust]
        assert entry["status"] == "linked" and entry["link"][0] == u2 and entry["link"][1] == pytest.approx(k)
    assert data["provenance"]["auto_links"]["links"]["NTd"] == ["Nuud", pytest.approx(k)]
    assert data["fit"]["warnings"][0].startswith("the campaign does not separate the rudder's thrust")
    # the bundled file is this fit (its values once it is regenerated with this version's term set: a file
    # from before the options cubic, crossflow, rudder_drift holds the earlier terms)
    bundled = json.loads(BUNDLED.read_text())
    current = "cubic" in bundled["model"]["options"]
    for thrust, u2 in PAIRS.items():
        assert bundled["coefficients"][thrust]["status"] == "linked"
        if current:
            assert bundled["coefficients"][thrust]["value"] == pytest.approx(data["coefficients"][thrust]["value"], rel=1e-9)


def test_switching_it_off_restores_the_free_split():
    free = container_fit(False)
    assert "auto_links" not in free.settings and _auto_warning(free) is None
    for thrust in PAIRS:
        assert free.coefficients[thrust].status == "fitted"
    # the unphysical split the campaign cannot rule out: more thrust, less rudder moment
    assert free.coefficients["NTd"].value < 0 and free.coefficients["NTd"].link is None
    assert any("Nuud/NTd" in w for w in free.diagnostics["warnings"])
    assert any("automatic links are off" in n for n in free.diagnostics["notes"])
    # the goodness of fit hardly differs: the data cannot tell the two splits apart
    linked = container_fit(True)
    for dof, m in free.metrics.items():
        assert linked.metrics[dof]["r2"] == pytest.approx(m["r2"], abs=1e-5)


def test_user_fixes_and_links_win():
    campaign = pmm_campaign()
    model = model_for_campaign("lagrangian", campaign)
    result = fit_model(campaign, model, fixed={"NTd": 0.0}, links={"YTd": ("Yuud", 1e-5)})
    assert result.coefficients["NTd"].status == "fixed" and result.coefficients["NTd"].value == 0.0
    assert result.coefficients["YTd"].link == ("Yuud", 1e-5)
    assert set(result.settings["auto_links"]["links"]) == {"XTdd", "KTd"}
    assert "XTdd = k·Xuudd, KTd = k·Kuud with" in _auto_warning(result)


def test_varied_propeller_loading_is_not_linked(varied_loading):
    model = model_for_campaign("lagrangian", varied_loading)
    decision = slipstream_autolinks(model, varied_loading.particulars, build_design(model, varied_loading))
    assert not decision.links and set(decision.separated) == set(PAIRS)
    assert all(abs(rho) < 0.99 for rho in decision.correlation.values())
    result = fit_model(varied_loading, model)
    assert "auto_links" not in result.settings and _auto_warning(result) is None
    assert all(result.coefficients[t].status == "fitted" for t in PAIRS)
    assert any(n.startswith("rudder thrust and u² terms fitted freely") for n in result.diagnostics["notes"])
    # auto_links=False changes nothing here
    assert fit_model(varied_loading, model, auto_links=False).values_dict() == result.values_dict()
    # separated, the free fit finds a physical split: more thrust, more rudder force
    assert result.coefficients["NTd"].value > 0 and result.coefficients["Nuud"].value > 0


def test_wake_fraction_defaults_to_zero_and_diameter_is_needed():
    campaign = pmm_campaign()
    model = model_for_campaign("lagrangian", campaign)
    design = build_design(model, campaign)
    part = campaign.particulars
    no_wake = dataclasses.replace(part, hull={k: v for k, v in part.hull.items() if k != "wake_fraction"})
    decision = slipstream_autolinks(model, no_wake, design)
    assert decision.factor == pytest.approx(_momentum_factor(part, wake=0.0)) and not decision.wake_given
    assert "w = 0: the particulars give no wake fraction" in decision.warning()
    no_diameter = dataclasses.replace(part, hull={k: v for k, v in part.hull.items() if k != "propeller_diameter"})
    decision = slipstream_autolinks(model, no_diameter, design)
    assert not decision.links and set(decision.not_linkable) == set(PAIRS) and decision.warning() is None
    assert "propeller diameter is not known" in decision.notes()[0]


def test_cli_no_auto_links(tmp_path, capsys):
    out = tmp_path / "free.vessel.json"
    assert main(["fit", str(PMM), "--model", "lagrangian", "--no-auto-links", "-o", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert not any("LINKED by momentum theory" in w for w in doc["warnings"])
    vessel = load_vessel(out)
    assert all(vessel.coefficients[t]["status"] == "fitted" for t in PAIRS)
    assert "auto_links" not in vessel.provenance
    free = container_fit(False).values_dict()
    assert {n: c["value"] for n, c in vessel.coefficients.items()} == pytest.approx(free, rel=1e-12)
    with pytest.raises(SystemExit):
        main(["fit", "--help"])
    assert "--no-auto-links" in capsys.readouterr().out


def test_manoeuvres_warn_only_about_a_free_split():
    from manoeuvre_helpers import bundled_vessel, container_vessel
    from shipid.simulate import zigzag
    from shipid.simulate.manoeuvres import envelope_warnings

    def warned(vessel):
        result = zigzag(vessel, duration=60.0, dt=0.2)
        return [w for w in envelope_warnings(vessel, result) if "does not separate the rudder" in w]

    assert not warned(bundled_vessel())
    message = warned(container_vessel(linked=False))
    assert message and "--no-auto-links" in message[0] and "--link NTd=K*Nuud" in message[0]
