"""Shared, cached pieces of the manoeuvre tests: the published Son & Nomoto model (datasets/generate.py),
the container model identified from the bundled PMM campaign (the bundled vessel file, or a fresh fit),
and the free-running trials."""
from __future__ import annotations

import copy
import dataclasses
import functools
import importlib.util
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GENERATOR = ROOT / "datasets" / "generate.py"
PMM = ROOT / "datasets" / "container_son_nomoto"
FREE_RUNNING = ROOT / "datasets" / "container_free_running"
BUNDLED = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"


@functools.lru_cache(maxsize=1)
def generator():
    spec = importlib.util.spec_from_file_location("shipid_dataset_generator", GENERATOR)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look themselves up there
    spec.loader.exec_module(module)
    return module


def published_accelerations(U: float):
    """ν̇(ν, φ, δ) of the published container model with its propeller at the self-propulsion rate for U."""
    ship = generator().ContainerShip()
    n_sp = float(ship.self_propulsion_rps(U))

    def accelerations(nu, phi, delta):
        u, v, p, r = nu
        return ship.mss_accelerations(np.array([u]), np.array([v]), np.array([p]), np.array([r]), np.array([phi]),
                                      np.array([delta]), np.array([n_sp]))[0]

    return accelerations


@functools.lru_cache(maxsize=1)
def pmm_campaign():
    from shipid.data import read_campaign

    return read_campaign(PMM)


@functools.lru_cache(maxsize=1)
def free_running_campaign():
    from shipid.data import read_campaign

    return read_campaign(FREE_RUNNING)


@functools.lru_cache(maxsize=4)
def container_fit(linked: bool = True):
    """The Lagrangian fit of the PMM campaign: as ``shipid fit`` makes it (linked: the rudder's thrust
    terms linked to its u² terms automatically, the campaign cannot separate them), or with
    ``auto_links=False`` (the free split the campaign cannot determine).  Cached: do not modify."""
    from shipid.identify import fit_model
    from shipid.models import model_for_campaign

    campaign = pmm_campaign()
    return fit_model(campaign, model_for_campaign("lagrangian", campaign), auto_links=linked)


def container_vessel(linked: bool = True, zG_zero: bool = False):
    """A fresh copy of the Lagrangian container model identified from the PMM campaign.

    linked: the rudder's thrust terms linked to its u² terms by momentum theory (the campaign's rudder
    runs are all at the self-propulsion point, so it cannot separate them; the fit's default); zG_zero:
    the published equations have no rigid-body coupling through zG, so a like-for-like comparison drops it."""
    vessel = container_fit(linked).to_vessel()
    if zG_zero:
        vessel.particulars = dataclasses.replace(vessel.particulars, zG=0.0)
    return vessel


@functools.lru_cache(maxsize=1)
def _bundled():
    from shipid.vessel import load_vessel

    return load_vessel(BUNDLED)


def bundled_vessel(zG_zero: bool = False):
    """A fresh copy of the bundled vessel file models/container_son_nomoto_lagrangian.vessel.json (what
    ``make demo`` writes and the pipelines read); zG_zero as for :func:`container_vessel`."""
    vessel = copy.deepcopy(_bundled())
    if zG_zero:
        vessel.particulars = dataclasses.replace(vessel.particulars, zG=0.0)
    return vessel
