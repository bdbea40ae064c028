"""The compiled zigzag: mirror symmetry, agreement with the numpy loop, the overshoot definitions and
the propulsion the result reports."""
from __future__ import annotations

import numpy as np
import pytest

from manoeuvre_helpers import bundled_vessel
from shipid.errors import InputError
from shipid.simulate import ManoeuvreSimulator, vessel_accelerations, zigzag, zigzag_of
from shipid.simulate.manoeuvre_metrics import zigzag_metrics


@pytest.fixture(scope="module")
def vessel():
    return bundled_vessel()


@pytest.fixture(scope="module")
def simulator(vessel):
    return ManoeuvreSimulator(vessel, dt=0.2)


def test_port_first_is_the_mirror_of_starboard_first(simulator):
    for d in (10.0, 20.0):
        stbd = simulator.zigzag(delta_deg=d, psi_switch_deg=d, duration=500.0)
        port = simulator.zigzag(delta_deg=d, psi_switch_deg=d, first="port", duration=500.0)
        for name in ("psi", "phi", "r", "v", "y", "delta", "turning"):
            assert np.allclose(port[name], -stbd[name], atol=1e-9), name
        assert np.allclose(port["x"], stbd["x"], atol=1e-9) and np.allclose(port["u"], stbd["u"], atol=1e-12)
        assert port.overshoots_deg() == pytest.approx(stbd.overshoots_deg(), abs=1e-9)
        assert len(stbd.overshoots_deg()) >= 2 and stbd.metrics["time_to_second_execute_s"] > 0


def test_compiled_step_equals_the_numpy_loop(vessel):
    compiled = zigzag(vessel, duration=300.0, dt=0.2)
    acc, info = vessel_accelerations(vessel, vessel.particulars.U0)
    loop = zigzag_of(acc, vessel.particulars.U0, steer=info["steer"], duration=300.0, dt=0.2)
    assert len(loop.t) == len(compiled.t)
    for name in ("psi", "x", "y", "u", "delta", "turning"):
        assert np.allclose(loop[name], compiled[name], rtol=1e-9, atol=1e-9), name
    assert loop.metrics["overshoots_deg"] == pytest.approx(compiled.metrics["overshoots_deg"], abs=1e-9)


def test_default_run_ends_at_the_fifth_execute_with_three_overshoots(simulator):
    res = simulator.zigzag()
    m = res.metrics
    assert len(m["execute_times_s"]) >= 5 and res.t[-1] < m["execute_times_s"][4] + 100.0 + 1e-6
    assert m["overshoot_1_deg"] > 0 and m["overshoot_2_deg"] > 0 and m["overshoot_3_deg"] > 0
    assert m["cycle_period_s"] == pytest.approx(m["execute_times_s"][4] - m["execute_times_s"][2])
    assert m["initial_turning_m"] > 0  # 10° rudder: IMO initial turning, track distance at 10° heading change
    assert res.settings["propulsion_mode"] == "propeller" and res.settings["propulsion"]["n"] > 0
    assert "n" in res.signals and np.all(res["thrust"] > 0)


def test_thrust_follows_the_speed_with_the_propeller_held(simulator, vessel):
    res = simulator.zigzag(delta_deg=20.0, psi_switch_deg=20.0, duration=200.0)
    slow = np.argmin(res["u"])
    assert res["u"][slow] < 0.95 * res["u"][0] and res["thrust"][slow] > res["thrust"][0]
    held = zigzag(vessel, delta_deg=20.0, psi_switch_deg=20.0, duration=200.0, dt=0.2, propulsion="thrust")
    assert held.settings["propulsion_mode"] == "thrust" and np.ptp(held["thrust"]) == 0.0


def test_overshoot_definition_on_a_known_heading():
    # heading reaches +14° after the first reversal at +10°, then −13° after the second at −10°
    t = np.linspace(0.0, 300.0, 3001)
    psi = np.deg2rad(np.interp(t, [0, 40, 60, 150, 175, 300], [0, 10, 14, -10, -13, 0]))
    turning = np.where(t < 40, 1.0, np.where(t < 150, -1.0, 1.0))
    zeros = np.zeros_like(t)
    m = zigzag_metrics(t, psi, turning, np.cumsum(np.full_like(t, 0.7)), zeros, np.full_like(t, 7.0), zeros, zeros,
                       np.deg2rad(10.0), np.deg2rad(10.0))
    # (the parabolic peak refinement is exact for a smooth peak; at these sharp corners it errs by ~1e-4°)
    assert m["overshoot_1_deg"] == pytest.approx(4.0, abs=1e-3) and m["overshoot_2_deg"] == pytest.approx(3.0, abs=1e-3)
    assert m["time_to_second_execute_s"] == pytest.approx(40.0) and m["time_to_third_execute_s"] == pytest.approx(150.0)


def test_bad_manoeuvre_settings_are_typed_errors(vessel):
    with pytest.raises(InputError, match="side"):
        zigzag(vessel, first="up", dt=0.2, duration=10.0)
    with pytest.raises(InputError, match="speed"):
        zigzag(vessel, U=-1.0, dt=0.2, duration=10.0)
    with pytest.raises(InputError, match="propulsion"):
        zigzag(vessel, propulsion="sails", dt=0.2, duration=10.0)
