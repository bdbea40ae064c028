"""Replay of the free-running trials: the bundled identified model (models/container_son_nomoto_lagrangian.vessel.json)
reproduces the zigzags it never saw; a deliberately wrong one (yaw damping halved) does clearly worse."""
from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from manoeuvre_helpers import bundled_vessel, free_running_campaign, pmm_campaign
from shipid.errors import CampaignError
from shipid.simulate import free_running_runs, replay


@pytest.fixture(scope="module")
def trials():
    return free_running_campaign()


@pytest.fixture(scope="module")
def identified():
    return bundled_vessel()


@pytest.fixture(scope="module")
def replayed(identified, trials):
    return replay(identified, trials)


def _zigzags(campaign):
    return [r for r in campaign.runs.index if "zigzag" in campaign.runs.loc[r, "note"]]


def _yaw_damping_halved(vessel):
    wrong = copy.deepcopy(vessel)
    for name in ("Naur", "Nuur"):          # N_r = Naur |u| + Nuur u² at forward speed
        wrong.coefficients[name] = dict(wrong.coefficients[name], value=0.5 * wrong.coefficients[name]["value"])
    return wrong


def test_free_running_runs_are_found(trials):
    assert free_running_runs(trials) == list(trials.runs.index) and len(trials.runs) == 6
    assert free_running_runs(pmm_campaign()) == []   # its "other" runs hold the rudder at 0


def test_identified_model_reproduces_the_zigzags(replayed, trials, identified):
    L = identified.particulars.L
    assert replayed.settings["propulsion"] == "propeller" and "measured track" in replayed.settings["reference"]
    for run in _zigzags(trials):
        e = replayed.errors[run]
        assert not e["diverged"] and e["duration_s"] > 390
        assert e["rms_position_error_m"] < 0.2 * L and e["rms_heading_error_deg"] < 2.0, (run, e)
        assert e["rms_u_error_m_s"] < 0.2
    s = replayed.summary
    assert s["runs"] == 6 and np.isfinite(s["mean_rms_position_error_m"]) and s["worst_run"] in trials.runs.index
    res = replayed.runs["F001"]
    assert np.allclose(res["position_error"], np.hypot(res["x"] - res["x_measured"], res["y"] - res["y_measured"]))
    assert res["delta"][100] == res["delta_measured"][100]       # the measured rudder is the input


def test_wrong_yaw_damping_gives_clearly_larger_errors(replayed, trials, identified):
    wrong = replay(_yaw_damping_halved(identified), trials, runs=_zigzags(trials))
    for run in _zigzags(trials):
        good, bad = replayed.errors[run], wrong.errors[run]
        assert bad["rms_position_error_m"] > 2.0 * good["rms_position_error_m"], (run, good, bad)
        assert bad["rms_heading_error_deg"] > 2.5 * good["rms_heading_error_deg"], (run, good, bad)


def test_dead_reckoning_without_a_measured_track(trials, identified, replayed):
    samples = trials.samples.drop(columns=["x", "y", "psi"])
    bare = dataclasses.replace(trials, samples=samples)
    runs = _zigzags(trials)[:1]
    dr = replay(identified, bare, runs=runs)
    assert "dead reckoning" in dr.settings["reference"]
    e, ref = dr.errors[runs[0]], replayed.errors[runs[0]]
    assert e["rms_heading_error_deg"] == pytest.approx(ref["rms_heading_error_deg"], rel=0.5, abs=0.5)


def test_measured_thrust_and_held_propulsion(trials, identified):
    run = _zigzags(trials)[:1]
    measured = replay(identified, trials, runs=run, propulsion="thrust")
    held = replay(identified, trials, runs=run, propulsion="held")
    assert measured.errors[run[0]]["propulsion"] == "thrust" and held.errors[run[0]]["propulsion"] == "thrust held"
    assert np.isfinite(measured.errors[run[0]]["rms_position_error_m"])


def test_campaign_without_free_running_runs_is_refused(identified):
    with pytest.raises(CampaignError, match="no free-running runs"):
        replay(identified, pmm_campaign())
    with pytest.raises(CampaignError, match="not a free-running run"):
        replay(identified, free_running_campaign(), runs=["R001"])
