"""Turning circles: the bundled container model (models/container_son_nomoto_lagrangian.vessel.json, as
``make demo`` fits it) against the published Son & Nomoto equations, and the metric definitions on exact circles."""
from __future__ import annotations

import numpy as np
import pytest

from manoeuvre_helpers import bundled_vessel, published_accelerations
from shipid.simulate import turning_circle, turning_circle_of
from shipid.simulate.manoeuvre_metrics import fit_circle, turning_metrics

U = 7.0


@pytest.fixture(scope="module")
def identified():
    # the published equations have no rigid-body coupling through zG: compare like with like
    return bundled_vessel(zG_zero=True)


@pytest.fixture(scope="module")
def published_turn():
    # 10°: the rudder range of the PMM campaign and the published set's rudder limit
    return turning_circle_of(published_accelerations(U), U, rudder_deg=10.0, dt=0.2, heading_change_deg=200.0)


def test_identified_turning_circle_matches_the_published_model(identified, published_turn):
    ours = turning_circle(identified, rudder_deg=10.0, U=U, dt=0.2, heading_change_deg=200.0)
    assert ours.settings["propulsion_mode"] == "propeller"          # both hold their propeller rate
    ref, got = published_turn.metrics, ours.metrics
    for key in ("tactical_diameter_m", "advance_m"):
        assert abs(got[key] / ref[key] - 1) < 0.05, (key, ref[key], got[key])
    assert abs(got["transfer_m"] / ref["transfer_m"] - 1) < 0.07
    assert got["initial_turning_m"] == pytest.approx(ref["initial_turning_m"], rel=0.05)


def test_port_turn_mirrors_the_starboard_turn(identified):
    stbd = turning_circle(identified, rudder_deg=20.0, dt=0.2, heading_change_deg=400.0)
    port = turning_circle(identified, rudder_deg=20.0, dt=0.2, side="port", heading_change_deg=400.0)
    assert np.allclose(port["y"], -stbd["y"], atol=1e-6) and np.allclose(port["psi"], -stbd["psi"], atol=1e-9)
    for key in ("advance_m", "transfer_m", "tactical_diameter_m", "steady_turning_diameter_m", "steady_speed_ratio"):
        assert port.metrics[key] == pytest.approx(stbd.metrics[key], rel=1e-9)
    assert stbd.metrics["tactical_diameter_m"] > 0 and stbd.metrics["steady_speed_ratio"] < 1


def test_metrics_of_an_exact_circle():
    # a ship on a circle of radius R from the start (heading 0 = north, turning to starboard)
    R, Us = 400.0, 4.0
    t = np.arange(0, 2.2 * 2 * np.pi * R / Us, 0.5)
    psi = Us * t / R
    x, y = R * np.sin(psi), R * (1 - np.cos(psi))
    u, v, r, phi = np.full_like(t, Us), np.zeros_like(t), np.full_like(t, Us / R), np.zeros_like(t)
    m = turning_metrics(t, psi, x, y, u, v, r, phi, side=1.0, delta=np.deg2rad(35))
    assert m["advance_m"] == pytest.approx(R, rel=1e-4) and m["transfer_m"] == pytest.approx(R, rel=1e-4)
    assert m["tactical_diameter_m"] == pytest.approx(2 * R, rel=1e-4)
    assert m["steady_turning_diameter_m"] == pytest.approx(2 * R, rel=1e-9)
    assert m["steady_speed_ratio"] == pytest.approx(1.0) and m["time_to_90_deg_s"] == pytest.approx(np.pi / 2 * R / Us, rel=1e-6)
    # the same circle to port
    mp = turning_metrics(t, -psi, x, -y, u, -v, -r, phi, side=-1.0, delta=np.deg2rad(35))
    assert mp["tactical_diameter_m"] == pytest.approx(m["tactical_diameter_m"])
    assert fit_circle(x, y)[2] == pytest.approx(R)


def test_turn_not_completed_leaves_metrics_empty(identified):
    short = turning_circle(identified, rudder_deg=35.0, dt=0.2, duration=30.0)
    assert short.metrics["tactical_diameter_m"] is None and short.metrics["steady_turning_diameter_m"] is None
    assert short.t[-1] == pytest.approx(30.0)
