"""Station keeping with the DP loop: calm water, decay tests against the linearised loop, streaming
statistics, energy and fuel accounting, failures."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.dp import DPScenario, Failure
from shipid.dp.studies import decay_test


def test_calm_water_stays_within_centimetres(dp_sim):
    """No wind, waves or current and a good position reference (2 cm jitter, no wander): nothing moves."""
    run = dp_sim.run(DPScenario(duration=3600.0, position_noise=0.0, heading_noise_deg=0.0))
    assert run.stats["mean_R"] < 0.02 and run.stats["max_R"] < 0.05, run.stats
    assert run.stats["max_abs_psi_deg"] < 0.02
    # and the azimuths are not slewed round by the noise
    assert max(run.stats["azimuth_travel_deg_per_h"].values()) < 360.0


def test_the_vessel_follows_its_wandering_position_reference(dp_sim):
    """A DGNSS error that wanders (0.3 m, 20 s correlation) moves the vessel with it: the true offset
    is of the size of the reference error and opposite to it (the DP holds the *measured* position)."""
    run = dp_sim.run(DPScenario(duration=3600.0), keep=True)
    res = run.result
    k = res.t > run.stats["transient_s"]
    assert 0.1 < run.stats["sigma_R"] < 0.6 and run.stats["max_R"] < 2.5, run.stats
    error = res["x_meas"][k] - res["x"][k]               # calm sea: the reference error alone
    x = res["x"][k]
    n = len(x) // 600 * 600                               # one-minute means: the DP follows the slow part
    assert np.corrcoef(x[:n].reshape(-1, 600).mean(1), -error[:n].reshape(-1, 600).mean(1))[0, 1] > 0.5
    assert not run.stats["drift_off"]


@pytest.mark.parametrize("dof", ["surge", "sway", "yaw"])
def test_decay_matches_the_linearised_loop(dp_sim, dof):
    """Released from an offset in calm water, the vessel returns like (M + a) q̈ + (D + d) q̇ + P q = 0:
    the natural period and damping ratio the gains set, with the observer, the allocation and the
    rate-limited thrusters in the loop (azimuths run astern rather than slew round at the overshoot)."""
    d = decay_test(dp_sim, dof)
    pred, meas = d.predicted, d.measured
    assert meas["natural_period_s"] == pytest.approx(pred["natural_period_s"], rel=0.06), (pred, meas)
    assert abs(meas["damping_ratio"] - pred["damping_ratio"]) < 0.06, (pred, meas)
    assert abs(d.response[-1]) < 0.05 * d.amplitude


def test_slewing_azimuths_make_the_decay_slower_and_less_damped(dp_sim):
    """Without astern running the stern azimuths must slew half a turn when the surge force reverses at
    the overshoot: the loop is then visibly slower and less damped than the linear theory."""
    sim = dp_sim.with_options(azimuth_reverse=False)
    slewing, reversing = decay_test(sim, "surge"), decay_test(dp_sim, "surge")
    assert slewing.measured["damping_ratio"] < reversing.measured["damping_ratio"] - 0.05
    assert slewing.measured["natural_period_s"] > reversing.measured["natural_period_s"]


def test_statistics_do_not_depend_on_the_chunking(dp_sim):
    sc = DPScenario(wind_speed=10.0, wind_dir_deg=30.0, hs=2.0, tp=8.0, wave_dir_deg=30.0, current_speed=0.3,
                    duration=1200.0)
    a = dp_sim.run(sc)
    old = dp_sim.options.chunk
    try:
        dp_sim.options.chunk = 777
        b = dp_sim.run(sc)
    finally:
        dp_sim.options.chunk = old
    for key in ("mean_R", "sigma_R", "max_R", "sigma_psi_deg", "fuel_kg", "mean_utilisation"):
        assert a.stats[key] == pytest.approx(b.stats[key], rel=1e-9, abs=1e-12), key


def test_energy_and_fuel_integrate_the_thrust_power(dp_sim):
    sc = DPScenario(wind_speed=12.0, wind_dir_deg=60.0, current_speed=0.5, current_dir_deg=60.0, duration=1200.0)
    run = dp_sim.run(sc, keep=True)
    res = run.result
    after = res.t >= run.stats["transient_s"]
    per_thruster = sum(res[f"P_{n}"] for n in dp_sim.thrusters.names)
    assert np.allclose(per_thruster, res["power"], rtol=1e-12)
    energy_kwh = res["power"][after].sum() * dp_sim.options.dt / 3.6e6
    assert run.stats["energy_kWh"] == pytest.approx(energy_kwh, rel=1e-9)
    assert run.stats["fuel_kg"] == pytest.approx(energy_kwh * run.stats["sfoc_g_per_kWh"] / 1000.0, rel=1e-12)
    assert run.stats["mean_power_kW"] > 0 and np.all(res["power"] >= 0)


def test_a_failed_thruster_delivers_nothing_and_the_aware_allocation_compensates(dp_sim):
    base = dict(wind_speed=10.0, wind_dir_deg=90.0, current_speed=0.3, current_dir_deg=90.0, duration=1800.0, gusts=None)
    aware = dp_sim.run(DPScenario(failures=(Failure("BT1", 600.0, True),), **base), keep=True).result
    unaware = dp_sim.run(DPScenario(failures=(Failure("BT1", 600.0, False),), **base), keep=True).result
    after = aware.t >= 600.0
    assert np.all(aware["T_BT1"][after] == 0.0) and np.all(unaware["T_BT1"][after] == 0.0)
    assert np.abs(aware["T_BT1"][~after]).max() > 1e3          # it was working before
    late = aware.t >= 900.0
    miss_aware = np.abs(aware["N_req"] - aware["N_thr"])[late].mean()
    miss_unaware = np.abs(unaware["N_req"] - unaware["N_thr"])[late].mean()
    assert miss_aware < 0.5 * miss_unaware, (miss_aware, miss_unaware)
    # an allocation that keeps asking the dead thruster holds the heading worse
    assert np.abs(aware["psi_error"][late]).mean() < np.abs(unaware["psi_error"][late]).mean()


def test_forbidden_sectors_are_never_used(dp_sim):
    sc = DPScenario(wind_speed=14.0, wind_dir_deg=150.0, hs=2.5, wave_dir_deg=150.0, current_speed=0.5,
                    current_dir_deg=150.0, duration=1200.0)
    res = dp_sim.run(sc, keep=True).result
    for t in dp_sim.layout.thrusters:
        if t.kind != "azimuth":
            continue
        arcs = dp_sim.thrusters.sectors.get(t.name, [])
        assert arcs, t.name           # the two stern azimuths flush each other: DNV sectors apply
        alpha = np.mod(res[f"alpha_{t.name}"], 2 * np.pi)
        pushing = np.abs(res[f"T_{t.name}"]) > 1.0
        for a, b, *_ in arcs:
            inside = (np.mod(alpha - a, 2 * np.pi) < (b - a) - 1e-9) & (np.mod(alpha - a, 2 * np.pi) > 1e-9)
            assert not np.any(inside & pushing), (t.name, a, b)
