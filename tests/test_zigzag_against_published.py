"""Cross-check against the published model: the Son & Nomoto container ship itself (MSS container.m,
as implemented by datasets/generate.py) steers a 10/10 zigzag; the Lagrangian model identified from
the PMM campaign generated from it — the bundled vessel file models/container_son_nomoto_lagrangian.vessel.json,
whose rudder thrust terms the fit links by momentum theory — must steer the same zigzag.

Two checks: with the approach thrust held (as before the propeller model existed), and with the
propeller holding its rate as the published model's does (like for like) — held to tighter limits."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from manoeuvre_helpers import bundled_vessel, published_accelerations
from shipid.simulate import zigzag, zigzag_of

GENERATOR = Path(__file__).resolve().parents[1] / "datasets" / "generate.py"


@pytest.fixture(scope="module")
def published():
    spec = importlib.util.spec_from_file_location("shipid_dataset_generator", GENERATOR)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look themselves up there
    spec.loader.exec_module(module)
    return module.ContainerShip()


def test_identified_lagrangian_steers_like_the_published_model(published):
    ship = published
    U = ship.U0
    n_sp = float(ship.self_propulsion_rps(U))

    def truth(nu, phi, delta):
        u, v, p, r = nu
        return ship.mss_accelerations(np.array([u]), np.array([v]), np.array([p]), np.array([r]),
                                      np.array([phi]), np.array([delta]), np.array([n_sp]))[0]

    reference = zigzag_of(truth, U, steer=1.0, duration=600.0, dt=0.2)
    # the published equations have no rigid-body coupling through zG: compare like with like
    fitted = bundled_vessel(zG_zero=True)
    identified = zigzag(fitted, U=U, duration=600.0, dt=0.2, propulsion="thrust")
    ref_over, id_over = reference.overshoots_deg(), identified.overshoots_deg()
    assert len(ref_over) >= 3 and len(id_over) >= 3
    for a, b in zip(ref_over[:3], id_over[:3]):
        assert abs(a - b) < 1.0, (ref_over, id_over)
    # the heading cycles coincide at first; this model then reverses a little later each cycle (it
    # holds the approach thrust, the published model a fixed propeller rate whose thrust rises as the
    # ship slows), so only the first two reversals are held to 5 % and 10 %

    def reversals(result):
        return result.t[1:][np.diff(result.signals["turning"]) != 0]

    t_ref, t_id = reversals(reference)[:2], reversals(identified)[:2]
    assert abs(t_id[0] - t_ref[0]) <= 0.05 * t_ref[0] and abs(t_id[1] - t_ref[1]) <= 0.10 * t_ref[1], (t_ref, t_id)


def test_bundled_model_with_the_propeller_held_steers_like_the_published_model():
    U = 7.0
    reference = zigzag_of(published_accelerations(U), U, steer=1.0, duration=600.0, dt=0.2)
    identified = zigzag(bundled_vessel(zG_zero=True), U=U, duration=600.0, dt=0.2)
    assert identified.settings["propulsion_mode"] == "propeller"
    ref_over, id_over = reference.overshoots_deg(), identified.overshoots_deg()
    assert len(ref_over) >= 3 and len(id_over) >= 3
    for a, b in zip(ref_over[:3], id_over[:3]):
        assert abs(a - b) < 1.0, (ref_over, id_over)
    t_ref = np.array(reference.metrics["execute_times_s"][1:4])
    t_id = np.array(identified.metrics["execute_times_s"][1:4])
    assert np.all(np.abs(t_id / t_ref - 1) <= 0.03), (t_ref, t_id)
